// The safety arbiter: for each step, the belief b^t and a proposal in, the mission's algorithm
// (Algorithm 1, 2 or 3) through its model, the command with its report out, one decision-log line
// per step. It never guesses: a late, missing or inconsistent input gets the fallback, with the
// reason.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "beliefguard/sim/belief_safety_audit.hpp"
#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/synthesis/synthesis.hpp"
#include "beliefguard/transport/transport.hpp"
#include "decision_log.hpp"
#include "decision_log_format.hpp"
#include "node.hpp"
#include "status.hpp"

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

  const ArbiterSummary& summary() const { return summary_; }
  /// The commanded joint action of every decided step, in step order (empty unless keep_history).
  const std::vector<std::uint32_t>& commanded() const { return commanded_; }
  const std::vector<std::int32_t>& proposed() const { return proposed_; }
  /// Robots whose agent is lost now.
  std::vector<std::string> lost_agents() const;

 private:
  struct StepInputs {
    std::optional<transport::BeliefMsg> belief;      // the first that arrived
    std::map<std::uint32_t, std::uint64_t> digests;  // replica → digest (beliefs and status)
    std::optional<transport::ProposalMsg> proposal;
    std::vector<std::optional<sim::LocalObservation>> observations;  // paper lookahead only
    std::optional<Clock::time_point> opened;  // when the world opened the step
  };

  void take_inputs(Clock::time_point now);
  void note_digest(std::uint32_t step, std::uint32_t replica, std::uint64_t digest);
  void on_belief(const transport::BeliefMsg& m);
  bool try_decide(Clock::time_point now);
  void decide_step(StepInputs& in, const sim::BeliefState& b);
  void command_fallback(StepInputs& in, FallbackCause cause, const std::string& reason);
  void record_decision(const transport::CommandMsg& c);
  void forget_old_steps();
  void finish();
  void write_header();
  void resume_from(const DecisionLogState& state);
  /// Writes one line and flushes; throws when the log cannot take it (the command then stays
  /// unpublished).
  void write_line(const DecisionLogRecord& line);
  void note_alive(std::size_t robot, const std::string& incarnation, Clock::time_point now);
  void check_agents(Clock::time_point now);
  void check_clashes(Clock::time_point now);
  void mark_back(std::size_t robot, const std::string& evidence, Clock::time_point now);
  void add_safety_fields(LogDecision& line) const;

  struct AgentLife {
    // none before the mission started and it was heard from
    std::optional<Clock::time_point> last_seen;
    std::string incarnation;
    bool lost = false;
    std::uint32_t lost_at = 0;       // the step awaited when it was declared lost
    std::vector<std::string> clash;  // the incarnations heard while two or more live ones claim it
  };

  const sim::MissionModel& model_;
  ArbiterOptions options_;
  transport::Transport& transport_;
  DecisionLogWriter log_;
  bool paper_ = false;
  std::uint32_t step_ = 0;  // the step to decide
  std::map<std::uint32_t, StepInputs> inputs_;
  std::map<std::uint32_t, std::uint64_t> used_digest_;  // decided step → digest of the belief used
  std::unique_ptr<sim::BeliefState> previous_belief_;   // b^{t−1} (paper lookahead)
  std::optional<std::uint32_t> previous_step_;
  struct Latch {
    FallbackCause cause;
    std::string reason;
  };
  std::optional<Latch> latched_;  // every later step gets the fallback (fail closed)
  sim::BeliefSafetyAudit audit_;
  std::map<std::uint32_t, bool> judged_;  // belief steps counted for belief safety
  ClockState clock_;                      // the world's clock: started, and the end
  std::optional<Clock::time_point> end_seen_;
  bool finished_ = false;
  ArbiterSummary summary_;
  std::vector<std::uint32_t> commanded_;  // keep_history only
  std::vector<std::int32_t> proposed_;    // keep_history only
  std::map<std::uint32_t, std::uint32_t>
      recent_proposals_;           // decided step → its proposal (repeats dropped)
  std::vector<AgentLife> agents_;  // per robot
  IncarnationWatch incarnations_;  // the agents' heartbeats: a restart, or two processes?
  Clock::time_point activity_ = Clock::now();  // the last step opened or decided
  std::int32_t last_alive_ = -2;
  std::int32_t peak_alive_ = -1;                  // most live belief-topic writers seen at once
  std::vector<transport::CommandMsg> republish_;  // resumed: the logged commands, sent once
  // resumed (paper): the step whose belief is b^{t−1}
  std::optional<std::uint32_t> resume_previous_;
  bool resumed_ = false;
  std::set<std::uint32_t> digest_seen_;  // undecided steps some replica reported a belief of
  std::optional<Clock::time_point>
      first_started_;                            // when this arbiter first saw the mission running
  std::optional<std::uint32_t> judged_through_;  // resumed: beliefs up to here were counted already
  Heartbeat heartbeat_;                          // agents tell one arbiter from two by it
  MissionGate gate_;
  bool arbiter_clash_ = false;  // another live arbiter was heard (latched)
};

}  // namespace beliefguard::services
