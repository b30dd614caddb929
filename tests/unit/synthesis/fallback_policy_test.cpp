// FallbackPolicy: the declared fallback, the infeasible rule (against the rule as decide() had it
// before it moved here, kept below as the reference), the arbiter's and the agents' joint action,
// and when a step falls back.
#include "beliefguard/synthesis/fallback_policy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The infeasible rule as synthesis.cpp wrote it inline before the policy existed.
std::size_t reference_largest_margin(const std::vector<std::optional<double>>& margins) {
  const auto rank = [](const std::optional<double>& m) {
    return m.has_value() && !std::isnan(*m) ? *m : -kInf;
  };
  double best = -kInf;
  for (const auto& m : margins) best = std::max(best, rank(m));
  for (std::size_t a = 0; a < margins.size(); ++a) {
    const double r = rank(margins[a]);
    if (r == best || (std::isfinite(best) &&
                      std::abs(r - best) <= kTieTolerance * std::max(1.0, std::abs(best))))
      return a;
  }
  return 0;
}

TEST(FallbackPolicy, ADeclaredFallbackOutOfRangeIsRefused) {
  EXPECT_NO_THROW(FallbackPolicy(3, 4));
  EXPECT_NO_THROW(FallbackPolicy(std::nullopt, 4));
  try {
    FallbackPolicy(4, 4);
    FAIL() << "joint action 4 of 4 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "fallback joint action 4 out of range (4 joint actions)");
  }
}

TEST(FallbackPolicy, TheArbiterCommandsTheDeclaredFallbackElseJointActionZero) {
  EXPECT_EQ(FallbackPolicy(7, 25).commanded(), 7u);
  EXPECT_EQ(FallbackPolicy(std::nullopt, 25).commanded(), 0u);  // the grid: every robot stays
}

TEST(FallbackPolicy, AnAgentAloneExecutesOnlyADeclaredFallback) {
  EXPECT_EQ(FallbackPolicy(7, 25).executed_without_arbiter(), std::optional<std::size_t>(7));
  EXPECT_EQ(FallbackPolicy(std::nullopt, 25).executed_without_arbiter(), std::nullopt);
}

TEST(FallbackPolicy, InfeasibleTakesTheDeclaredFallbackWhateverTheMargins) {
  const InfeasibleChoice c = FallbackPolicy(2, 3).when_infeasible({-0.5, -0.1, -0.9});
  EXPECT_EQ(c.action, 2u);
  EXPECT_EQ(c.rule, InfeasibleChoice::Rule::kDeclared);
}

TEST(FallbackPolicy, InfeasibleWithoutADeclaredFallbackTakesTheLargestMargin) {
  const FallbackPolicy none(std::nullopt, 4);
  const InfeasibleChoice c = none.when_infeasible({-0.5, std::nullopt, -0.125, kNaN});
  EXPECT_EQ(c.action, 2u);
  EXPECT_EQ(c.rule, InfeasibleChoice::Rule::kLargestMargin);
  EXPECT_DOUBLE_EQ(c.margin, -0.125);
  // Ties (within the tolerance) go to the lowest index.
  EXPECT_EQ(none.when_infeasible({-0.3, -0.2, -0.2 + 1e-14, -0.2}).action, 1u);
  // Nothing could be judged: the lowest index, said so.
  const InfeasibleChoice unjudged = none.when_infeasible({std::nullopt, kNaN, std::nullopt});
  EXPECT_EQ(unjudged.action, 0u);
  EXPECT_EQ(unjudged.rule, InfeasibleChoice::Rule::kNoneJudged);
}

TEST(FallbackPolicy, InfeasibleRuleMatchesTheRuleDecideHadOnRandomMargins) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> value(-1.0, 0.0);
  std::uniform_int_distribution<int> kind(0, 9);
  const FallbackPolicy none(std::nullopt, 8);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<std::optional<double>> margins(8);
    for (auto& m : margins) {
      const int k = kind(rng);
      if (k == 0) continue;                             // cannot be judged
      m = k == 1 ? kNaN : k == 2 ? -0.25 : value(rng);  // -0.25 makes ties
    }
    EXPECT_EQ(none.when_infeasible(margins).action, reference_largest_margin(margins))
        << "trial " << trial;
  }
}

// One barrier, h(b) = 0.1, and fixed h(b⁺) per candidate: none admissible at α0 = 0.3.
class InfeasibleOracle final : public DecisionOracle {
 public:
  std::size_t num_actions() const override { return next_.size(); }
  std::size_t num_constraints() const override { return 1; }
  std::string constraint_name(std::size_t) const override { return ""; }
  double reward(std::size_t a) const override { return static_cast<double>(a); }
  double utility_sign() const override { return 1.0; }
  double h(std::size_t) const override { return 0.1; }
  std::optional<double> h_next(std::size_t a, std::size_t) const override { return next_[a]; }

 private:
  std::vector<std::optional<double>> next_{-0.5, 0.0, -0.2, std::nullopt};
};

TEST(FallbackPolicy, DecideChoosesWhatThePolicyChooses) {
  const InfeasibleOracle oracle;
  for (const std::optional<std::size_t> declared : {std::optional<std::size_t>(), {2}, {3}}) {
    DecisionOptions options;
    options.algorithm = Algorithm::kGreedy;
    options.fallback = declared;
    const DecisionReport r = decide(oracle, options, std::nullopt);
    ASSERT_FALSE(r.feasible);
    std::vector<std::optional<double>> margins;
    for (const CandidateReport& c : r.candidates) margins.push_back(c.margin);
    EXPECT_EQ(r.action, FallbackPolicy(declared, 4).when_infeasible(margins).action);
    EXPECT_EQ(r.action, declared.value_or(1));  // margins −0.57, −0.07, −0.27, none
  }
}

TEST(FallbackPolicy, WhichCausesFailClosed) {
  EXPECT_FALSE(FallbackPolicy::latches(FallbackCause::kLate));
  EXPECT_FALSE(FallbackPolicy::latches(FallbackCause::kLost));
  EXPECT_FALSE(FallbackPolicy::latches(FallbackCause::kBeliefMismatch));
  EXPECT_TRUE(FallbackPolicy::latches(FallbackCause::kInconsistent));
  EXPECT_TRUE(FallbackPolicy::latches(FallbackCause::kAgentClash));
  EXPECT_TRUE(FallbackPolicy::latches(FallbackCause::kArbiterClash));
}

TEST(FallbackPolicy, AStepWaitsDecidesOrFallsBackInTheArbitersOrder) {
  using Action = StepVerdict::Action;
  StepConditions s;
  EXPECT_EQ(FallbackPolicy::judge(s).action, Action::kWait);
  s.deadline_passed = true;
  EXPECT_EQ(FallbackPolicy::judge(s).action, Action::kFallBack);
  EXPECT_EQ(FallbackPolicy::judge(s).cause, FallbackCause::kLate);
  s.inputs_complete = true;  // complete at the deadline: still decided
  EXPECT_EQ(FallbackPolicy::judge(s).action, Action::kDecide);
  s.replicas_disagree = true;
  EXPECT_EQ(FallbackPolicy::judge(s).cause, FallbackCause::kInconsistent);
  s.agent_lost = true;
  EXPECT_EQ(FallbackPolicy::judge(s).cause, FallbackCause::kLost);
  s.latched = FallbackCause::kArbiterClash;
  EXPECT_EQ(FallbackPolicy::judge(s).action, Action::kFallBack);
  EXPECT_EQ(FallbackPolicy::judge(s).cause, FallbackCause::kArbiterClash);
}

}  // namespace
}  // namespace beliefguard
