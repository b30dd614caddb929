// A belief replica: a deterministic state machine over (observations of step t, command of step
// t−1) → b^t. Replicas fed the same inputs publish the same bits, which the digest lets anyone check.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/transport/transport.hpp"
#include "node.hpp"
#include "status.hpp"

namespace beliefguard::services {

struct BeliefOptions {
  std::uint32_t replica = 0;
  /// Observations are buffered at most this many steps ahead of the step being assembled.
  std::uint32_t window = 8;
  /// After the world's end, how long the replica may still take to publish the final belief; a
  /// replica stuck on an incomplete step then stops and reports failure.
  std::chrono::milliseconds end_grace{5000};
};

/// Every received observation is counted exactly once, in exactly one of these.
struct ObservationCounters {
  std::uint64_t accepted = 0;
  std::uint64_t malformed = 0;     // does not fit the model (agent, cells, sensors)
  std::uint64_t duplicate = 0;     // (step, agent) already held or already consumed
  std::uint64_t out_of_order = 0;  // beyond the buffering window
};

class BeliefService final : public Node {
 public:
  BeliefService(const grid::GridModel& model, BeliefOptions options, transport::Transport& transport);

  void poll(Clock::time_point now) override;
  bool done() const override { return (end_steps_ && next_step_ > *end_steps_) || stalled_; }
  int exit_code() const override { return failed_ || stalled_ ? 1 : 0; }

  /// The step whose belief is being assembled (every step below it has been published).
  std::uint32_t next_step() const { return next_step_; }
  const ObservationCounters& counters() const { return counters_; }
  const std::optional<grid::GridBelief>& belief() const { return belief_; }
  std::uint64_t updates() const { return updates_; }

 private:
  void on_observation(const transport::ObservationMsg& m);
  void on_command(const transport::CommandMsg& c);
  bool try_consume();

  const grid::GridModel& model_;
  BeliefOptions options_;
  transport::Transport& transport_;
  std::optional<grid::GridBelief> belief_;  // b^{next_step−1}; nullopt before b^0
  std::uint32_t next_step_ = 0;
  std::map<std::uint32_t, std::vector<std::optional<grid::RobotObservation>>> observations_;
  std::map<std::uint32_t, std::uint32_t> commands_;  // step → commanded joint action
  std::optional<std::uint32_t> end_steps_;
  std::optional<Clock::time_point> end_seen_;
  bool stalled_ = false;  // the mission ended with this replica's belief incomplete
  bool started_ = false;
  bool failed_ = false;  // an observation impossible under the model: the replica stops (fail closed)
  std::uint64_t updates_ = 0;
  ObservationCounters counters_;
  ReadyBeacon beacon_;
};

}  // namespace beliefguard::services
