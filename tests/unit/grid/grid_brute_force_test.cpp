// The factored grid belief against the joint belief it stands for: on a 3×3 grid with one unknown
// cell, enumerate (positions × habitability × sample), apply eq. (1) with the exact joint model,
// marginalise and compare every factor; and the oracle's worst_case against enumerated
// observations.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/grid/grid_oracle.hpp"

namespace beliefguard::grid {
namespace {

GridMap make_map(const std::vector<std::string>& rows, double success = 0.9) {
  std::vector<bool> walls;
  for (const std::string& row : rows)
    for (const char ch : row) walls.push_back(ch == '#');
  return GridMap(static_cast<int>(rows[0].size()), static_cast<int>(rows.size()), walls, success);
}

// ---- The joint model written out from docs/design.md §2, independent of the precomputed tables.
// ----

bool free_cell(const GridMap& map, int x, int y) {
  return x >= 0 && y >= 0 && x < map.width() && y < map.height() && !map.is_wall(map.cell(x, y));
}

std::map<Cell, double> joint_motion(const GridMap& map, Cell c, Move m) {
  if (m == Move::kStay) return {{c, 1.0}};
  int tx = map.x(c), ty = map.y(c);
  if (m == Move::kNorth) --ty;
  if (m == Move::kSouth) ++ty;
  if (m == Move::kEast) ++tx;
  if (m == Move::kWest) --tx;
  if (!free_cell(map, tx, ty)) tx = map.x(c), ty = map.y(c);
  std::map<Cell, double> out;
  out[map.cell(tx, ty)] += map.move_success();
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (dx != 0 || dy != 0)
        out[free_cell(map, tx + dx, ty + dy) ? map.cell(tx + dx, ty + dy) : c] +=
            (1.0 - map.move_success()) / 8.0;
  return out;
}

std::vector<Cell> around(const GridMap& map, Cell x) {
  std::vector<Cell> out;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if ((dx != 0 || dy != 0) && free_cell(map, map.x(x) + dx, map.y(x) + dy))
        out.push_back(map.cell(map.x(x) + dx, map.y(x) + dy));
  return out;
}

double position_l(const GridMap& map, double acc, Cell r, Cell x) {
  const std::vector<Cell> n = around(map, x);
  if (n.empty()) return r == x ? 1.0 : 0.0;
  double l = r == x ? acc : 0.0;
  for (Cell c : n)
    if (c == r) l += (1.0 - acc) / static_cast<double>(n.size());
  return l;
}

std::vector<Cell> footprint(const GridMap& map, Cell x, double radius) {
  std::vector<Cell> out;
  for (Cell c = 0; c < map.num_cells(); ++c) {
    const int dx = map.x(c) - map.x(x), dy = map.y(c) - map.y(x);
    if (!map.is_wall(c) && dx * dx + dy * dy <= radius * radius) out.push_back(c);
  }
  return out;
}

// Joint states: positions (one cell per robot) × H_u × sample index.
struct Joint {
  std::size_t robots;
  std::size_t cells;
  Cell unknown;
  std::vector<Cell> sample_cells;
  std::vector<double> p;  // index ((x_0·cells + x_1)… )·2·|S| + h·|S| + s

  std::size_t index(const std::vector<Cell>& x, int h, std::size_t s) const {
    std::size_t i = 0;
    for (Cell c : x) i = i * cells + c;
    return (i * 2 + static_cast<std::size_t>(h)) * sample_cells.size() + s;
  }
  template <typename F>
  void for_each(F f) const {
    std::vector<Cell> x(robots);
    const std::size_t ns = sample_cells.size();
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p[i] == 0.0) continue;
      std::size_t rest = i / (2 * ns);
      for (std::size_t r = robots; r-- > 0;) {
        x[r] = static_cast<Cell>(rest % cells);
        rest /= cells;
      }
      f(x, static_cast<int>((i / ns) % 2), i % ns, p[i]);
    }
  }
};

double joint_likelihood(const GridModel& model,
                        const Joint& j,
                        const std::vector<Cell>& x,
                        int h,
                        std::size_t s,
                        const GridObservation& z) {
  const GridParams& p = model.params();
  double l = 1.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const RobotObservation& o = z.robots[i];
    const RobotSpec& robot = p.robots[i];
    l *= position_l(model.map(), p.position_accuracy, o.position_reading, x[i]);
    auto cells_of = [](const std::vector<CellReading>& readings) {
      std::vector<Cell> c;
      for (const auto& r : readings) c.push_back(r.cell);
      return c;
    };
    const std::vector<Cell> sample_fp =
        robot.sample_sensor ? footprint(model.map(), x[i], robot.sample_sensor->radius)
                            : std::vector<Cell>{};
    const std::vector<Cell> hab_fp =
        robot.habitability_sensor ? footprint(model.map(), x[i], robot.habitability_sensor->radius)
                                  : std::vector<Cell>{};
    if (cells_of(o.sample) != sample_fp || cells_of(o.habitability) != hab_fp) return 0.0;
    for (const auto& r : o.sample) {
      const bool here = r.cell == j.sample_cells[s];
      const double pos = here ? robot.sample_sensor->hit : robot.sample_sensor->false_alarm;
      l *= r.positive ? pos : 1.0 - pos;
    }
    for (const auto& r : o.habitability) {
      const bool habitable = r.cell == j.unknown ? h == 1 : true;
      const double acc = robot.habitability_sensor->accuracy;
      l *= r.positive == habitable ? acc : 1.0 - acc;
    }
  }
  return l;
}

