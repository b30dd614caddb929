// The grid case study as a MissionModel: the factored belief, the carriers' barriers, the case
// study's nominal planner and GridTruth, through the same functions run_mission uses.
#pragma once

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/grid/nominal_planner.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/sim/mission_model.hpp"

namespace beliefguard::sim {

class GridMissionModel final : public MissionModel {
 public:
  /// Throws std::invalid_argument for bad parameters or settings, and for `greedy` with several
  /// carriers (Algorithm 1 judges one barrier).
  GridMissionModel(grid::GridParams params,
                   MissionSettings settings,
                   Algorithm algorithm,
                   std::uint64_t identity);

  const grid::GridModel& grid() const { return model_; }
  const MissionSettings& settings() const { return settings_; }
  static const grid::GridBelief& grid_belief(const BeliefState& b);
  static std::unique_ptr<BeliefState> wrap(grid::GridBelief b);

  ModelKind kind() const override { return ModelKind::kGrid; }
  std::size_t num_agents() const override { return model_.num_robots(); }
  const std::vector<std::string>& agent_names() const override { return names_; }
  std::size_t num_joint_actions() const override { return model_.joint_actions().size(); }
  std::size_t num_local_actions(std::size_t) const override { return grid::kNumMoves; }
  std::size_t local_action(std::size_t joint_action, std::size_t agent) const override;
  std::string local_action_name(std::size_t agent, std::size_t local_action) const override;
  bool observes_at_start() const override { return true; }
  std::string check_observation(std::size_t agent, const LocalObservation& z) const override;
  std::unique_ptr<BeliefState> prior() const override;
  std::unique_ptr<BeliefState> update(const BeliefState& b,
                                      std::size_t joint_action,
                                      const JointObservation& z) const override;
  std::unique_ptr<BeliefState> from_values(const std::vector<double>& values,
                                           std::string* why) const override;
  std::vector<double> h(const BeliefState& b) const override;
  std::size_t propose(const BeliefState& b) const override;
  MissionDecision decide(const BeliefState& b,
                         const PreviousBelief* previous,
                         std::optional<std::size_t> proposed) const override;
  Algorithm algorithm() const override { return algorithm_; }
  Lookahead lookahead() const override { return settings_.lookahead; }
  std::optional<std::size_t> fallback() const override { return settings_.fallback; }
  std::size_t step_limit() const override { return settings_.step_limit; }
  Outcome outcome_at_limit() const override { return Outcome::kTimeout; }
  std::unique_ptr<MissionTruth> truth(std::uint64_t seed) const override;
  std::optional<std::size_t> most_rewarding_unsafe(const BeliefState& b) const override;
  std::optional<MapView> map_view(const BeliefState& b) const override;

 private:
  grid::GridModel model_;
  MissionSettings settings_;
  Algorithm algorithm_;
  grid::NominalPlanner planner_;
  std::vector<std::string> names_;
};

}  // namespace beliefguard::sim
