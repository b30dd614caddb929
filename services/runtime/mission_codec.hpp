// A mission's values on the wire, for every model kind: local observations (a flat index or a grid
// robot's readings), beliefs with their identity and digest, commands with each agent's local
// action; and the model-level receipt checks the transport cannot know.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/transport/messages.hpp"
#include "beliefguard/transport/status_line.hpp"  // hex_digest

namespace beliefguard::services {

/// The world's sensing of agent `agent` at step `step`.
transport::SensingMsg to_sensing(const sim::MissionModel& model,
                                 std::uint32_t step,
                                 std::uint32_t agent,
                                 const sim::LocalObservation& z);
/// What an agent shares of its sensing: the same reading, as its observation.
transport::ObservationMsg to_observation(const transport::SensingMsg& s);
/// The observation's payload, or nullopt with `why` when it does not fit the model (kind, agent,
/// range, sensors).
std::optional<sim::LocalObservation> local_observation(const sim::MissionModel& model,
                                                       const transport::ObservationMsg& m,
                                                       std::string* why);

transport::BeliefMsg make_belief_msg(const sim::MissionModel& model,
                                     const sim::BeliefState& b,
                                     std::uint32_t step,
                                     std::int32_t last_command,
                                     std::uint32_t replica);
/// The message's belief, or nullptr with `why` when its shape does not fit the model.
std::unique_ptr<sim::BeliefState> belief_of(const sim::MissionModel& model,
                                            const transport::BeliefMsg& m,
                                            std::string* why = nullptr);

/// Each agent's local action in `joint_action` (CommandMsg::local_actions).
std::vector<std::uint32_t> local_actions(const sim::MissionModel& model, std::size_t joint_action);

}  // namespace beliefguard::services
