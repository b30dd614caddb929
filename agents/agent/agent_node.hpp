// One robot's process: turns the world's raw sensing into the observation it shares with the team,
// and executes its own part of each commanded joint action.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/transport/transport.hpp"
#include "node.hpp"
#include "status.hpp"

namespace beliefguard::agents {

struct AgentOptions {
  std::string name;  // the robot's name in the scenario
  /// Fault injection for tests: steps whose observation this agent never publishes.
  std::set<std::uint32_t> skip_observation_steps;
};

class AgentNode final : public services::Node {
 public:
  /// Throws std::invalid_argument when the scenario has no robot of that name.
  AgentNode(const grid::GridModel& model, AgentOptions options, transport::Transport& transport);

  void poll(services::Clock::time_point now) override;
  bool done() const override;

  std::size_t robot() const { return robot_; }
  std::uint64_t observations_published() const { return observations_published_; }
  std::uint64_t actuations_published() const { return actuations_published_; }

 private:
  const grid::GridModel& model_;
  AgentOptions options_;
  transport::Transport& transport_;
  std::size_t robot_ = 0;
  std::optional<std::uint32_t> last_sensed_;    // highest step whose sensing was handled
  std::optional<std::uint32_t> last_actuated_;  // highest step actuated
  std::optional<std::uint32_t> end_steps_;      // the world's final step count, once it ended
  bool started_ = false;
  std::uint64_t observations_published_ = 0;
  std::uint64_t actuations_published_ = 0;
  services::ReadyBeacon beacon_;
};

}  // namespace beliefguard::agents
