// A flat model behind the MissionModel interface: the calls shield --closed-loop makes.
#include "beliefguard/sim/flat_mission_model.hpp"

#include <cassert>
#include <cmath>
#include <stdexcept>

#include "beliefguard/belief/belief_filter.hpp"
#include "beliefguard/synthesis/fallback_policy.hpp"

namespace beliefguard::sim {
namespace {

class FlatBeliefState final : public BeliefState {
 public:
  explicit FlatBeliefState(Belief b) : b_(std::move(b)) {}
  std::unique_ptr<BeliefState> clone() const override {
    return std::make_unique<FlatBeliefState>(b_);
  }
  std::vector<double> values() const override {
    return std::vector<double>(b_.data(), b_.data() + b_.size());
  }
  const Belief& belief() const { return b_; }

 private:
  Belief b_;
};

class FlatMissionTruth final : public MissionTruth {
 public:
  FlatMissionTruth(const FlatMissionModel& model, std::uint64_t seed)
      : model_(model), truth_(model.mpomdp(), seed) {}
  const std::optional<JointObservation>& observation() const override { return z_; }
  void execute(std::size_t joint_action) override {
    const std::size_t jz = truth_.step(joint_action);
    JointObservation z;
    for (std::size_t i = 0; i < model_.num_agents(); ++i)
      z.emplace_back(
          static_cast<std::uint32_t>(model_.mpomdp().joint_observations.component(jz, i)));
    z_ = std::move(z);
  }
  std::optional<Outcome> outcome() const override { return std::nullopt; }

 private:
  const FlatMissionModel& model_;
  FlatTruth truth_;
  std::optional<JointObservation> z_;
};

}  // namespace

FlatMissionModel::FlatMissionModel(Mpomdp model,
                                   FlatDecisionSettings settings,
                                   std::size_t steps,
                                   std::uint64_t identity)
    : MissionModel(identity),
      model_(std::move(model)),
      settings_(std::move(settings)),
      steps_(steps) {
  (void)LinearClassK(settings_.alpha0);  // throws std::invalid_argument outside (0, 1)
  (void)FallbackPolicy(settings_.fallback, model_.num_joint_actions());  // throws out of range
  if (steps_ == 0) throw std::invalid_argument("a flat mission needs at least 1 step");
  names_ = flat_agent_names(model_);
}

std::vector<std::string> flat_agent_names(const Mpomdp& model) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < model.num_agents(); ++i)
    names.push_back(model.agents[i].name.empty() ? std::to_string(i) : model.agents[i].name);
  return names;
}

const Belief& FlatMissionModel::flat_belief(const BeliefState& b) {
  assert(dynamic_cast<const FlatBeliefState*>(&b) != nullptr);
  return static_cast<const FlatBeliefState&>(b).belief();
}

std::unique_ptr<BeliefState> FlatMissionModel::wrap(Belief b) {
  return std::make_unique<FlatBeliefState>(std::move(b));
}

std::size_t FlatMissionModel::joint_observation(const JointObservation& z) const {
  std::vector<std::size_t> parts;
  for (const LocalObservation& o : z) parts.push_back(std::get<std::uint32_t>(o));
  return model_.joint_observations.compose(parts);
}

std::string FlatMissionModel::local_action_name(std::size_t agent, std::size_t local_action) const {
  const std::vector<std::string>& names = model_.agents[agent].actions;
  return local_action < names.size() ? names[local_action] : std::to_string(local_action);
}

std::string FlatMissionModel::check_observation(std::size_t agent,
                                                const LocalObservation& z) const {
  if (agent >= model_.num_agents())
    return "agent " + std::to_string(agent) + " out of range (" +
           std::to_string(model_.num_agents()) + " agents)";
  const auto* index = std::get_if<std::uint32_t>(&z);
  if (!index) return "grid readings in a flat model's mission";
  const std::size_t count = model_.joint_observations.radix(agent);
  if (*index >= count)
    return "observation " + std::to_string(*index) + " out of range (agent " + names_[agent] +
           " has " + std::to_string(count) + ")";
  return {};
}

std::unique_ptr<BeliefState> FlatMissionModel::update(const BeliefState& b,
                                                      std::size_t joint_action,
                                                      const JointObservation& z) const {
  std::optional<Belief> next =
      try_update(model_, flat_belief(b), joint_action, joint_observation(z));
  return next ? wrap(std::move(*next)) : nullptr;
}

std::unique_ptr<BeliefState> FlatMissionModel::from_values(const std::vector<double>& values,
                                                           std::string* why) const {
  if (values.size() != model_.num_states()) {
    if (why)
      *why = "belief of " + std::to_string(values.size()) + " values; the model has " +
             std::to_string(model_.num_states()) + " states";
    return nullptr;
  }
  return wrap(
      Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size())));
}

std::vector<double> FlatMissionModel::h(const BeliefState& b) const {
  return constraint_h(settings_.constraints, flat_belief(b));
}

MissionDecision FlatMissionModel::decide(const BeliefState& b,
                                         const PreviousBelief* previous,
                                         std::optional<std::size_t> proposed) const {
  std::optional<PreviousStep> before;
  if (previous)
    before = PreviousStep{flat_belief(previous->belief), joint_observation(previous->observation)};
  MissionDecision d;
  d.report =
      decide_flat_step(model_, settings_, flat_belief(b), before ? &*before : nullptr, proposed);
  d.h = h(b);
  d.h_min = d.h.empty() ? 0.0 : min_h(d.h);
  return d;
}

std::optional<std::size_t> FlatMissionModel::most_rewarding_unsafe(const BeliefState& b) const {
  // A flat model lists its joint actions: its decision judges every one.
  return most_rewarding_inadmissible(decide(b, nullptr, propose(b)).report);
}

std::unique_ptr<MissionTruth> FlatMissionModel::truth(std::uint64_t seed) const {
  return std::make_unique<FlatMissionTruth>(*this, seed);
}

}  // namespace beliefguard::sim
