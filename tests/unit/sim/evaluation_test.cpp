// Monte Carlo evaluation: Wilson intervals against hand-computed values, the same worlds for
// every policy, and results independent of the number of worker threads.
#include "beliefguard/sim/evaluation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <vector>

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
    EXPECT_EQ(one[p].interventions_per_mission, three[p].interventions_per_mission);
    EXPECT_EQ(one[p].mean_steps_to_success, three[p].mean_steps_to_success);
    EXPECT_EQ(one[p].running, three[p].running);
    EXPECT_EQ(one[p].h_quantiles, three[p].h_quantiles);  // bit-identical
  }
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

// The accumulator against a naive aggregate of every value kept: exact quantiles up to kExactValues
// values a step, then a histogram within its stated error, and the counters always exact.
TEST(PolicyAccumulator, QuantilesAreExactUpToTheLimitThenWithinABinOfTheTruth) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> h(-0.6, 0.4);
  auto naive = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  PolicyAccumulator acc;
  std::vector<double> first, second;  // every h of step 0 and of step 1
  std::size_t unsafe = 0;
  const std::size_t n = PolicyAccumulator::kExactValues + 5000;
  for (std::size_t i = 0; i < n; ++i) {
    MissionSummary m;
    m.outcome = i % 3 == 0 ? Outcome::kSuccess : Outcome::kTimeout;
    m.steps = 2;
    m.min_h = -1.0;
    // Step 1 only in the first kExactValues missions: it stays exact while step 0 does not.
    m.h_trace = {h(rng)};
    if (i < PolicyAccumulator::kExactValues) m.h_trace.push_back(h(rng));
    first.push_back(m.h_trace[0]);
    if (m.h_trace.size() > 1) second.push_back(m.h_trace[1]);
    unsafe += m.h_trace[0] < 0.0 ? 1 : 0;
    acc.add(m);
  }
  const PolicySummary p = acc.summary(Policy::kFilter, Lookahead::kPredicted);
  EXPECT_EQ(p.worlds, n);
  EXPECT_EQ(p.successes, (n + 2) / 3);
  ASSERT_EQ(p.running, (std::vector<std::size_t>{n, PolicyAccumulator::kExactValues}));
  EXPECT_EQ(p.unsafe_share[0], static_cast<double>(unsafe) / static_cast<double>(n));
  EXPECT_FALSE(p.quantiles_exact);
  const double bin = (PolicyAccumulator::kHigh - PolicyAccumulator::kLow) /
                     static_cast<double>(PolicyAccumulator::kBins);
  EXPECT_EQ(p.h_quantiles[0][0], *std::min_element(first.begin(), first.end()));
  EXPECT_EQ(p.h_quantiles[0][4], *std::max_element(first.begin(), first.end()));
  const std::array<double, 3> qs{0.1, 0.5, 0.9};
  for (std::size_t k = 0; k < qs.size(); ++k) {
    EXPECT_NEAR(p.h_quantiles[0][k + 1], naive(first, qs[k]), bin) << "q " << qs[k];
    EXPECT_EQ(p.h_quantiles[1][k + 1], naive(second, qs[k])) << "q " << qs[k] << " (exact)";
  }
}

}  // namespace
}  // namespace beliefguard::sim
