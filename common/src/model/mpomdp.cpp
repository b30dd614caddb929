#include "beliefguard/model/mpomdp.hpp"

namespace beliefguard {
namespace {

template <typename NamesOf>
std::string joint_name(const JointSpace& space, std::size_t joint, NamesOf names_of) {
  std::string out;
  const std::vector<std::size_t> parts = space.decompose(joint);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += ',';
    out += names_of(i)[parts[i]];
  }
  return out;
}

}  // namespace

std::string Mpomdp::joint_action_name(std::size_t ja) const {
  return joint_name(joint_actions, ja,
                    [this](std::size_t i) -> const std::vector<std::string>& { return agents[i].actions; });
}

std::string Mpomdp::joint_observation_name(std::size_t jz) const {
  return joint_name(joint_observations, jz, [this](std::size_t i) -> const std::vector<std::string>& {
    return agents[i].observations;
  });
}

}  // namespace beliefguard
