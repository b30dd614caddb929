// Theorem 1 as a property: closed loops of Algorithm 1 with the worst_case lookahead on seeded
// random worlds keep h(b^t) ≥ (1−α0)^t h(b^0); the predicted lookahead does not (negative control).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "beliefguard/belief/belief_filter.hpp"
#include "beliefguard/synthesis/flat_oracle.hpp"
#include "beliefguard/synthesis/synthesis.hpp"
#include "random_model.hpp"

namespace beliefguard {
namespace {

std::size_t sample(std::mt19937_64& rng, const Eigen::Ref<const Eigen::VectorXd>& p) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double x = u(rng) * p.sum();
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    x -= p(i);
    if (x < 0.0) return static_cast<std::size_t>(i);
  }
  // Rounding left x ≥ 0: the last state with mass.
  for (Eigen::Index i = p.size(); i-- > 0;)
    if (p(i) > 0.0) return static_cast<std::size_t>(i);
  return 0;
}

struct LoopStats {
  std::size_t worlds_all_feasible = 0;
  std::size_t feasible_steps = 0;
  std::size_t constrained_steps = 0;  // the barrier changed greedy's choice
  // h(b^t) < (1−α0)^t h(b^0) − 1e-9 while every step was feasible
  std::size_t bound_violations = 0;
  std::size_t unsafe_posteriors = 0;  // h(b^t) < 0 from h(b^0) ≥ 0 while every step was feasible
  double worst_slack = std::numeric_limits<double>::infinity();
};

// A barrier that holds at b0 with a small slack, so that it binds during the run.
Barrier barrier_for(std::mt19937_64& rng, const Eigen::VectorXd& b0, std::size_t n, bool composed) {
  std::uniform_real_distribution<double> slack(0.01, 0.15);
  auto atom = [&]() {
    const std::vector<std::size_t> s = testing::random_set(rng, n);
    double mass = 0.0;
    for (const std::size_t q : s) mass += b0(static_cast<Eigen::Index>(q));
    if (std::bernoulli_distribution(0.5)(rng))
      return Barrier::at_least(s, std::max(0.0, mass - slack(rng)));
    return Barrier::at_most(s, std::min(1.0, mass + slack(rng)));
  };
  if (!composed) return atom();
  return Barrier::all(
      {atom(), Barrier::any({atom(), Barrier::negate(Barrier::at_most({0}, 1.0))})});
}

LoopStats run_loops(Lookahead lookahead,
                    std::uint64_t first_seed,
                    std::size_t worlds,
                    std::size_t steps) {
  LoopStats stats;
  for (std::uint64_t seed = first_seed; seed < first_seed + worlds; ++seed) {
    testing::RandomModelShape shape;
    shape.states = 4 + seed % 5;
    shape.actions = {2 + seed % 2, 2};
    shape.observations = {2, 1 + seed % 2};
    const Mpomdp model = testing::random_model(seed, shape);
    std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
    const Eigen::VectorXd b0 = testing::random_belief(rng, model.num_states());
    const Barrier h = barrier_for(rng, b0, model.num_states(), seed % 3 == 0);
    const double alpha0 = std::array{0.1, 0.3, 0.6}[seed % 3];
    const double h0 = h.evaluate(b0);
    if (h0 < 0.0) continue;  // invariance is only claimed from the safe set

    Eigen::VectorXd b = b0;
    std::size_t q = sample(rng, b0);
    bool all_feasible = true;
    for (std::size_t t = 1; t <= steps; ++t) {
      const FlatOracle oracle(model, {{"", h}}, lookahead, b, nullptr);
      DecisionOptions options;
      options.alpha0 = alpha0;
      const DecisionReport report = decide(oracle, options, std::nullopt);
      if (!report.feasible) {
        all_feasible = false;
        break;
      }
      ++stats.feasible_steps;
      std::size_t unconstrained = 0;
      for (std::size_t a = 1; a < model.num_joint_actions(); ++a)
        if (oracle.reward(a) > oracle.reward(unconstrained)) unconstrained = a;
      if (report.action != unconstrained) ++stats.constrained_steps;

      const std::size_t a = report.action;
      const Eigen::VectorXd next_row =
          Eigen::VectorXd(model.transitions[a].row(static_cast<Eigen::Index>(q)).transpose());
      q = sample(rng, next_row);
      const Eigen::VectorXd z_row =
          Eigen::VectorXd(model.observations[a].row(static_cast<Eigen::Index>(q)).transpose());
      const std::size_t z = sample(rng, z_row);
      b = update(model, b, a, z);

      const double ht = h.evaluate(b);
      const double bound = std::pow(1.0 - alpha0, static_cast<double>(t)) * h0;
      stats.worst_slack = std::min(stats.worst_slack, ht - bound);
      if (ht < bound - 1e-9) ++stats.bound_violations;
      if (ht < 0.0) ++stats.unsafe_posteriors;
    }
    if (all_feasible) ++stats.worlds_all_feasible;
  }
  return stats;
}

