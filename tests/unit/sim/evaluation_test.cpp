// Monte Carlo evaluation: Wilson intervals against hand-computed values, the same worlds for
// every policy, and results independent of the number of worker threads.
#include "beliefguard/sim/evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace beliefguard::sim {
namespace {

using grid::Cell;

grid::GridParams small_params() {
  // 6×6 open room with a short wall; uav, flipper, segway in the top-left corner.
  const int w = 6, h = 6;
  std::vector<bool> walls(static_cast<std::size_t>(w * h), false);
  walls[static_cast<std::size_t>(2 * w + 3)] = true;
  walls[static_cast<std::size_t>(3 * w + 3)] = true;
  grid::GridParams p;
  p.map = grid::GridMap(w, h, walls, 0.9);
  grid::RobotSpec uav{"uav", grid::RobotRole::kScout, 0, grid::SampleSensor{2.0, 0.9, 0.05},
                      grid::HabitabilitySensor{2.0, 0.65}};
  grid::RobotSpec flipper{"flipper", grid::RobotRole::kScout, 1, grid::SampleSensor{1.0, 0.6, 0.1},
                          grid::HabitabilitySensor{1.0, 0.95}};
  grid::RobotSpec segway{"segway", grid::RobotRole::kCarrier, static_cast<Cell>(w), std::nullopt,
                         std::nullopt};
  p.robots = {uav, flipper, segway};
  return p;
}

TEST(Wilson, MatchesHandComputedIntervals) {
  const Interval none = wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 0.277540, 1e-6);  // z² / (n + z²) = 3.8416 / 13.8416
  const Interval half = wilson_interval(5, 10);
  EXPECT_NEAR(half.low, 0.23659, 1e-5);
  EXPECT_NEAR(half.high, 0.76341, 1e-5);
  const Interval all = wilson_interval(10, 10);
  EXPECT_NEAR(all.low, 0.722460, 1e-6);
  EXPECT_DOUBLE_EQ(all.high, 1.0);
  const Interval empty = wilson_interval(0, 0);
  EXPECT_EQ(empty.low, 0.0);
  EXPECT_EQ(empty.high, 1.0);
}

TEST(WorldSeed, DistinctAndStable) {
  std::set<std::uint64_t> seen;
  for (std::size_t i = 0; i < 1000; ++i) seen.insert(world_seed(7, i));
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_EQ(world_seed(7, 3), world_seed(7, 3));
  EXPECT_NE(world_seed(7, 3), world_seed(8, 3));
}

TEST(Evaluation, SameResultWhateverTheNumberOfThreads) {
  const grid::GridModel model(small_params());
  EvaluationOptions options;
  options.worlds = 12;
  options.seed = 99;
  options.settings.step_limit = 40;
  options.jobs = 1;
  const auto one = evaluate(model, options);
  options.jobs = 3;
  std::size_t calls = 0, last = 0;
  options.progress = [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_EQ(done, last + 1);
    EXPECT_EQ(total, 36u);
    last = done;
  };
  const auto three = evaluate(model, options);
  EXPECT_EQ(calls, 36u);
  ASSERT_EQ(one.size(), 3u);
  ASSERT_EQ(three.size(), 3u);
  for (std::size_t p = 0; p < 3; ++p) {
    EXPECT_EQ(one[p].policy, three[p].policy);
    EXPECT_EQ(one[p].successes, three[p].successes);
    EXPECT_EQ(one[p].failures, three[p].failures);
    EXPECT_EQ(one[p].constraint_violations, three[p].constraint_violations);
    ASSERT_EQ(one[p].missions.size(), 12u);
    for (std::size_t w = 0; w < 12; ++w) {
      EXPECT_EQ(one[p].missions[w].seed, three[p].missions[w].seed);
      EXPECT_EQ(one[p].missions[w].steps, three[p].missions[w].steps);
      EXPECT_EQ(one[p].missions[w].h_trace, three[p].missions[w].h_trace);  // bit-identical
    }
  }
  // The same worlds for every policy.
  for (std::size_t w = 0; w < 12; ++w) EXPECT_EQ(one[0].missions[w].seed, one[2].missions[w].seed);
  const std::size_t total = one[1].successes + one[1].failures + one[1].timeouts;
  EXPECT_EQ(total, 12u);
}

TEST(Evaluation, ReportsAreWritten) {
  const grid::GridModel model(small_params());
  EvaluationOptions options;
  options.worlds = 4;
  options.settings.step_limit = 20;
  const auto summaries = evaluate(model, options);
  const std::string md = evaluation_markdown(summaries, "small");
  EXPECT_NE(md.find("| nominal | predicted | 4 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| filter |"), std::string::npos);
  const std::string svg = evaluation_svg(summaries, "small");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("synthesize"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  for (const auto& p : summaries) {
    ASSERT_FALSE(p.h_quantiles.empty());
    for (const auto& q : p.h_quantiles)
      if (std::isfinite(q[0])) {
        EXPECT_LE(q[0], q[1]);
        EXPECT_LE(q[1], q[2]);
        EXPECT_LE(q[2], q[3]);
        EXPECT_LE(q[3], q[4]);
      }
  }
}

TEST(Evaluation, RejectsEmptyRuns) {
  const grid::GridModel model(small_params());
  EvaluationOptions options;
  options.worlds = 0;
  EXPECT_THROW((void)evaluate(model, options), std::invalid_argument);
  options.worlds = 1;
  options.jobs = 0;
  EXPECT_THROW((void)evaluate(model, options), std::invalid_argument);
}

}  // namespace
}  // namespace beliefguard::sim
