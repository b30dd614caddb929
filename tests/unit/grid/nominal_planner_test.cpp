// Tests for the nominal planner: deterministic, reaches the sample under perfect motion and
// perfect knowledge, takes risks the filter must catch (P(habitable) = 0.5 is passable), detours
// around cells believed uninhabitable, and sends the Flipper ahead on the Segway's path.
#include "beliefguard/grid/nominal_planner.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace beliefguard::grid {
namespace {

// An open W×H room (walls on the border) with uav, flipper, segway at the given interior cells.
GridParams open_room(int w, int h, Cell uav, Cell flipper, Cell segway) {
  std::vector<bool> walls(static_cast<std::size_t>(w * h), false);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (x == 0 || y == 0 || x == w - 1 || y == h - 1)
        walls[static_cast<std::size_t>(y * w + x)] = true;
  GridParams p;
  p.map = GridMap(w, h, walls, 0.9);
  RobotSpec u{"uav", RobotRole::kScout, uav, SampleSensor{2.0, 0.9, 0.05},
              HabitabilitySensor{2.0, 0.65}};
  RobotSpec f{"flipper", RobotRole::kScout, flipper, SampleSensor{1.0, 0.6, 0.1},
              HabitabilitySensor{1.0, 0.95}};
  RobotSpec s{"segway", RobotRole::kCarrier, segway, std::nullopt, std::nullopt};
  p.robots = {u, f, s};
  return p;
}

// Point-mass positions, everything habitable, the sample known to be at `sample`.
GridBelief perfect_knowledge(const GridModel& model,
                             const std::vector<Cell>& positions,
                             Cell sample) {
  GridBelief b = model.initial_belief();
  const auto n = static_cast<Eigen::Index>(model.map().num_cells());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    b.position[i] = Eigen::VectorXd::Zero(n);
    b.position[i][positions[i]] = 1.0;
  }
  for (Cell c = 0; c < model.map().num_cells(); ++c)
    b.habitable[c] = model.map().is_wall(c) ? 0.0 : 1.0;
  b.sample = Eigen::VectorXd::Zero(n);
  b.sample[sample] = 1.0;
  return b;
}

Move segway_move(const GridModel& model, std::size_t joint) { return model.move_of(joint, 2); }

TEST(NominalPlanner, ScoutTasksFollowTheSensors) {
  const GridModel model(open_room(8, 8, 9, 10, 11));
  const NominalPlanner planner(model);
  EXPECT_EQ(planner.task(0), ScoutTask::kExploreSample);  // 0.85 sample vs 0.3 habitability
  EXPECT_EQ(planner.task(1), ScoutTask::kScoutPath);      // 0.9 habitability vs 0.5 sample
}

TEST(NominalPlanner, IsDeterministic) {
  const GridModel model(open_room(10, 9, 11, 12, 21));
  const NominalPlanner a(model), b(model);
  GridBelief belief = model.initial_belief();
  belief.sample[45] = 0.6;
  belief.sample /= belief.sample.sum();
  for (Cell c = 0; c < model.map().num_cells(); ++c) belief.habitable[c] = 0.3 + 0.05 * (c % 9);
  const std::size_t first = a.propose(belief);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(a.propose(belief), first);
    EXPECT_EQ(b.propose(belief), first);
  }
}

TEST(NominalPlanner, ReachesTheSampleUnderPerfectMotionAndKnowledge) {
  const GridModel model(open_room(12, 12, 13, 25, 14));
  const GridMap& map = model.map();
  const NominalPlanner planner(model);
  for (const Cell sample : {map.cell(10, 10), map.cell(1, 10), map.cell(10, 1), map.cell(2, 5)}) {
    std::vector<Cell> positions{13, 25, 14};
    const int shortest = std::abs(map.x(14) - map.x(sample)) + std::abs(map.y(14) - map.y(sample));
    int steps = 0;
    while (positions[2] != sample && steps < 100) {
      const std::size_t ja = planner.propose(perfect_knowledge(model, positions, sample));
      for (std::size_t i = 0; i < 3; ++i)
        positions[i] = map.target(positions[i], model.move_of(ja, i));
      ++steps;
    }
    EXPECT_EQ(positions[2], sample);
    EXPECT_EQ(steps, shortest) << "sample at " << sample;
  }
}

