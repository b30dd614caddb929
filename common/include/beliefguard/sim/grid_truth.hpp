// The grid mission's ground truth: the world drawn from the seed, the robots' true cells, and the
// motion and sensing streams. run_mission, the world process, the log replay and the bench all
// live a seed's mission through this one class, so they cannot drift apart.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/sim/outcome.hpp"

namespace beliefguard::sim {

class GridTruth {
 public:
  /// Draws the world (generate_world(seed)); the robots stand on their start cells. `model` must
  /// outlive the truth.
  GridTruth(const grid::GridModel& model, std::uint64_t seed);

  const grid::GridWorld& world() const { return world_; }
  const std::vector<grid::Cell>& positions() const { return positions_; }

  /// Every robot's sensing at the current cells (draws from the sensing stream).
  grid::GridObservation sense();
  /// Every robot's true move under `joint_action` (draws from the motion stream).
  void move(std::size_t joint_action);
  /// Failure as soon as a carrier stands on an uninhabitable cell (not redeemed by another reaching
  /// the sample), success when a carrier stands on the sample, nullopt otherwise.
  std::optional<Outcome> outcome() const;

 private:
  const grid::GridModel* model_;
  grid::GridWorld world_;
  std::mt19937_64 motion_rng_;
  std::mt19937_64 sensing_rng_;
  std::vector<grid::Cell> positions_;
};

}  // namespace beliefguard::sim
