// One agent's process: turns the world's sensing into the observation it shares with the team, and
// executes its own part (its local action) of each commanded joint action.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/transport/transport.hpp"
#include "node.hpp"
#include "status.hpp"

namespace beliefguard::agents {

struct AgentOptions {
  // the agent's name in the model (a scenario's robot, a .dpomdp agent or its index)
  std::string name;
  /// Fault injection for tests: steps whose observation this agent never publishes.
  std::set<std::uint32_t> skip_observation_steps;
  /// An observation no replica has formed the step of yet goes out again this often (see
  /// unconfirmed_).
  std::chrono::milliseconds observation_resend{1000};
};

class AgentNode final : public services::Node {
 public:
  /// Throws std::invalid_argument when the model has no agent of that name. Once two live arbiters
  /// are heard it executes its part of the model's fallback joint action instead of any command
  /// (no fallback: nothing).
  AgentNode(const sim::MissionModel& model, AgentOptions options, transport::Transport& transport);

  void poll(services::Clock::time_point now) override;
  bool done() const override;
  int exit_code() const override { return gate_.refused().empty() ? 0 : 2; }

  std::size_t robot() const { return robot_; }
  /// This process's heartbeat incarnation: it executes only steps the world opened to it.
  std::uint64_t incarnation() const { return heartbeat_.incarnation(); }
  std::uint64_t observations_published() const { return observations_published_; }
  std::uint64_t actuations_published() const { return actuations_published_; }
  /// Commands of steps the world had already closed when they arrived (a restarted agent gets the
  /// earlier steps' commands from the transient-local history): never executed.
  std::uint64_t stale_commands() const { return stale_commands_; }
  /// Commands not executed because two live arbiters were heard (their commands cannot be told
  /// apart).
  std::uint64_t refused_commands() const { return refused_commands_; }
  /// Observations sent again because no replica had formed their step's belief a resend period
  /// later.
  std::uint64_t observations_resent() const { return observations_resent_; }
  /// The step the world has open, as far as this agent knows.
  std::optional<std::uint32_t> open_step() const { return clock_.open_step; }

 private:
  const sim::MissionModel& model_;
  AgentOptions options_;
  transport::Transport& transport_;
  std::size_t robot_ = 0;
  void execute_open_command(services::Clock::time_point now);
  void actuate(std::uint32_t step, std::size_t joint_action);  // publishes this agent's part

  std::optional<std::uint32_t> last_sensed_;  // highest step whose sensing was handled
  // of last_sensed_, re-sent with the sensing
  std::optional<transport::ObservationMsg> last_observation_;
  std::map<std::uint32_t, transport::CommandMsg>
      pending_;                                 // commands waiting for their step to open
  std::optional<std::uint32_t> last_actuated_;  // highest step actuated
  services::ClockState clock_;                  // the open step and the end, from the world
  std::uint64_t observations_published_ = 0;
  std::uint64_t actuations_published_ = 0;
  std::uint64_t stale_commands_ = 0;
  std::uint64_t refused_commands_ = 0;
  std::uint64_t observations_resent_ = 0;
  // Observations whose step no replica has announced a belief of, by step (at most
  // kUnconfirmedKept). The world re-sends only the open step's sensing; a step can close without
  // its belief (a fallback needs none), and an observation published before the replicas matched a
  // restarted agent's writer (Fast DDS → Cyclone discovery takes seconds) would otherwise be lost
  // for good, and with it every later belief. The replicas drop the repeats as duplicates.
  std::map<std::uint32_t, transport::ObservationMsg> unconfirmed_;
  services::Clock::time_point unconfirmed_sent_{};
  services::Heartbeat heartbeat_;
  services::MissionGate gate_;
  // the newest step the world's clock opened to this incarnation: the only one it may execute
  std::optional<std::uint32_t> opened_to_me_;
  // what this agent executes once two arbiters are heard
  std::optional<std::size_t> fallback_alone_;
  services::IncarnationWatch arbiters_;  // the arbiters' heartbeats
  bool arbiter_clash_ = false;           // two live arbiters were heard (latched)
};

}  // namespace beliefguard::agents
