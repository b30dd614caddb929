// Algorithms 1–3 without enumerating the joint actions (docs/design.md §1, "Search"). A team's
// joint action is one move per agent; its reward adds over the agents and each constraint depends
// on a few agents' moves (the grid: a carrier's barrier on its own move under `predicted`). A
// depth-first search over the agents in index order, with bounds from that structure, finds
// exactly what decide() finds by judging every joint action: the same action, counts and reason.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "beliefguard/barrier/barrier.hpp"
#include "beliefguard/model/joint_space.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard {

/// The structure of one decision.
struct FactoredProblem {
  /// [agent][move]: agent's share of r(b, a) in the model's own values; r(b, a) is
  /// joint_reward() of them (every oracle that declares this structure computes it so).
  std::vector<std::vector<double>> rewards;

  /// A constraint's margin h_k(b⁺) − h_k(b) + α(h_k(b)) as a function of a few agents' moves.
  struct Constraint {
    std::vector<std::size_t> scope;  // the agents it depends on, ascending
    // by the scope's moves (mixed radix, first most significant); nullopt: cannot be judged
    std::vector<std::optional<double>> margin;
  };
  /// A candidate is admissible iff every constraint's margin is ≥ 0; its margin is their minimum
  /// (nullopt when one is). These are the judging oracle's constraints, in its order, possibly
  /// followed by others whose margins are +∞ or nullopt (moves that make a candidate unjudgeable).
  std::vector<Constraint> constraints;
};

/// A constraint of h and its h_next by the scope's moves: margin h_next − h + α(h) (nullopt stays).
FactoredProblem::Constraint margin_constraint(std::vector<std::size_t> scope,
                                              double h,
                                              const std::vector<std::optional<double>>& h_next,
                                              const LinearClassK& alpha);
/// The constraint that leaves a candidate unjudgeable when `agent` makes a move m with
/// judgeable[m] false (margin nullopt there, +∞ elsewhere); nullopt when every move is judgeable.
std::optional<FactoredProblem::Constraint> judgeability_constraint(
    std::size_t agent, const std::vector<bool>& judgeable);

/// r(b, a) = ((0 + r_0(a_0)) + r_1(a_1)) + …, summed in agent order: the one sum every search and
/// oracle uses, so their rewards agree bit for bit.
double joint_reward(const std::vector<std::vector<double>>& rewards,
                    const JointSpace& joint,
                    std::size_t joint_action);

/// decide(judge, options, nominal) found by search: the same action, reason, counts, h and the
/// nominal's and action's candidate reports; `candidates` holds only those two. `judge` is the
/// oracle decide() would enumerate, `problem` its structure: judge.reward is joint_reward of
/// problem.rewards, and a candidate is admissible for judge iff it is for problem, with the same
/// margin. Throws std::invalid_argument as decide() does, and when the problem's shape does not
/// fit the judge (agents' moves, scopes, table sizes).
DecisionReport decide_factored(const DecisionOracle& judge,
                               const FactoredProblem& problem,
                               const DecisionOptions& options,
                               std::optional<std::size_t> nominal);

/// Whether the joint action is admissible in the problem (every constraint's margin ≥ 0).
bool is_admissible(const FactoredProblem& problem, std::size_t joint_action);

/// The inadmissible joint action of highest reward (the lowest index among equals), nullopt when
/// every action is admissible: what a planner that proposes unsafe actions proposes.
std::optional<std::size_t> most_rewarding_inadmissible(const FactoredProblem& problem);

}  // namespace beliefguard