TEST(NominalPlanner, WaitsUntilTheSampleIsLikelyEnough) {
  const GridModel model(open_room(8, 8, 9, 10, 11));
  const NominalPlanner planner(model);
  GridBelief b = model.initial_belief();  // flat sample belief
  EXPECT_EQ(segway_move(model, planner.propose(b)), Move::kStay);
  b.sample *= 0.0;
  b.sample[model.map().cell(4, 1)] = 0.29;
  b.sample[model.map().cell(5, 5)] = 0.71;
  EXPECT_NE(segway_move(model, planner.propose(b)), Move::kStay);
}

TEST(NominalPlanner, EntersUnknownCellsButDetoursAroundLikelyBadOnes) {
  // Segway at (1,3), sample at (5,3) in a 7×7 room.
  const GridModel model(open_room(7, 7, 8, 15, 22));
  const GridMap& map = model.map();
  const NominalPlanner planner(model);
  GridBelief b = perfect_knowledge(model, {8, 15, 22}, map.cell(5, 3));
  // Unknown (0.5) ground straight ahead is passable: the nominal takes the risk.
  b.habitable[map.cell(2, 3)] = 0.5;
  EXPECT_EQ(segway_move(model, planner.propose(b)), Move::kEast);
  // Believed uninhabitable: the planner goes around (north first in the tie order).
  b.habitable[map.cell(2, 3)] = 0.2;
  const NominalPlan plan = planner.plan(b);
  EXPECT_EQ(segway_move(model, plan.joint_action), Move::kNorth);
  ASSERT_FALSE(plan.carrier_paths[2].empty());
  EXPECT_EQ(plan.carrier_paths[2].back(), map.cell(5, 3));
  for (Cell c : plan.carrier_paths[2]) EXPECT_NE(c, map.cell(2, 3));
}

TEST(NominalPlanner, FlipperScoutsAheadOnTheSegwaysPath) {
  const GridModel model(open_room(9, 5, 10, 19, 20));  // uav (1,1), flipper (1,2), segway (2,2)
  const GridMap& map = model.map();
  const NominalPlanner planner(model);
  GridBelief b = perfect_knowledge(model, {10, 19, 20}, map.cell(7, 2));
  b.habitable[map.cell(5, 1)] = 0.5;  // beside the straight path (landing ring of (5,2))
  const NominalPlan plan = planner.plan(b);
  EXPECT_EQ(plan.targets[1], map.cell(5, 1));
  EXPECT_EQ(model.move_of(plan.joint_action, 1), Move::kNorth);  // shortest path, north first
}

TEST(NominalPlanner, UavHeadsForTheMostUncertainFootprint) {
  const GridModel model(open_room(12, 12, 13, 25, 14));
  const GridMap& map = model.map();
  const NominalPlanner planner(model);
  GridBelief b = model.initial_belief();
  // Half the mass in the far corner: "is it in this footprint?" is most uncertain there.
  const Cell corner = map.cell(9, 9);
  b.sample *= 0.5 / b.sample.sum();
  b.sample[corner] += 0.5;
  const NominalPlan plan = planner.plan(b);
  const Cell t = plan.targets[0];
  EXPECT_LE(std::abs(map.x(t) - 9) + std::abs(map.y(t) - 9), 3) << "target " << t;
  const Move m = model.move_of(plan.joint_action, 0);
  EXPECT_TRUE(m == Move::kSouth || m == Move::kEast);
}

}  // namespace
}  // namespace beliefguard::grid