// Eq. (1) on the joint belief; returns P(z | b, a) and leaves the posterior in `j` when positive.
double joint_update(const GridModel& model, Joint& j, std::size_t a, const GridObservation& z) {
  std::vector<double> next(j.p.size(), 0.0);
  j.for_each([&](const std::vector<Cell>& x, int h, std::size_t s, double p) {
    // Product of the robots' independent motions.
    std::vector<std::vector<std::pair<Cell, double>>> moves;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const auto m = joint_motion(model.map(), x[i], model.move_of(a, i));
      moves.emplace_back(m.begin(), m.end());
    }
    std::vector<std::size_t> at(x.size(), 0);
    std::vector<Cell> y(x.size());
    for (;;) {
      double t = p;
      for (std::size_t i = 0; i < x.size(); ++i) {
        y[i] = moves[i][at[i]].first;
        t *= moves[i][at[i]].second;
      }
      next[j.index(y, h, s)] += t;
      std::size_t i = x.size();
      while (i-- > 0) {
        if (++at[i] < moves[i].size()) break;
        at[i] = 0;
      }
      if (i == static_cast<std::size_t>(-1)) break;
    }
  });
  Joint predicted = j;
  predicted.p = next;
  double total = 0.0;
  std::fill(next.begin(), next.end(), 0.0);
  predicted.for_each([&](const std::vector<Cell>& x, int h, std::size_t s, double p) {
    const double w = p * joint_likelihood(model, predicted, x, h, s, z);
    next[predicted.index(x, h, s)] = w;
    total += w;
  });
  if (total > 0.0) {
    for (double& v : next) v /= total;
    j.p = next;
  }
  return total;
}

struct TinyCase {
  GridModel model;
  GridBelief factored;
  Joint joint;
};

TinyCase tiny_setup(double position_accuracy) {
  GridParams p;
  p.map = make_map({"..#", "...", "..."});
  p.position_accuracy = position_accuracy;
  p.robots.push_back(
      {"uav", RobotRole::kScout, 0, SampleSensor{1.0, 0.9, 0.05}, HabitabilitySensor{1.0, 0.65}});
  p.robots.push_back({"flipper", RobotRole::kScout, 6, SampleSensor{0.0, 0.6, 0.1},
                      HabitabilitySensor{1.5, 0.95}});
  p.robots.push_back({"segway", RobotRole::kCarrier, 4, std::nullopt, std::nullopt});
  GridModel model(p);
  GridBelief b = model.initial_belief();
  const Cell unknown = 5;  // (2, 1)
  for (Cell c = 0; c < 9; ++c) b.habitable[c] = p.map.is_wall(c) ? 0.0 : 1.0;
  b.habitable[unknown] = 0.5;
  const std::vector<Cell> sample_cells{1, 5, 8};
  const std::vector<double> sample_p{0.3, 0.2, 0.5};
  b.sample.setZero();
  for (std::size_t s = 0; s < 3; ++s) b.sample[sample_cells[s]] = sample_p[s];

  Joint j{3, 9, unknown, sample_cells, std::vector<double>(9 * 9 * 9 * 2 * 3, 0.0)};
  for (int h = 0; h < 2; ++h)
    for (std::size_t s = 0; s < 3; ++s) j.p[j.index({0, 6, 4}, h, s)] = 0.5 * sample_p[s];
  return {std::move(model), std::move(b), std::move(j)};
}

void expect_factors_match(const TinyCase& st, const GridBelief& b, const Joint& j, int step) {
  std::vector<Eigen::VectorXd> pos(3, Eigen::VectorXd::Zero(9));
  double hab = 0.0;
  Eigen::VectorXd sample = Eigen::VectorXd::Zero(9);
  j.for_each([&](const std::vector<Cell>& x, int h, std::size_t s, double p) {
    for (std::size_t i = 0; i < 3; ++i) pos[i][x[i]] += p;
    hab += h * p;
    sample[j.sample_cells[s]] += p;
  });
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_LT((pos[i] - b.position[i]).cwiseAbs().maxCoeff(), 1e-12)
        << "robot " << i << " step " << step;
  EXPECT_NEAR(b.habitable[j.unknown], hab, 1e-12) << "step " << step;
  for (Cell c = 0; c < 9; ++c)
    if (c != j.unknown) {
      EXPECT_EQ(b.habitable[c], st.model.map().is_wall(c) ? 0.0 : 1.0);
    }
  EXPECT_LT((sample - b.sample).cwiseAbs().maxCoeff(), 1e-12) << "step " << step;
}

