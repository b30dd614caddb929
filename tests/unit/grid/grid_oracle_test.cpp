// GridOracle: rewards and predicted h against full predictions of every joint action, the paper
// lookahead against full updates (with its impossible-observation case), worst_case bounds, and
// Algorithms 1–3 running on it.
#include "beliefguard/grid/grid_oracle.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace beliefguard::grid {
namespace {

GridMap make_map(const std::vector<std::string>& rows, double success = 0.9) {
  std::vector<bool> walls;
  for (const std::string& row : rows)
    for (const char ch : row) walls.push_back(ch == '#');
  return GridMap(static_cast<int>(rows[0].size()), static_cast<int>(rows.size()), walls, success);
}

GridParams team(std::size_t segways) {
  GridParams p;
  p.map = make_map({"..........", "..##......", "..........", "....#.....", "....#.....",
                    "..........", ".........."});
  p.robots.push_back(
      {"uav", RobotRole::kScout, 0, SampleSensor{2.0, 0.9, 0.05}, HabitabilitySensor{2.0, 0.65}});
  p.robots.push_back({"flipper", RobotRole::kScout, 10, SampleSensor{1.0, 0.6, 0.1},
                      HabitabilitySensor{1.0, 0.95}});
  for (std::size_t s = 0; s < segways; ++s)
    p.robots.push_back({"segway" + std::to_string(s), RobotRole::kCarrier,
                        static_cast<Cell>(20 + s), std::nullopt, std::nullopt});
  p.safety_threshold = 0.7;
  return p;
}

struct Trace {
  GridBelief before;  // b^{t−1}
  std::size_t action = 0;
  GridObservation z;  // z^t
  GridBelief now;     // b^t
};

Trace walk(const GridModel& model, std::uint64_t seed, int steps) {
  std::mt19937_64 rng(seed);
  const GridWorld world = generate_world(model.params(), seed);
  std::vector<Cell> pos;
  for (const auto& r : model.params().robots) pos.push_back(r.start);
  Trace t{model.initial_belief(), 0, {}, model.initial_belief()};
  for (int s = 0; s < steps; ++s) {
    t.action = rng() % model.joint_actions().size();
    pos = model.move(pos, t.action, rng);
    t.z = model.sense(pos, world, rng);
    t.before = t.now;
    auto next = model.update(t.now, t.action, t.z);
    EXPECT_TRUE(next.has_value());
    t.now = std::move(*next);
  }
  return t;
}

TEST(GridOracle, RewardsAndPredictedHMatchFullPredictions) {
  const GridModel model(team(1));
  for (const std::uint64_t seed : {1u, 2u}) {
    const Trace t = walk(model, seed, 6);
    const GridOracle oracle(model, Lookahead::kPredicted, t.now, nullptr);
    ASSERT_EQ(oracle.num_actions(), 125u);
    ASSERT_EQ(oracle.num_constraints(), 1u);
    EXPECT_EQ(oracle.constraint_name(0), "segway0");
    EXPECT_DOUBLE_EQ(oracle.h(0), model.h(t.now, 2));
    const Eigen::VectorXd r = model.expected_rewards(t.now);
    for (std::size_t a = 0; a < 125; ++a) {
      EXPECT_EQ(oracle.reward(a), r[static_cast<Eigen::Index>(a)]);
      const GridBelief pred = model.predict(t.now, a);
      ASSERT_TRUE(oracle.h_next(a, 0).has_value());
      EXPECT_NEAR(*oracle.h_next(a, 0), model.h(pred, 2), 1e-14) << "a " << a;
    }
  }
}

TEST(GridOracle, PaperLookaheadIsTheUpdateFromThePreviousBelief) {
  const GridModel model(team(2));
  const Trace t = walk(model, 4, 5);
  const PreviousGridStep previous{t.before, t.z};
  const GridOracle oracle(model, Lookahead::kPaper, t.now, &previous);
  ASSERT_EQ(oracle.num_constraints(), 2u);
  std::size_t impossible = 0;
  for (std::size_t k = 0; k < 2; ++k) EXPECT_DOUBLE_EQ(oracle.h(k), model.h(t.before, 2 + k));
  for (std::size_t a = 0; a < model.joint_actions().size(); ++a) {
    const auto post = model.update(t.before, a, t.z);
    for (std::size_t k = 0; k < 2; ++k) {
      const auto h = oracle.h_next(a, k);
      ASSERT_EQ(h.has_value(), post.has_value()) << "a " << a;
      if (post) {
        EXPECT_NEAR(*h, model.h(*post, 2 + k), 1e-14);
      }
    }
    impossible += post ? 0 : 1;
  }
  EXPECT_GT(impossible, 0u);  // the uav's footprint pins its move: most candidates cannot explain z
  EXPECT_TRUE(oracle.h_next(t.action, 0).has_value());
  // Before the first observation, paper is predicted.
  const GridOracle first(model, Lookahead::kPaper, t.now, nullptr);
  const GridOracle predicted(model, Lookahead::kPredicted, t.now, nullptr);
  for (std::size_t a = 0; a < model.joint_actions().size(); a += 7)
    EXPECT_EQ(first.h_next(a, 1), predicted.h_next(a, 1));
}

TEST(GridOracle, PaperRejectsAnObservationNoCandidateExplains) {
  GridParams p = team(1);
  const GridModel model(p);
  const GridBelief b = model.initial_belief();
  std::mt19937_64 rng(2);
  GridObservation z = model.sense({0, 10, 20}, generate_world(p, 1), rng);
  z.robots[2].position_reading = 69;  // far from (0, 2): no move of the segway reaches it
  const PreviousGridStep previous{b, z};
  const GridOracle oracle(model, Lookahead::kPaper, b, &previous);
  for (std::size_t a = 0; a < 125; ++a) EXPECT_FALSE(oracle.h_next(a, 0).has_value());
  DecisionOptions options;
  options.algorithm = Algorithm::kFilter;
  const DecisionReport report = decide(oracle, options, 0);
  EXPECT_FALSE(report.feasible);
}

TEST(GridOracle, WorstCaseIsBelowTheExpectation) {
  // For linear h the predicted value is the mean over z of h(update(b, a, z)), so the minimum is
  // never above it, and it is strictly below where a scout's reading can lower the carrier's cell.
  const GridModel model(team(2));
  for (const std::uint64_t seed : {3u, 9u}) {
    const Trace t = walk(model, seed, 4);
    const GridOracle worst(model, Lookahead::kWorstCase, t.now, nullptr);
    const GridOracle mean(model, Lookahead::kPredicted, t.now, nullptr);
    std::size_t strictly = 0;
    for (std::size_t a = 0; a < model.joint_actions().size(); ++a)
      for (std::size_t k = 0; k < 2; ++k) {
        ASSERT_TRUE(worst.h_next(a, k).has_value());
        EXPECT_LE(*worst.h_next(a, k), *mean.h_next(a, k) + 1e-12);
        strictly += *worst.h_next(a, k) < *mean.h_next(a, k) - 1e-6 ? 1 : 0;
      }
    EXPECT_GT(strictly, 0u);
  }
}

TEST(GridOracle, AlgorithmsRunOnTheGrid) {
  const GridModel model(team(1));
  const Trace t = walk(model, 6, 3);
  for (const Lookahead l : {Lookahead::kPredicted, Lookahead::kWorstCase}) {
    const GridOracle oracle(model, l, t.now, nullptr);
    DecisionOptions options;
    const DecisionReport greedy = decide(oracle, options, std::nullopt);
    ASSERT_EQ(greedy.candidates.size(), 125u);
    if (greedy.feasible) {
      EXPECT_TRUE(greedy.candidates[greedy.action].admissible);
    }
    options.algorithm = Algorithm::kFilter;
    const DecisionReport filtered = decide(oracle, options, greedy.action);
    EXPECT_EQ(filtered.action, greedy.action);
    EXPECT_FALSE(filtered.filtered);
  }
}

// Five scouts with habitability sensors around two carriers on the 10×7 map: seven robots.
GridParams crowd() {
  GridParams p = team(2);
  p.robots.push_back(
      {"flipper2", RobotRole::kScout, 15, std::nullopt, HabitabilitySensor{1.0, 0.9}});
  p.robots.push_back(
      {"flipper3", RobotRole::kScout, 30, std::nullopt, HabitabilitySensor{1.0, 0.8}});
  p.robots.push_back({"uav2", RobotRole::kScout, 32, std::nullopt, HabitabilitySensor{2.0, 0.7}});
  return p;
}

TEST(GridOracle, WorstCaseBeyondTheJointLimitIsALowerBound) {
  // Beyond the limit h_next is a minimum over more observations: never above the exact one, so
  // nothing the exact lookahead rejects is admitted; within it, the exact values themselves.
  const GridModel model(crowd());
  std::size_t below = 0, judged = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Trace t = walk(model, seed, 4);
    const GridOracle exact(model, Lookahead::kWorstCase, t.now, nullptr, model.num_robots());
    for (const std::size_t joint : {2u, 3u, 4u}) {
      const GridOracle bound(model, Lookahead::kWorstCase, t.now, nullptr, joint);
      for (std::size_t k = 0; k < exact.num_constraints(); ++k) {
        EXPECT_LE(bound.scope(k).size(), std::max<std::size_t>(2, joint / 2 + 1));
        for (std::size_t a = 0; a < model.joint_actions().size(); a += 13) {
          const std::optional<double> e = exact.h_next(a, k), b = bound.h_next(a, k);
          if (!e) continue;
          ASSERT_TRUE(b.has_value()) << "seed " << seed << " action " << a;
          EXPECT_LE(*b, *e) << "seed " << seed << " action " << a << " carrier " << k;
          below += *b < *e ? 1 : 0;
          ++judged;
        }
      }
    }
    const GridOracle same(model, Lookahead::kWorstCase, t.now, nullptr, model.num_robots() + 1);
    for (std::size_t k = 0; k < exact.num_constraints(); ++k)
      for (std::size_t a = 0; a < model.joint_actions().size(); a += 11)
        EXPECT_EQ(same.h_next(a, k), exact.h_next(a, k));
  }
  EXPECT_GT(below, 0u) << "the bound was never below the exact value: the test shows nothing";
  EXPECT_GT(judged, 500u);
}

TEST(GridOracle, RejectsABeliefThatDoesNotFit) {
  const GridModel model(team(1));
  GridBelief b = model.initial_belief();
  b.position.pop_back();
  EXPECT_THROW(GridOracle(model, Lookahead::kPredicted, b, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace beliefguard::grid
