// The nominal planner of the case study (paper §V): near-optimal under an assumption of perfect
// motion. Carriers follow a shortest path toward the most likely sample cell over cells not believed
// uninhabitable; scouts go where their sensors gain the most information (the carrier's path first).
// It ignores motion noise and the 95% requirement on purpose: that is what the filter is for.
#pragma once

#include <cstddef>

#include "beliefguard/grid/grid_model.hpp"

namespace beliefguard::grid {

struct NominalPlannerOptions {
  /// Carriers treat a cell as passable when P(habitable) ≥ this (risk-tolerant: below 0.95 on purpose).
  double passable_probability = 0.5;
};

class NominalPlanner {
 public:
  explicit NominalPlanner(const GridModel& model, NominalPlannerOptions options = {});
  /// The proposed joint action at belief b (deterministic).
  std::size_t propose(const GridBelief& b) const;

 private:
  const GridModel& model_;
  NominalPlannerOptions options_;
};

}  // namespace beliefguard::grid