TEST(GridBruteForce, FactoredUpdateIsTheJointBayesUpdate) {
  int impossible_checked = 0;
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    TinyCase st = tiny_setup(seed % 2 == 0 ? 0.8 : 0.6);
    std::mt19937_64 rng(seed);
    GridWorld world;
    world.habitable.assign(9, true);
    world.habitable[2] = false;  // wall
    world.habitable[5] = (seed % 3) != 0;
    world.sample = st.joint.sample_cells[seed % 3];
    std::vector<Cell> truth{0, 6, 4};
    for (int t = 0; t < 12; ++t) {
      const std::size_t a = rng() % 125;
      truth = st.model.move(truth, a, rng);
      const GridObservation z = st.model.sense(truth, world, rng);

      // A tampered observation first: possible under the joint model iff the factored update
      // accepts it.
      GridObservation bad = z;
      const std::size_t who = rng() % 3;
      switch (rng() % 3) {
        case 0:
          bad.robots[who].position_reading = static_cast<Cell>(rng() % 9);
          break;
        case 1:
          if (!bad.robots[who].habitability.empty()) bad.robots[who].habitability.pop_back();
          break;
        default:
          if (!bad.robots[who].sample.empty())
            bad.robots[who].sample[0].positive = !bad.robots[who].sample[0].positive;
      }
      Joint scratch = st.joint;
      const double p_bad = joint_update(st.model, scratch, a, bad);
      const auto f_bad = st.model.update(st.factored, a, bad);
      EXPECT_EQ(p_bad > 0.0, f_bad.has_value()) << "seed " << seed << " step " << t;
      if (!(p_bad > 0.0)) ++impossible_checked;

      const double pz = joint_update(st.model, st.joint, a, z);
      ASSERT_GT(pz, 0.0);
      auto next = st.model.update(st.factored, a, z);
      ASSERT_TRUE(next.has_value());
      st.factored = std::move(*next);
      expect_factors_match(st, st.factored, st.joint, t);
      double h_joint = 0.0;  // P(segway on a habitable cell) straight from the joint states
      st.joint.for_each([&](const std::vector<Cell>& x, int h, std::size_t, double p) {
        const bool hab = x[2] == st.joint.unknown ? h == 1 : true;
        h_joint += hab ? p : 0.0;
      });
      EXPECT_NEAR(st.model.h(st.factored, 2), h_joint - 0.95, 1e-12);
    }
  }
  EXPECT_GT(impossible_checked, 5);  // the tampering did produce impossible observations
}

// ---- worst_case against enumerated observations. ----

// min over z with positive likelihood of h_k(update(b, a, z)). Enumerates, per robot, every
// (position reading, footprint) with positive likelihood — except that a robot other than k gets
// one reading per footprint, since its reading enters only its own position factor (the joint test
// above checks the factors) — and every value of every reading; a reading of a cell whose
// habitability is certain is fixed to its one value that keeps that certainty possible, as it moves
// nothing.
std::optional<double> brute_worst(const GridModel& model,
                                  const GridBelief& b,
                                  std::size_t a,
                                  std::size_t k) {
  const GridParams& p = model.params();
  const std::size_t n = model.num_robots();
  std::vector<std::vector<RobotObservation>> skeletons(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::VectorXd pred;
    model.predict_position(i, b.position[i], model.move_of(a, i), pred);
    std::set<std::pair<Cell, std::vector<Cell>>> seen;
    for (Cell l = 0; l < model.map().num_cells(); ++l) {
      if (!(pred[l] > 0.0)) continue;
      for (Cell r = 0; r < model.map().num_cells(); ++r) {
        if (!(position_l(model.map(), p.position_accuracy, r, l) > 0.0)) continue;
        if (i != k && r != l && position_l(model.map(), p.position_accuracy, l, l) > 0.0) continue;
        std::vector<Cell> key = model.sample_footprint(i, l);
        key.push_back(9999);
        const auto& hf = model.habitability_footprint(i, l);
        key.insert(key.end(), hf.begin(), hf.end());
        if (i != k) {
          if (!seen.insert({0, key}).second) continue;
        } else if (!seen.insert({r, key}).second) {
          continue;
        }
        RobotObservation o;
        o.position_reading = r;
        for (Cell c : model.sample_footprint(i, l)) o.sample.push_back({c, false});
        for (Cell c : hf) o.habitability.push_back({c, b.habitable[c] >= 1.0});
        skeletons[i].push_back(o);
      }
    }
  }
  std::optional<double> worst;
  std::vector<std::size_t> at(n, 0);
  GridObservation z;
  z.robots.resize(n);
  for (;;) {
    for (std::size_t i = 0; i < n; ++i) z.robots[i] = skeletons[i][at[i]];
    std::vector<bool*> slots;
    for (auto& o : z.robots) {
      for (auto& r : o.sample) slots.push_back(&r.positive);
      for (auto& r : o.habitability)
        if (b.habitable[r.cell] > 0.0 && b.habitable[r.cell] < 1.0) slots.push_back(&r.positive);
    }
    EXPECT_LE(slots.size(), 16u);
    for (std::uint32_t bits = 0; bits < (1u << slots.size()); ++bits) {
      for (std::size_t s = 0; s < slots.size(); ++s) *slots[s] = (bits >> s) & 1u;
      if (const auto post = model.update(b, a, z)) {
        const double h = model.h(*post, k);
        worst = worst ? std::min(*worst, h) : h;
      }
    }
    std::size_t i = n;
    while (i-- > 0) {
      if (++at[i] < skeletons[i].size()) break;
      at[i] = 0;
    }
    if (i == static_cast<std::size_t>(-1)) break;
  }
  return worst;
}

