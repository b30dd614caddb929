// A flat .pomdp/.dpomdp model with its safety spec as a MissionModel: the sparse joint belief, the
// spec's barriers, the myopic nominal planner and FlatTruth, through the functions
// `shield --closed-loop` uses.
#pragma once

#include "beliefguard/model/mpomdp.hpp"
#include "beliefguard/sim/flat_mission.hpp"
#include "beliefguard/sim/mission_model.hpp"

namespace beliefguard::sim {

/// The agents' names as a flat mission calls them: the model file's, or the index where it names
/// none.
std::vector<std::string> flat_agent_names(const Mpomdp& model);

class FlatMissionModel final : public MissionModel {
 public:
  /// `settings.constraints` are the spec's barriers for `settings.algorithm` (constraints_for);
  /// a mission ends after `steps` steps. Throws std::invalid_argument for α outside (0, 1), a
  /// fallback that is not a joint action, or no steps.
  FlatMissionModel(Mpomdp model,
                   FlatDecisionSettings settings,
                   std::size_t steps,
                   std::uint64_t identity);

  const Mpomdp& mpomdp() const { return model_; }
  const FlatDecisionSettings& settings() const { return settings_; }
  static const Belief& flat_belief(const BeliefState& b);
  static std::unique_ptr<BeliefState> wrap(Belief b);
  /// The joint observation index of the agents' local observations.
  std::size_t joint_observation(const JointObservation& z) const;

  ModelKind kind() const override { return ModelKind::kFlat; }
  std::size_t num_agents() const override { return model_.num_agents(); }
  const std::vector<std::string>& agent_names() const override { return names_; }
  std::size_t num_joint_actions() const override { return model_.num_joint_actions(); }
  std::size_t num_local_actions(std::size_t agent) const override {
    return model_.joint_actions.radix(agent);
  }
  std::size_t local_action(std::size_t joint_action, std::size_t agent) const override {
    return model_.joint_actions.component(joint_action, agent);
  }
  std::string local_action_name(std::size_t agent, std::size_t local_action) const override;
  bool observes_at_start() const override { return false; }
  std::string check_observation(std::size_t agent, const LocalObservation& z) const override;
  std::unique_ptr<BeliefState> prior() const override { return wrap(model_.start); }
  std::unique_ptr<BeliefState> update(const BeliefState& b,
                                      std::size_t joint_action,
                                      const JointObservation& z) const override;
  std::unique_ptr<BeliefState> from_values(const std::vector<double>& values,
                                           std::string* why) const override;
  std::vector<double> h(const BeliefState& b) const override;
  std::size_t propose(const BeliefState& b) const override {
    return myopic_action(model_, flat_belief(b));
  }
  MissionDecision decide(const BeliefState& b,
                         const PreviousBelief* previous,
                         std::optional<std::size_t> proposed) const override;
  Algorithm algorithm() const override { return settings_.algorithm; }
  Lookahead lookahead() const override { return settings_.lookahead; }
  std::optional<std::size_t> fallback() const override { return settings_.fallback; }
  std::size_t step_limit() const override { return steps_; }
  Outcome outcome_at_limit() const override { return Outcome::kCompleted; }
  std::unique_ptr<MissionTruth> truth(std::uint64_t seed) const override;
  std::optional<std::size_t> most_rewarding_unsafe(const BeliefState& b) const override;
  std::optional<MapView> map_view(const BeliefState& /*b*/) const override { return std::nullopt; }

 private:
  Mpomdp model_;
  FlatDecisionSettings settings_;
  std::size_t steps_;
  std::vector<std::string> names_;
};

}  // namespace beliefguard::sim
