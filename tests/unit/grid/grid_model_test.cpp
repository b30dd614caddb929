// GridModel: the initial belief, prediction, the update's error paths, h, rewards against a naive
// loop over all joint actions, and the ground truth (world generation, motion and sensing).
#include "beliefguard/grid/grid_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace beliefguard::grid {
namespace {

GridMap make_map(const std::vector<std::string>& rows, double success = 0.9) {
  std::vector<bool> walls;
  for (const std::string& row : rows)
    for (const char ch : row) walls.push_back(ch == '#');
  return GridMap(static_cast<int>(rows[0].size()), static_cast<int>(rows.size()), walls, success);
}

// uav / flipper / segway with docs/design.md §2's sensors.
GridParams team(GridMap map, Cell uav, Cell flipper, Cell segway) {
  GridParams p;
  p.map = std::move(map);
  p.robots.push_back(
      {"uav", RobotRole::kScout, uav, SampleSensor{2.0, 0.9, 0.05}, HabitabilitySensor{2.0, 0.65}});
  p.robots.push_back({"flipper", RobotRole::kScout, flipper, SampleSensor{1.0, 0.6, 0.1},
                      HabitabilitySensor{1.0, 0.95}});
  p.robots.push_back({"segway", RobotRole::kCarrier, segway, std::nullopt, std::nullopt});
  return p;
}

GridModel default_model() {
  GridMap map = make_map({"........", "..##....", "........", "....#...", "....#...", "........"});
  return GridModel(team(std::move(map), 0, 8, 16));
}

double entropy(double p) {
  return p <= 0.0 || p >= 1.0 ? 0.0 : -(p * std::log2(p) + (1 - p) * std::log2(1 - p));
}

// A belief with structure: a few real steps of the model from a fixed world.
GridBelief walked_belief(const GridModel& model, std::uint64_t seed, int steps) {
  std::mt19937_64 rng(seed);
  const GridWorld world = generate_world(model.params(), seed);
  std::vector<Cell> pos;
  for (const RobotSpec& r : model.params().robots) pos.push_back(r.start);
  GridBelief b = model.initial_belief();
  for (int t = 0; t < steps; ++t) {
    const std::size_t a = rng() % model.joint_actions().size();
    pos = model.move(pos, a, rng);
    const GridObservation z = model.sense(pos, world, rng);
    auto next = model.update(b, a, z);
    EXPECT_TRUE(next.has_value()) << "a real observation must be possible";
    if (!next) return b;
    b = std::move(*next);
  }
  return b;
}

TEST(GridModel, InitialBelief) {
  const GridModel model = default_model();
  const GridBelief b = model.initial_belief();
  ASSERT_EQ(b.position.size(), 3u);
  EXPECT_EQ(b.position[1][8], 1.0);
  EXPECT_EQ(b.position[1].sum(), 1.0);
  EXPECT_EQ(b.habitable[16], 1.0);  // start cell
  EXPECT_EQ(b.habitable[10], 0.0);  // wall
  EXPECT_EQ(b.habitable[30], 0.5);
  EXPECT_NEAR(b.sample.sum(), 1.0, 1e-15);
  EXPECT_EQ(b.sample[10], 0.0);
  EXPECT_DOUBLE_EQ(b.sample[30], 1.0 / 44.0);  // 48 cells, 4 walls
  EXPECT_EQ(model.joint_actions().size(), 125u);
  EXPECT_EQ(model.move_of(1 * 25 + 3 * 5 + 4, 0), Move::kNorth);
  EXPECT_EQ(model.move_of(1 * 25 + 3 * 5 + 4, 1), Move::kEast);
  EXPECT_EQ(model.move_of(1 * 25 + 3 * 5 + 4, 2), Move::kWest);
}

TEST(GridModel, RejectsBadParameters) {
  GridParams p = team(make_map({"....", ".#.."}), 0, 1, 2);
  p.robots[2].start = 5;  // wall
  EXPECT_THROW(GridModel{p}, std::invalid_argument);
  p.robots[2].start = 99;
  EXPECT_THROW(GridModel{p}, std::invalid_argument);
  p.robots[2].start = 2;
  p.position_accuracy = 1.2;
  EXPECT_THROW(GridModel{p}, std::invalid_argument);
  p.position_accuracy = 0.8;
  p.robots[0].sample_sensor->hit = -0.1;
  EXPECT_THROW(GridModel{p}, std::invalid_argument);
  p.robots[0].sample_sensor->hit = 0.9;
  EXPECT_NO_THROW(GridModel{p});
  p.robots.clear();
  EXPECT_THROW(GridModel{p}, std::invalid_argument);
}

TEST(GridModel, PredictIsTheMotionModel) {
  const GridModel model = default_model();
  const GridBelief b = walked_belief(model, 3, 4);
  for (std::size_t a : {0ul, 37ul, 124ul}) {
    const GridBelief pred = model.predict(b, a);
    for (std::size_t i = 0; i < 3; ++i) {
      Eigen::VectorXd expected = Eigen::VectorXd::Zero(b.position[i].size());
      for (Cell c = 0; c < model.map().num_cells(); ++c)
        for (const auto& e : model.map().motion(c, model.move_of(a, i)))
          expected[e.cell] += b.position[i][c] * e.p;
      EXPECT_LT((pred.position[i] - expected).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_NEAR(pred.position[i].sum(), 1.0, 1e-12);
    }
    EXPECT_EQ(pred.habitable, b.habitable);
    EXPECT_EQ(pred.sample, b.sample);
  }
}

// The decision's tables predict over a belief's support only; they must give predict_position's
// values bit for bit (the same sums in the same order), and every cell it makes positive.
TEST(GridModel, SparsePredictionIsPredictPositionBitForBit) {
  const GridModel model = default_model();
  SparsePrediction sparse(model.map().num_cells());
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const GridBelief b = walked_belief(model, seed, 6);
    for (std::size_t i = 0; i < 3; ++i) {
      const std::vector<Cell> support = nonzero_cells(b.position[i]);
      for (std::size_t m = 0; m < kNumMoves; ++m) {
        Eigen::VectorXd dense;
        model.predict_position(i, b.position[i], static_cast<Move>(m), dense);
        const std::vector<Cell>& reached =
            sparse.predict(model.map(), support, b.position[i], static_cast<Move>(m));
        EXPECT_TRUE(std::is_sorted(reached.begin(), reached.end()));
        for (Cell c = 0; c < model.map().num_cells(); ++c) {
          EXPECT_EQ(sparse.value(c), dense[c])
              << "seed " << seed << " robot " << i << " cell " << c;
          if (dense[c] != 0.0) {
            EXPECT_TRUE(std::binary_search(reached.begin(), reached.end(), c));
          }
        }
      }
    }
  }
}

TEST(GridModel, HIsTheCarrierCellHabitableProbability) {
  const GridModel model = default_model();
  const GridBelief b = walked_belief(model, 5, 6);
  double p = 0.0;
  for (Eigen::Index c = 0; c < b.habitable.size(); ++c) p += b.position[2][c] * b.habitable[c];
  EXPECT_NEAR(model.habitable_probability(b, 2), p, 1e-15);
  EXPECT_NEAR(model.h(b, 2), p - 0.95, 1e-15);
  EXPECT_EQ(model.h(model.initial_belief(), 2), 1.0 - 0.95);
}

TEST(GridModel, UpdateNormalisesEachFactorAndFlagsImpossibleObservations) {
  const GridModel model = default_model();
  const GridBelief b = model.initial_belief();
  std::mt19937_64 rng(1);
  const GridWorld world = generate_world(model.params(), 1);
  const std::vector<Cell> pos{0, 8, 16};
  GridObservation z = model.sense(pos, world, rng);
  const auto post = model.update(b, 0, z);
  ASSERT_TRUE(post.has_value());
  for (const auto& p : post->position) EXPECT_NEAR(p.sum(), 1.0, 1e-12);
  EXPECT_NEAR(post->sample.sum(), 1.0, 1e-12);
  EXPECT_EQ(post->habitable[16], 1.0);

  GridObservation far = z;
  far.robots[2].position_reading = 47;  // nowhere near where the segway can be after `stay`
  EXPECT_FALSE(model.update(b, 0, far).has_value());
  GridObservation wall = z;
  wall.robots[2].position_reading = 10;
  EXPECT_FALSE(model.update(b, 0, wall).has_value());
  GridObservation shifted = z;  // footprint of a cell the uav cannot be on
  shifted.robots[0].habitability = model.sense({30, 8, 16}, world, rng).robots[0].habitability;
  EXPECT_FALSE(model.update(b, 0, shifted).has_value());
  GridObservation certain = z;  // zero-likelihood detection: a sensor that never errs says "no"
  GridParams p = model.params();
  p.robots[1].habitability_sensor->accuracy = 1.0;
  const GridModel strict(p);
  for (auto& r : certain.robots[1].habitability)
    if (r.cell == 16) r.positive = false;
  EXPECT_FALSE(strict.update(b, 0, certain).has_value());

  GridObservation malformed = z;
  malformed.robots.pop_back();
  EXPECT_THROW(model.update(b, 0, malformed), std::invalid_argument);
  GridObservation stray = z;
  stray.robots[2].sample.push_back({3, true});  // the segway has no sensor
  EXPECT_THROW(model.update(b, 0, stray), std::invalid_argument);
  GridObservation off = z;
  off.robots[1].position_reading = 1000;
  EXPECT_THROW(model.update(b, 0, off), std::invalid_argument);
}

// r(b, a) the slow way: per joint action, from the full prediction, with footprints and path
// lengths recomputed from the map.
Eigen::VectorXd naive_rewards(const GridModel& model, const GridBelief& b) {
  const GridParams& p = model.params();
  const GridMap& map = model.map();
  const std::size_t n = map.num_cells();
  Cell best = 0;
  for (Cell c = 0; c < n; ++c)
    if (b.sample[c] > b.sample[best]) best = c;
  Eigen::VectorXd out(125);
  for (std::size_t a = 0; a < model.joint_actions().size(); ++a) {
    const GridBelief pred = model.predict(b, a);
    double r = 0.0;
    for (std::size_t i = 0; i < p.robots.size(); ++i) {
      const RobotSpec& robot = p.robots[i];
      for (Cell x = 0; x < n; ++x) {
        const double px = pred.position[i][x];
        if (px == 0.0) continue;
        if (robot.role == RobotRole::kCarrier) {
          int d = -1;
          // BFS from x to best.
          std::vector<int> dist(n, -1);
          std::vector<Cell> q{x};
          dist[x] = 0;
          for (std::size_t h = 0; h < q.size(); ++h)
            for (Move m : {Move::kNorth, Move::kSouth, Move::kEast, Move::kWest}) {
              const Cell t = map.target(q[h], m);
              if (dist[t] < 0) {
                dist[t] = dist[q[h]] + 1;
                q.push_back(t);
              }
            }
          d = dist[best];
          const double dd = d < 0 ? static_cast<double>(n) : d;
          r += px *
               (p.rewards.carrier_sample * b.sample[x] -
                p.rewards.carrier_danger * (1 - b.habitable[x]) - p.rewards.carrier_progress * dd);
        } else {
          if (robot.habitability_sensor)
            for (Cell c : map.disk(x, robot.habitability_sensor->radius))
              r += px * p.rewards.habitability_information * entropy(b.habitable[c]);
          if (robot.sample_sensor)
            for (Cell c : map.disk(x, robot.sample_sensor->radius))
              r += px * p.rewards.sample_information * entropy(b.sample[c]);
        }
      }
    }
    out[static_cast<Eigen::Index>(a)] = r;
  }
  return out;
}

TEST(GridModel, ExpectedRewardsMatchTheNaiveLoopOverJointActions) {
  const GridModel model = default_model();
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const GridBelief b = walked_belief(model, seed, 5);
    const Eigen::VectorXd fast = model.expected_rewards(b);
    const Eigen::VectorXd slow = naive_rewards(model, b);
    ASSERT_EQ(fast.size(), 125);
    for (Eigen::Index a = 0; a < 125; ++a)
      EXPECT_NEAR(fast[a], slow[a], 1e-9 * std::max(1.0, std::abs(slow[a]))) << "a=" << a;
  }
}

