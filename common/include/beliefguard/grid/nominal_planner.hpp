// The nominal planner of the case study (paper §V): near-optimal under an assumption of perfect
// motion. Carriers follow a shortest path toward the most likely sample cell over cells not
// believed uninhabitable; scouts go where their sensors gain the most information (the carrier's
// path first). It ignores motion noise and the 95% requirement on purpose: that is what the filter
// is for.
#pragma once

#include <cstddef>
#include <vector>

#include "beliefguard/grid/grid_model.hpp"

namespace beliefguard::grid {

struct NominalPlannerOptions {
  /// Carriers treat a cell as passable when P(habitable) ≥ this (risk-tolerant: below 0.95 on
  /// purpose).
  double passable_probability = 0.5;
  /// Carriers set off once the most likely sample cell holds at least this much of the sample's
  /// mass; before that they wait (a single false alarm of the UAV is worth ~0.17 on 12×12).
  double sample_confidence = 0.3;
  /// A scout's target score loses this much per step of distance (the score is in bits).
  double distance_cost = 0.02;
  /// A habitability belief within this of 0 or 1 counts as known; path scouts look for others.
  double known_margin = 0.02;
};

/// How the planner uses a scout, from its sensors: a path scout's habitability sensor is more
/// informative (|2·accuracy − 1|) than its sample sensor (hit − false alarm); otherwise it explores
/// for the sample.
enum class ScoutTask { kExploreSample, kScoutPath };

/// What the planner intends this step (for pictures and tests; propose() returns the action).
struct NominalPlan {
  std::size_t joint_action = 0;
  std::vector<Cell> believed;  // argmax of each robot's position distribution
  std::vector<Cell> targets;   // per robot: where it is heading (its own cell when waiting)
  // per robot: the planned path (carriers), from the next cell on
  std::vector<std::vector<Cell>> carrier_paths;
};

class NominalPlanner {
 public:
  /// Throws std::invalid_argument for options outside their ranges.
  explicit NominalPlanner(const GridModel& model, NominalPlannerOptions options = {});
  /// The proposed joint action at belief b (deterministic).
  std::size_t propose(const GridBelief& b) const { return plan(b).joint_action; }
  NominalPlan plan(const GridBelief& b) const;
  ScoutTask task(std::size_t robot) const { return tasks_[robot]; }

 private:
  // The three roles in turn; a role's robots set their targets and moves, and each scout marks
  // its target taken.
  void plan_carriers(const GridBelief& b, NominalPlan& plan, std::vector<Move>& moves) const;
  void plan_path_scouts(const GridBelief& b,
                        NominalPlan& plan,
                        std::vector<Move>& moves,
                        std::vector<bool>& taken) const;
  void plan_sample_explorers(const GridBelief& b,
                             NominalPlan& plan,
                             std::vector<Move>& moves,
                             std::vector<bool>& taken) const;

  const GridModel& model_;
  NominalPlannerOptions options_;
  std::vector<ScoutTask> tasks_;  // per robot (carriers: unused)
};

}  // namespace beliefguard::grid
