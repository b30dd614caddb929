// The model-independent parts of MissionModel, and the mission identity.
#include "beliefguard/sim/mission_model.hpp"

namespace beliefguard::sim {

const char* to_string(ModelKind kind) { return kind == ModelKind::kFlat ? "flat" : "grid"; }

std::size_t MissionModel::joint_action(const std::vector<std::size_t>& local_actions) const {
  std::size_t joint = 0;
  for (std::size_t i = 0; i < local_actions.size(); ++i)
    joint = joint * num_local_actions(i) + local_actions[i];
  return joint;
}

std::optional<std::size_t> MissionModel::agent_index(const std::string& name) const {
  const std::vector<std::string>& names = agent_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  return std::nullopt;
}

std::uint64_t mission_identity(const std::vector<std::string>& file_contents) {
  std::uint64_t hash = 14695981039346656037ULL;
  auto mix = [&hash](unsigned char byte) {
    hash ^= byte;
    hash *= 1099511628211ULL;
  };
  for (const std::string& text : file_contents) {
    for (int shift = 0; shift < 64; shift += 8)
      mix(static_cast<unsigned char>(text.size() >> shift));
    for (char c : text) mix(static_cast<unsigned char>(c));
  }
  return hash;
}

}  // namespace beliefguard::sim
