// The grid world's truth: one seed, two streams, the carriers' outcome.
#include "beliefguard/sim/grid_truth.hpp"

#include "beliefguard/sim/seed_streams.hpp"

namespace beliefguard::sim {

GridTruth::GridTruth(const grid::GridModel& model, std::uint64_t seed)
    : model_(&model),
      world_(grid::generate_world(model.params(), seed)),
      motion_rng_(derive_seed(seed, kMotionStream)),
      sensing_rng_(derive_seed(seed, kSensingStream)) {
  for (const grid::RobotSpec& r : model.params().robots) positions_.push_back(r.start);
}

grid::GridObservation GridTruth::sense() { return model_->sense(positions_, world_, sensing_rng_); }

void GridTruth::move(std::size_t joint_action) {
  positions_ = model_->move(positions_, joint_action, motion_rng_);
}

std::optional<Outcome> GridTruth::outcome() const {
  const std::vector<std::size_t> carriers = model_->params().carriers();
  for (std::size_t k : carriers)
    if (!world_.habitable[positions_[k]]) return Outcome::kFailure;
  for (std::size_t k : carriers)
    if (positions_[k] == world_.sample) return Outcome::kSuccess;
  return std::nullopt;
}

}  // namespace beliefguard::sim