TEST(Theorem1, WorstCaseClosedLoopsKeepTheRateBound) {
  const LoopStats stats = run_loops(Lookahead::kWorstCase, 1000, 300, 25);
  EXPECT_EQ(stats.bound_violations, 0u) << "worst slack " << stats.worst_slack;
  EXPECT_EQ(stats.unsafe_posteriors, 0u);
  // Non-vacuous: many steps ran, and the barrier really changed decisions.
  // (Seeds fixed: 54 worlds stay feasible for all 25 steps, 1635 steps, 770 of them constrained.)
  EXPECT_GT(stats.worlds_all_feasible, 30u);
  EXPECT_GT(stats.feasible_steps, 1000u);
  EXPECT_GT(stats.constrained_steps, 200u);
}

TEST(Theorem1, PredictedLookaheadCanLeaveTheSafeSet) {
  // Negative control: the same worlds under `predicted` (a chance constraint on Tᵀb) reach
  // realised posteriors with h < 0 although every step was admissible.
  const LoopStats stats = run_loops(Lookahead::kPredicted, 1000, 300, 25);
  EXPECT_GT(stats.unsafe_posteriors, 0u) << stats.feasible_steps << " feasible steps";
  EXPECT_GT(stats.bound_violations, 0u);
}

TEST(Theorem1, PredictedAdmitsAStepThatWorstCaseRejects) {
  // Two states, listening is 85% accurate: from (0.5, 0.5) with h = P(left) − 0.4, the
  // prediction keeps h = 0.1 (admissible) but hearing `right` gives 0.15 − 0.4 < 0.
  ModelBuilder builder("listen", {AgentSpec{"robot", {"listen"}, {"left", "right"}}}, {"sl", "sr"});
  builder.set_transition(0, 0, 0, 1.0, {});
  builder.set_transition(0, 1, 1, 1.0, {});
  builder.set_observation(0, 0, 0, 0.85, {});
  builder.set_observation(0, 0, 1, 0.15, {});
  builder.set_observation(0, 1, 0, 0.15, {});
  builder.set_observation(0, 1, 1, 0.85, {});
  const Mpomdp model = std::move(builder).build();
  const Eigen::VectorXd b = Eigen::Vector2d(0.5, 0.5);
  const std::vector<NamedBarrier> team{{"", Barrier::at_least({0}, 0.4)}};
  DecisionOptions options;
  options.alpha0 = 0.3;
  const DecisionReport predicted =
      decide(FlatOracle(model, team, Lookahead::kPredicted, b, nullptr), options, {});
  EXPECT_TRUE(predicted.feasible);
  const double realised = team[0].barrier.evaluate(update(model, b, 0, 1));
  EXPECT_LT(realised, 0.0);
  const DecisionReport worst =
      decide(FlatOracle(model, team, Lookahead::kWorstCase, b, nullptr), options, {});
  EXPECT_FALSE(worst.feasible);
  EXPECT_EQ(worst.reason.rfind("infeasible:", 0), 0u);
}

}  // namespace
}  // namespace beliefguard
