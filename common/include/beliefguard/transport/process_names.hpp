// The names a mission's processes go by: in heartbeats and status lines, keyrings, logs and the
// launcher. Built and read here only: "agent-<model agent name>", "belief-<replica>".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace beliefguard::transport {

inline constexpr std::string_view kAgentPrefix = "agent-";
inline constexpr std::string_view kReplicaPrefix = "belief-";

/// "agent-uav" for the model's agent "uav".
inline std::string agent_process(std::string_view agent) {
  return std::string(kAgentPrefix) + std::string(agent);
}

/// The agent a process name is of ("uav" for "agent-uav"); nullopt for any other process.
inline std::optional<std::string_view> agent_of(std::string_view process) {
  if (process.substr(0, kAgentPrefix.size()) != kAgentPrefix) return std::nullopt;
  return process.substr(kAgentPrefix.size());
}

/// "belief-0" for replica 0.
inline std::string replica_process(std::uint32_t replica) {
  return std::string(kReplicaPrefix) + std::to_string(replica);
}

/// True for a belief replica's process name.
inline bool is_replica_process(std::string_view process) {
  return process.substr(0, kReplicaPrefix.size()) == kReplicaPrefix;
}

}  // namespace beliefguard::transport
