// The arbiter's side of the decision log: the lines it writes (start, one per step, the events,
// the end), each on disk before anyone can act on it, and what a resumed arbiter rebuilds from an
// earlier arbiter's log.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "belief_safety_count.hpp"
#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/synthesis/fallback_policy.hpp"
#include "beliefguard/transport/messages.hpp"
#include "decision_log.hpp"
#include "decision_log_format.hpp"
#include "step_inputs.hpp"

namespace beliefguard::services {

/// What the arbiter did over the mission (the end line of the decision log carries it too).
struct ArbiterSummary {
  std::string outcome;  // the world's, "" until it ended
  std::uint32_t steps = 0;
  std::uint64_t decisions = 0;
  std::uint64_t interventions = 0;  // commanded != proposed (a fallback without proposal counts)
  std::uint64_t constraint_violations =
      0;  // commanded inadmissible although some action was admissible
  std::uint64_t belief_safety_violations = 0;
  std::uint64_t fallbacks = 0;
  std::uint64_t dropped_proposals =
      0;                            // out of range, a different second one, or for a decided step
  std::uint64_t agents_lost = 0;    // times an agent was declared lost
  std::uint64_t agent_clashes = 0;  // times two live processes claimed one agent

  /// Counts one commanded step, live or read back from the log alike.
  void count(const transport::CommandMsg& c, bool constraint_violation);
};

/// The start line of a mission: what it is, so a resume or a replay can tell.
LogStart start_line(const sim::MissionModel& model,
                    const FallbackPolicy& fallback,
                    const std::string& scenario,
                    std::uint64_t seed,
                    std::chrono::milliseconds step_timeout);

/// Throws std::invalid_argument when `state` was logged for another scenario, mission, seed,
/// algorithm or lookahead than `mine`.
void check_resumable(const DecisionLogState& state, const LogStart& mine);
/// The counters the logged mission adds up to (the end line's; not the dropped proposals).
ArbiterSummary summary_of(const DecisionLogState& state);
/// The first fallback in the log that fails closed: fail closed stays latched across a restart.
std::optional<LatchedFallback> latch_of(const DecisionLogState& state);
/// The logged commands to publish again, stamped for `model`: the last 1000 (the command writer's
/// transient-local depth in deploy/qos), as many as a late joiner could get from the first arbiter.
std::vector<transport::CommandMsg> commands_to_republish(const DecisionLogState& state,
                                                         const sim::MissionModel& model);

/// Writes the lines; `out` (nullable) must outlive it.
class DecisionJournal {
 public:
  DecisionJournal(const sim::MissionModel& model, std::ostream* out) : model_(model), log_(out) {}
  bool enabled() const { return log_.enabled(); }

  /// The first line. A log that cannot take it refuses the first decision instead.
  void start(const LogStart& line) { (void)log_.write(line); }
  /// The line of a step decided on its inputs (`in` holds its belief and proposal).
  void decision(const transport::CommandMsg& c,
                const StepInput& in,
                const sim::MissionDecision& d,
                const BeliefSafetyCount& safety);
  /// The line of a step commanded the fallback.
  void fallback(const transport::CommandMsg& c,
                const StepInput& in,
                FallbackCause cause,
                const BeliefSafetyCount& safety);
  /// Writes one line and flushes; throws std::runtime_error when the log cannot take it (the
  /// command then stays unpublished).
  void write(const DecisionLogRecord& line);
  /// The end line. The mission is over: a failed end line does not stop it.
  void end(const ArbiterSummary& summary);

 private:
  const sim::MissionModel& model_;
  DecisionLogWriter log_;
};

}  // namespace beliefguard::services
