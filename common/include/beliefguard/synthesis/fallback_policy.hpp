// The fallback: which joint action the team takes when a step is not decided on its inputs or
// nothing is admissible, and which causes keep it taken. Every process that commands, executes or
// chooses a fallback asks here, so a change to the fallback is a change to this file's source.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace beliefguard {

/// Why a step gets the fallback instead of a checked decision (docs/design.md §3). The free text
/// beside it says the details.
enum class FallbackCause {
  kLate,            // an input of the step did not arrive before the deadline
  kLost,            // an agent is lost
  kInconsistent,    // replicas disagree on a belief (or on the one a command used)
  kBeliefMismatch,  // the belief does not fit the model
  kAgentClash,      // two live processes claim one agent
  kArbiterClash,    // two arbiters are alive
};

/// A fallback that fails closed: its cause and the reason every later step is given.
struct LatchedFallback {
  FallbackCause cause;
  std::string reason;
};

/// The choice when no candidate is admissible (docs/design.md §1, "Nothing admissible").
struct InfeasibleChoice {
  enum class Rule { kDeclared, kLargestMargin, kNoneJudged };
  std::size_t action = 0;
  Rule rule = Rule::kDeclared;
  double margin = 0.0;  // kLargestMargin: the margin chosen
};

/// An open step as far as falling back goes (docs/design.md §3).
struct StepConditions {
  std::optional<FallbackCause> latched;  // an earlier fallback failed closed
  bool agent_lost = false;
  bool replicas_disagree = false;  // on the step's belief, bit for bit
  bool inputs_complete = false;    // the belief, the proposal and (paper lookahead) z^t are here
  bool deadline_passed = false;    // the step timeout since the world opened the step
};

/// What to do with an open step: wait for its inputs, decide on them, or command the fallback.
struct StepVerdict {
  enum class Action { kWait, kDecide, kFallBack };
  Action action = Action::kWait;
  FallbackCause cause = FallbackCause::kLate;  // kFallBack's
};

class FallbackPolicy {
 public:
  /// `declared`: the spec's or scenario's fallback joint action, nullopt when it declares none.
  /// Throws std::invalid_argument when it is not one of the `num_joint_actions`.
  FallbackPolicy(std::optional<std::size_t> declared, std::size_t num_joint_actions);

  std::optional<std::size_t> declared() const { return declared_; }

  /// Algorithms 1–3 with nothing admissible: the declared fallback; else the candidate of largest
  /// margin, ties and an all-unjudgeable set to the lowest index. `margins[a]` is candidate a's
  /// (nullopt: it cannot be judged; it and a NaN rank below every real margin).
  InfeasibleChoice when_infeasible(const std::vector<std::optional<double>>& margins) const;
  /// The same rule from a search: `best` the largest rank of a margin (−∞: none judged) and
  /// `first` the lowest index whose rank ties with it.
  static InfeasibleChoice largest_margin(std::size_t first, double best);
  /// Whether a candidate of this rank ties with the largest, `best`.
  static bool ties_largest(double rank, double best);

  /// What the arbiter commands for a step it does not decide on its inputs: the declared fallback,
  /// else joint action 0 (the grid: every robot stays).
  std::size_t commanded() const { return declared_.value_or(0); }

  /// What an agent executes on its own once it cannot trust any command (two live arbiters): its
  /// part of the declared fallback; none declared: nothing, since no process has checked joint
  /// action 0 for it.
  std::optional<std::size_t> executed_without_arbiter() const { return declared_; }

  /// The first that applies: a latched fallback, a lost agent, replicas that disagree; then decide
  /// once every input is here (a belief that does not fit the model is kBeliefMismatch, found
  /// while deciding); else wait until the deadline: late. The arbiter never guesses.
  static StepVerdict judge(const StepConditions& step);

  /// A fallback of this cause fails closed: every later step of the mission gets the fallback, and
  /// a resumed arbiter restores that latch from the log.
  static bool latches(FallbackCause cause);

  /// A command that carries no check is accounted for only as a fallback that says why: the
  /// arbiter never guesses silently (check-log holds every log to it).
  static bool explains(bool fallback, const std::string& reason) {
    return fallback && !reason.empty();
  }

 private:
  std::optional<std::size_t> declared_;
};

}  // namespace beliefguard
