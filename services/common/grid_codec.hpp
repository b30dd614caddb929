// The grid case study's values on the wire: beliefs flattened in robot order, observations and
// sensing per robot, and the model-specific receipt checks the transport cannot know.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/transport/messages.hpp"

namespace beliefguard::services {

/// Position of robot 0..n−1, then habitability, then sample (BeliefMsg's layout).
std::vector<double> flatten(const grid::GridBelief& b);
/// The message's belief, or nullopt (with `why`) when its shape does not fit the model.
std::optional<grid::GridBelief> unflatten(const grid::GridModel& model,
                                          const transport::BeliefMsg& m,
                                          std::string* why = nullptr);
transport::BeliefMsg make_belief_msg(const grid::GridModel& model,
                                     const grid::GridBelief& b,
                                     std::uint32_t step,
                                     std::int32_t last_command,
                                     std::uint32_t replica);

transport::SensingMsg to_sensing(std::uint32_t step, std::uint32_t agent, const grid::RobotObservation& z);
transport::ObservationMsg to_observation(const transport::SensingMsg& s);
grid::RobotObservation to_robot_observation(const transport::ObservationMsg& m);

/// "" when the observation fits the model (agent index, cells on the grid and free, readings only
/// for sensors the robot carries), else why not.
std::string check_observation(const grid::GridModel& model, const transport::ObservationMsg& m);

/// Robot index of `name` in the scenario, nullopt when there is none.
std::optional<std::size_t> robot_index(const grid::GridModel& model, const std::string& name);
/// Joint action from per-robot moves (first robot most significant, as GridModel::joint_actions).
std::size_t compose_joint_action(const std::vector<grid::Move>& moves);

/// Lower-case hex of a digest (JSON and status text carry 64-bit values as strings).
std::string hex_digest(std::uint64_t digest);

}  // namespace beliefguard::services