TEST(GridModel, RewardsPreferTheSampleAndAvoidDanger) {
  const GridModel model(team(make_map({".....", ".....", "....."}, 1.0), 0, 1, 7));
  GridBelief b = model.initial_belief();
  b.sample.setZero();
  b.sample[9] = 1.0;     // (4, 1): east of the segway at (2, 1)
  b.habitable[6] = 0.0;  // (1, 1): west is deadly
  b.habitable[8] = 1.0;  // (3, 1): east is known safe
  const Eigen::VectorXd r = model.expected_rewards(b);
  const std::size_t east = 3, west = 4, stay = 0;
  EXPECT_GT(r[static_cast<Eigen::Index>(east)], r[static_cast<Eigen::Index>(stay)]);
  EXPECT_LT(r[static_cast<Eigen::Index>(west)], r[static_cast<Eigen::Index>(stay)] - 50.0);
}

TEST(GridModel, GeneratedWorldsAreDeterministicAndReachable) {
  GridParams p = team(make_map({"..........", "...###....", "..........", "......#...",
                                "......#...", ".........."}),
                      0, 1, 22);
  p.world.habitable_fraction = 0.6;
  std::size_t differ = 0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const GridWorld w = generate_world(p, seed);
    const GridWorld again = generate_world(p, seed);
    EXPECT_EQ(w.habitable, again.habitable);
    EXPECT_EQ(w.sample, again.sample);
    if (w.habitable != generate_world(p, seed + 1000).habitable) ++differ;
    for (const RobotSpec& r : p.robots) EXPECT_TRUE(w.habitable[r.start]);
    for (Cell c = 0; c < p.map.num_cells(); ++c)
      if (p.map.is_wall(c)) {
        EXPECT_FALSE(w.habitable[c]);
      }
    EXPECT_TRUE(w.habitable[w.sample]);
    // Independent flood fill over habitable cells from the segway.
    std::vector<bool> reach(p.map.num_cells(), false);
    std::vector<Cell> stack{22};
    reach[22] = true;
    while (!stack.empty()) {
      const Cell c = stack.back();
      stack.pop_back();
      const int x = p.map.x(c), y = p.map.y(c);
      const int dx[] = {1, -1, 0, 0}, dy[] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int nx = x + dx[k], ny = y + dy[k];
        if (nx < 0 || ny < 0 || nx >= p.map.width() || ny >= p.map.height()) continue;
        const Cell d = p.map.cell(nx, ny);
        if (!reach[d] && w.habitable[d]) {
          reach[d] = true;
          stack.push_back(d);
        }
      }
    }
    EXPECT_TRUE(reach[w.sample]) << "seed " << seed;
    if (std::count(reach.begin(), reach.end(), true) > 1) {
      EXPECT_NE(w.sample, 22u);
    }
  }
  EXPECT_GT(differ, 40u);
}

