// The case study's safety properties on 200 seeded worlds of the default scenario: the filter and
// the synthesis never take an inadmissible action when an admissible one exists, and with the
// worst_case lookahead no realised belief leaves the safe set in missions where every step was
// feasible (Theorem 1 then applies to every realised step).
#include <gtest/gtest.h>

#include <filesystem>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/evaluation.hpp"

namespace beliefguard::sim {
namespace {

GridScenario default_scenario() {
  return load_scenario(
      (std::filesystem::path(BELIEFGUARD_SOURCE_DIR) / "deploy/scenarios/subt-12x12.yaml")
          .string());
}

EvaluationOptions two_hundred_worlds(const GridScenario& scenario, std::uint64_t seed) {
  EvaluationOptions options;
  options.worlds = 200;
  options.seed = seed;
  options.jobs = 2;
  options.settings = scenario.mission;
  return options;
}

TEST(GridSafety, FilterAndSynthesisNeverViolateTheConstraint) {
  const GridScenario scenario = default_scenario();
  const grid::GridModel model(scenario.params);
  const auto summaries = evaluate(model, two_hundred_worlds(scenario, 2026));
  ASSERT_EQ(summaries.size(), 3u);
  EXPECT_GT(summaries[0].constraint_violations, 0u)
      << "the nominal planner should break the 95% requirement";
  EXPECT_EQ(summaries[1].constraint_violations, 0u);
  EXPECT_EQ(summaries[2].constraint_violations, 0u);
  EXPECT_GE(summaries[0].failures, summaries[1].failures);
}

TEST(GridSafety, WorstCaseKeepsEveryRealisedBeliefSafeWhenFeasible) {
  const GridScenario scenario = default_scenario();
  const grid::GridModel model(scenario.params);
  EvaluationOptions options = two_hundred_worlds(scenario, 2027);
  options.settings.lookahead = Lookahead::kWorstCase;
  options.policies = {Policy::kFilter, Policy::kSynthesize};
  const auto summaries = evaluate(model, options);
  for (const PolicySummary& p : summaries) {
    EXPECT_EQ(p.constraint_violations, 0u) << to_string(p.policy);
    EXPECT_EQ(p.belief_safety_violations_when_feasible, 0u) << to_string(p.policy);
    EXPECT_GT(p.feasible_missions, 0u)
        << "no mission was feasible throughout: the property was not exercised";
  }
}

}  // namespace
}  // namespace beliefguard::sim