GridBelief random_walk(const GridModel& model, std::uint64_t seed, int steps) {
  std::mt19937_64 rng(seed);
  GridWorld world = generate_world(model.params(), seed);
  std::vector<Cell> pos;
  for (const auto& r : model.params().robots) pos.push_back(r.start);
  GridBelief b = model.initial_belief();
  for (int t = 0; t < steps; ++t) {
    const std::size_t a = rng() % model.joint_actions().size();
    pos = model.move(pos, a, rng);
    auto next = model.update(b, a, model.sense(pos, world, rng));
    if (next) b = std::move(*next);
  }
  return b;
}

void expect_worst_case_matches(const GridModel& model, std::uint64_t seed, std::size_t actions) {
  std::mt19937_64 rng(seed);
  for (int steps : {0, 3}) {
    const GridBelief b = random_walk(model, seed, steps);
    const GridOracle oracle(model, Lookahead::kWorstCase, b, nullptr);
    const std::vector<std::size_t> carriers = model.params().carriers();
    for (std::size_t t = 0; t < actions; ++t) {
      const std::size_t a = t == 0 ? 0 : rng() % model.joint_actions().size();
      for (std::size_t k = 0; k < carriers.size(); ++k) {
        const std::optional<double> brute = brute_worst(model, b, a, carriers[k]);
        const std::optional<double> fast = oracle.h_next(a, k);
        ASSERT_EQ(brute.has_value(), fast.has_value());
        EXPECT_NEAR(*fast, *brute, 1e-12) << "seed " << seed << " steps " << steps << " a " << a;
      }
    }
  }
}

TEST(GridBruteForce, WorstCaseOneScoutAndASensingCarrier) {
  GridParams p;
  p.map = make_map({"..#", "...", "..."});
  p.robots.push_back({"flipper", RobotRole::kScout, 0, std::nullopt, HabitabilitySensor{1.0, 0.8}});
  p.robots.push_back(
      {"segway", RobotRole::kCarrier, 4, std::nullopt, HabitabilitySensor{0.0, 0.9}});
  const GridModel model(p);
  expect_worst_case_matches(model, 21, 25);
}

TEST(GridBruteForce, WorstCaseTwoOverlappingScouts) {
  GridParams p;
  p.map = make_map({"...", "..."});
  p.robots.push_back(
      {"uav", RobotRole::kScout, 0, SampleSensor{0.0, 0.9, 0.05}, HabitabilitySensor{1.0, 0.65}});
  p.robots.push_back(
      {"flipper", RobotRole::kScout, 2, std::nullopt, HabitabilitySensor{1.0, 0.95}});
  p.robots.push_back({"segway", RobotRole::kCarrier, 4, std::nullopt, std::nullopt});
  const GridModel model(p);
  expect_worst_case_matches(model, 5, 12);
}

TEST(GridBruteForce, WorstCaseAnInvertedSensor) {
  // accuracy < 0.5: "habitable" is the reading that lowers the posterior.
  GridParams p;
  p.map = make_map({"...", "..."});
  p.robots.push_back({"odd", RobotRole::kScout, 0, std::nullopt, HabitabilitySensor{1.0, 0.3}});
  p.robots.push_back({"segway", RobotRole::kCarrier, 1, std::nullopt, std::nullopt});
  const GridModel model(p);
  expect_worst_case_matches(model, 8, 25);
}

}  // namespace
}  // namespace beliefguard::grid