TEST(GridModel, TrueMotionAndSensingFollowTheModel) {
  const GridModel model = default_model();
  const GridWorld world = generate_world(model.params(), 7);
  std::mt19937_64 rng(11);
  const Cell from = model.map().cell(5, 2);
  std::map<Cell, int> counts;
  const int trials = 40000;
  const std::size_t a = 3 * 25 + 3 * 5 + 3;  // everyone east
  int right_reading = 0;
  for (int t = 0; t < trials; ++t) {
    const auto pos = model.move({0, 8, from}, a, rng);
    ++counts[pos[2]];
    const GridObservation z = model.sense(pos, world, rng);
    right_reading += z.robots[2].position_reading == pos[2] ? 1 : 0;
    ASSERT_EQ(z.robots[0].sample.size(), model.sample_footprint(0, pos[0]).size());
    ASSERT_EQ(z.robots[1].habitability.size(), model.habitability_footprint(1, pos[1]).size());
    ASSERT_TRUE(z.robots[2].sample.empty());
  }
  for (const auto& e : model.map().motion(from, Move::kEast)) {
    const double freq = counts[e.cell] / static_cast<double>(trials);
    EXPECT_NEAR(freq, e.p, 4 * std::sqrt(e.p * (1 - e.p) / trials) + 1e-9) << "cell " << e.cell;
  }
  EXPECT_NEAR(right_reading / static_cast<double>(trials), 0.8, 0.01);
}

}  // namespace
}  // namespace beliefguard::grid
