// The safety arbiter: for each step, the belief b^t and a proposal in, the mission's algorithm
// (Algorithm 1, 2 or 3) through its model, the command with its report out, one decision-log line
// per step. It never guesses: a late, missing or inconsistent input gets the fallback, with the
// reason. The step loop lives here; the inputs, the agents' liveness, the belief-safety count and
// the journal are parts of their own.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "agent_liveness.hpp"
#include "belief_safety_count.hpp"
#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/synthesis/fallback_policy.hpp"
#include "beliefguard/transport/transport.hpp"
#include "decision_journal.hpp"
#include "decision_log.hpp"
#include "node.hpp"
#include "status.hpp"
#include "step_inputs.hpp"

namespace beliefguard::services {

struct ArbiterOptions {
  std::chrono::milliseconds step_timeout{5000};
  std::uint64_t seed = 1;  // for the decision log's header (replay)
  std::string scenario;    // the scenario or model file, for the header
  /// An agent silent (no status; heartbeats every 250 ms) for longer than this, while the mission
  /// is stalled as long, is lost: a slow agent on a busy machine is not mistaken for a dead one.
  /// 1 s: the writers' liveliness lease in deploy/qos.
  std::chrono::milliseconds agent_lease{1000};
  /// Keep every step's commanded and proposed joint action for commanded()/proposed() (tests): that
  /// grows with the steps, so the process leaves it off (the decision log holds them all).
  bool keep_history = false;
};

class ArbiterService final : public Node {
 public:
  /// The algorithm, lookahead and fallback are the model's (load_mission checked them).
  /// `decision_log` (nullable) gets the JSON lines, each flushed before its command is published
  /// (write-ahead); it must outlive the node. `resume` (nullable): what an earlier arbiter of this
  /// mission logged — the counters and the next step are rebuilt from it, its commands published
  /// again (receivers ignore repeats) and the mission continues; throws std::invalid_argument when
  /// it was written for another mission, seed, algorithm or lookahead.
  ArbiterService(const sim::MissionModel& model,
                 ArbiterOptions options,
                 transport::Transport& transport,
                 std::ostream* decision_log,
                 const DecisionLogState* resume = nullptr);

  void poll(Clock::time_point now) override;
  bool done() const override { return finished_ || !gate_.refused().empty(); }
  int exit_code() const override {
    return !gate_.refused().empty() ? 2 : summary_.outcome == "aborted" ? 1 : 0;
  }

  Health health() const override;

  const ArbiterSummary& summary() const { return summary_; }
  /// The commanded joint action of every decided step, in step order (empty unless keep_history).
  const std::vector<std::uint32_t>& commanded() const { return commanded_; }
  const std::vector<std::int32_t>& proposed() const { return proposed_; }
  /// Robots whose agent is lost now.
  std::vector<std::string> lost_agents() const { return liveness_.lost(); }

 private:
  void resume_from(const DecisionLogState& state);
  void take_inputs(Clock::time_point now);
  void take_heartbeats(Clock::time_point now);
  void take_clock(Clock::time_point now);
  void take_status();
  void take_proposals();
  void warn_dropped(const transport::ProposalMsg& p, ProposalFate fate);
  void take_observations();
  void note_digest(std::uint32_t step, std::uint32_t replica, std::uint64_t digest);
  void on_belief(const transport::BeliefMsg& m);
  void check_agents(Clock::time_point now);
  void report(const std::vector<LivenessNews>& news);
  void latch(LatchedFallback fallback);

  bool try_decide(Clock::time_point now);
  /// "replica A DIGEST, replica B DIGEST" for the first two that differ on the step's belief.
  std::optional<std::string> disagreeing_digests(const StepInput& in) const;
  std::string fallback_reason(FallbackCause cause, const StepInput& in) const;
  void decide_step(StepInput& in, std::unique_ptr<sim::BeliefState> b);
  void command_fallback(StepInput& in, FallbackCause cause, const std::string& reason);
  void publish_views(const sim::BeliefState* b, const transport::CommandMsg& c);
  void close_step(const transport::CommandMsg& c, std::optional<std::uint64_t> used_digest);
  void finish_when_over(Clock::time_point now);
  void finish();

  const sim::MissionModel& model_;
  ArbiterOptions options_;
  transport::Transport& transport_;
  const FallbackPolicy fallback_;
  bool paper_ = false;
  Heartbeat heartbeat_;  // agents tell one arbiter from two by it
  MissionGate gate_;
  DecisionJournal journal_;
  StepInputs inputs_;
  AgentLiveness liveness_;
  BeliefSafetyCount safety_;
  std::uint32_t step_ = 0;                             // the step to decide
  std::unique_ptr<sim::BeliefState> previous_belief_;  // b^{t−1} (paper lookahead)
  std::optional<std::uint32_t> previous_step_;
  std::optional<std::uint32_t>
      resume_previous_;                     // resumed (paper): the step whose belief is b^{t−1}
  std::optional<LatchedFallback> latched_;  // every later step gets the fallback (fail closed)
  ClockState clock_;                        // the world's clock: started, and the end
  std::optional<Clock::time_point> end_seen_;
  bool finished_ = false;
  ArbiterSummary summary_;
  std::vector<std::uint32_t> commanded_;          // keep_history only
  std::vector<std::int32_t> proposed_;            // keep_history only
  std::vector<transport::CommandMsg> republish_;  // resumed: the logged commands, sent once
  std::optional<sim::MapView> shown_;             // the map last published (grid missions)
};

}  // namespace beliefguard::services
