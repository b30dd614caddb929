// Collecting a step's inputs as they arrive, in any order and with repeats, and forgetting them
// once the step is decided.
#include "step_inputs.hpp"

#include <algorithm>
#include <utility>

namespace beliefguard::services {

bool StepInput::has_observations(std::size_t agents) const {
  return observations.size() == agents && std::all_of(observations.begin(), observations.end(),
                                                      [](const auto& o) { return o.has_value(); });
}

bool is_dropped(ProposalFate fate) {
  return fate != ProposalFate::kTaken && fate != ProposalFate::kRepeat;
}

bool StepInputs::open(std::uint32_t step, std::uint32_t undecided, Clock::time_point now) {
  if (step < undecided) return false;
  StepInput& in = open_[step];
  if (in.opened) return false;
  in.opened = now;
  return true;
}

bool StepInputs::add_digest(std::uint32_t step,
                            std::uint32_t replica,
                            std::uint64_t digest,
                            std::uint32_t undecided) {
  if (step < undecided) return false;
  std::map<std::uint32_t, std::uint64_t>& digests = open_[step].digests;
  const bool first = digests.empty();
  digests.emplace(replica, digest);
  return first;
}

void StepInputs::add_belief(const transport::BeliefMsg& m, std::uint32_t undecided) {
  if (m.step < undecided) return;
  StepInput& in = open_[m.step];
  if (!in.belief) in.belief = m;
}

ProposalFate StepInputs::add_proposal(const transport::ProposalMsg& p,
                                      std::uint32_t undecided,
                                      std::size_t num_joint_actions) {
  if (const auto it = decided_proposal_.find(p.step);
      it != decided_proposal_.end() && it->second == p.joint_action)
    return ProposalFate::kRepeat;
  if (const auto it = open_.find(p.step); it != open_.end() && it->second.proposal &&
                                          it->second.proposal->joint_action == p.joint_action &&
                                          it->second.proposal->source == p.source)
    return ProposalFate::kRepeat;
  if (p.step < undecided) return ProposalFate::kDecided;
  if (p.joint_action >= num_joint_actions) return ProposalFate::kOutOfRange;
  StepInput& in = open_[p.step];
  if (in.proposal)
    return in.proposal->joint_action == p.joint_action ? ProposalFate::kSecond
                                                       : ProposalFate::kConflicting;
  in.proposal = p;
  return ProposalFate::kTaken;
}

void StepInputs::add_observation(std::uint32_t step,
                                 std::size_t agent,
                                 sim::LocalObservation z,
                                 std::size_t num_agents,
                                 std::uint32_t undecided) {
  if (step < undecided) return;
  std::vector<std::optional<sim::LocalObservation>>& slots = open_[step].observations;
  slots.resize(num_agents);
  if (!slots[agent]) slots[agent] = std::move(z);
}

StepInput* StepInputs::find(std::uint32_t step) {
  const auto it = open_.find(step);
  return it == open_.end() ? nullptr : &it->second;
}

std::optional<std::uint64_t> StepInputs::used_digest(std::uint32_t step) const {
  const auto it = used_digest_.find(step);
  if (it == used_digest_.end()) return std::nullopt;
  return it->second;
}

void StepInputs::close(std::uint32_t step,
                       std::optional<std::uint32_t> proposal,
                       std::optional<std::uint64_t> used_digest) {
  if (used_digest) used_digest_[step] = *used_digest;
  if (proposal) decided_proposal_[step] = *proposal;
  open_.erase(open_.begin(), open_.upper_bound(step));
}

void StepInputs::forget_before(std::uint32_t floor) {
  used_digest_.erase(used_digest_.begin(), used_digest_.lower_bound(floor));
  decided_proposal_.erase(decided_proposal_.begin(), decided_proposal_.lower_bound(floor));
}

}  // namespace beliefguard::services
