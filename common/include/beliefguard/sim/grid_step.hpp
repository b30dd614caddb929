// One grid decision as every mission takes it: the oracle for the lookahead, the algorithm, and
// Algorithm 2's admissible set when Algorithm 3 filters against several carriers. run_mission, the
// arbiter and the log replay call this, so their decisions agree bit for bit.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/grid/grid_oracle.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard::sim {

struct GridDecisionSettings {
  double alpha0 = 0.3;
  Lookahead lookahead = Lookahead::kPredicted;
  std::optional<std::size_t> fallback;  // joint action commanded when no action is admissible
  Search search = Search::kFactored;
  std::size_t worst_case_joint_robots = grid::kWorstCaseJointRobots;  // GridOracle's
};

/// The most joint actions `--search enumerate` judges one by one (7 robots).
inline constexpr std::size_t kMaxEnumerated = 78125;

/// Throws std::invalid_argument when `search` cannot decide for this model in a step: enumeration
/// of more than kMaxEnumerated joint actions.
void check_search(const grid::GridModel& model, Search search);

struct GridStepDecision {
  DecisionReport report;  // filter with several carriers: the margins are min_k margin_k
  std::vector<double> h;  // h_k(b^t) per carrier
  double h_min = 0.0;     // min_k h_k(b^t) (0 without carriers)
  std::optional<FactoredProblem> problem;  // the factored search's: judges any joint action

  /// Whether joint action a is admissible, also when the search did not judge it one by one.
  bool admissible(std::size_t a) const;
};

/// h_k(b) for every carrier k, in robot order.
std::vector<double> carrier_h(const grid::GridModel& model, const grid::GridBelief& b);

/// Decides at b^t for `proposed`. `previous` (paper lookahead): b^{t−1} and z^t, nullptr at the
/// first decision or after a step decided without a belief. Greedy (Algorithm 1) needs one carrier;
/// per-agent (Algorithm 2) judges each carrier; filter (Algorithm 3) with several carriers admits
/// what Algorithm 2 admits. The factored search and enumeration give the same decision (only the
/// report's `candidates` differ). Throws std::invalid_argument as decide() does.
GridStepDecision decide_grid_step(const grid::GridModel& model,
                                  const GridDecisionSettings& settings,
                                  Algorithm algorithm,
                                  const grid::GridBelief& b,
                                  const grid::PreviousGridStep* previous,
                                  std::size_t proposed);

/// The inadmissible joint action of highest reward at b under `algorithm`'s admissible set (what
/// a planner that proposes unsafe actions proposes), nullopt when all are admissible.
std::optional<std::size_t> most_rewarding_unsafe(const grid::GridModel& model,
                                                 const GridDecisionSettings& settings,
                                                 const grid::GridBelief& b);

}  // namespace beliefguard::sim
