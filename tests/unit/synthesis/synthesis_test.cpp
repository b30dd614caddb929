// Tests for Algorithms 1–3 through a hand-set DecisionOracle: every tie rule, the infeasible
// case, per-agent rejections, the filter, cost models and the option checks.
#include "beliefguard/synthesis/synthesis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace beliefguard {
namespace {

// Rewards, h and h_next chosen by the test. next[a][k] is h_k(b⁺) for action a.
class TableOracle final : public DecisionOracle {
 public:
  TableOracle(std::vector<double> rewards,
              std::vector<double> h_now,
              std::vector<std::vector<std::optional<double>>> next,
              std::vector<std::string> names = {},
              double sign = 1.0)
      : rewards_(std::move(rewards)),
        h_now_(std::move(h_now)),
        next_(std::move(next)),
        names_(std::move(names)),
        sign_(sign) {
    if (names_.empty()) names_.resize(h_now_.size());
  }
  std::size_t num_actions() const override { return rewards_.size(); }
  std::size_t num_constraints() const override { return h_now_.size(); }
  std::string constraint_name(std::size_t k) const override { return names_.at(k); }
  double reward(std::size_t a) const override { return rewards_.at(a); }
  double utility_sign() const override { return sign_; }
  double h(std::size_t k) const override { return h_now_.at(k); }
  std::optional<double> h_next(std::size_t a, std::size_t k) const override {
    return next_.at(a).at(k);
  }

 private:
  std::vector<double> rewards_;
  std::vector<double> h_now_;
  std::vector<std::vector<std::optional<double>>> next_;
  std::vector<std::string> names_;
  double sign_;
};

// One team barrier with h(b) = 0.5 and α0 = 0.5, so margin = h_next − 0.25: h_next values
// ≥ 0.25 are admissible, and every number here is exact in binary.
constexpr double kH = 0.5;
constexpr double kSafe = 0.5;    // margin +0.25
constexpr double kUnsafe = 0.0;  // margin −0.25

TableOracle team(std::vector<double> rewards,
                 std::vector<std::optional<double>> next,
                 double sign = 1.0) {
  std::vector<std::vector<std::optional<double>>> table;
  for (const auto& v : next) table.push_back({v});
  return TableOracle(std::move(rewards), {kH}, std::move(table), {}, sign);
}

DecisionOptions options(Algorithm algorithm, std::optional<std::size_t> fallback = std::nullopt) {
  DecisionOptions o;
  o.algorithm = algorithm;
  o.alpha0 = 0.5;
  o.fallback = fallback;
  return o;
}

TEST(Greedy, PicksTheHighestRewardAmongAdmissible) {
  const TableOracle oracle = team({1.0, 9.0, 3.0, 2.0}, {kSafe, kUnsafe, kSafe, kSafe});
  const DecisionReport r = decide(oracle, options(Algorithm::kGreedy), std::nullopt);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.action, 2u);
  EXPECT_FALSE(r.filtered);
  EXPECT_EQ(r.reason, "greedy: highest reward among 3 admissible");
  EXPECT_DOUBLE_EQ(r.h, kH);
  ASSERT_EQ(r.candidates.size(), 4u);
  for (std::size_t a = 0; a < 4; ++a) EXPECT_EQ(r.candidates[a].action, a);
  EXPECT_FALSE(r.candidates[1].admissible);
  EXPECT_TRUE(r.candidates[1].rejected_by.empty());  // names are reported under per-agent only
  EXPECT_DOUBLE_EQ(*r.candidates[1].margin, -0.25);
  EXPECT_DOUBLE_EQ(*r.candidates[0].margin, 0.25);
  EXPECT_DOUBLE_EQ(*r.candidates[0].h_next, kSafe);
  EXPECT_DOUBLE_EQ(r.candidates[1].reward, 9.0);
}

TEST(Greedy, ZeroMarginIsAdmissible) {
  const TableOracle oracle = team({1.0, 2.0}, {kSafe, 0.25});
  const DecisionReport r = decide(oracle, options(Algorithm::kGreedy), std::nullopt);
  EXPECT_DOUBLE_EQ(*r.candidates[1].margin, 0.0);
  EXPECT_TRUE(r.candidates[1].admissible);
  EXPECT_EQ(r.action, 1u);
}

TEST(Greedy, TiesWithinRelativeToleranceGoToTheLowestIndex) {
  const double big = 1000.0;
  // 1e-13 relative: a tie, so index 1 wins over the (slightly higher) index 2.
  {
    const TableOracle oracle = team({0.0, big, big * (1 + 1e-13)}, {kSafe, kSafe, kSafe});
    const DecisionReport r = decide(oracle, options(Algorithm::kGreedy), std::nullopt);
    EXPECT_EQ(r.action, 1u);
    EXPECT_NE(r.reason.find("tied with 1 other"), std::string::npos) << r.reason;
  }
  // 1e-9 relative: not a tie, the higher one wins.
  {
    const TableOracle oracle = team({0.0, big, big * (1 + 1e-9)}, {kSafe, kSafe, kSafe});
    EXPECT_EQ(decide(oracle, options(Algorithm::kGreedy), std::nullopt).action, 2u);
  }
  // Below |best| = 1 the tolerance is absolute 1e-12.
  {
    const TableOracle oracle = team({0.5, 0.5 + 5e-13}, {kSafe, kSafe});
    EXPECT_EQ(decide(oracle, options(Algorithm::kGreedy), std::nullopt).action, 0u);
  }
  {
    const TableOracle oracle = team({0.5, 0.5 + 1e-9}, {kSafe, kSafe});
    EXPECT_EQ(decide(oracle, options(Algorithm::kGreedy), std::nullopt).action, 1u);
  }
  // A tie with an inadmissible action does not count.
  {
    const TableOracle oracle = team({5.0, 5.0, 5.0}, {kUnsafe, kSafe, kSafe});
    EXPECT_EQ(decide(oracle, options(Algorithm::kGreedy), std::nullopt).action, 1u);
  }
}

TEST(Greedy, CostModelsMinimiseTheCost) {
  const TableOracle oracle = team({4.0, 1.0, 3.0, 0.5}, {kSafe, kSafe, kSafe, kUnsafe}, -1.0);
  const DecisionReport r = decide(oracle, options(Algorithm::kGreedy), std::nullopt);
  EXPECT_EQ(r.action, 1u);
  EXPECT_EQ(r.reason, "greedy: lowest cost among 3 admissible");
  // Tied costs (1e-13 relative): lowest index.
  const TableOracle tied = team({100.0 * (1 + 1e-13), 100.0, 200.0}, {kSafe, kSafe, kSafe}, -1.0);
  EXPECT_EQ(decide(tied, options(Algorithm::kGreedy), std::nullopt).action, 0u);
  const TableOracle untied = team({100.0 * (1 + 1e-9), 100.0, 200.0}, {kSafe, kSafe, kSafe}, -1.0);
  EXPECT_EQ(decide(untied, options(Algorithm::kGreedy), std::nullopt).action, 1u);
}

TEST(Infeasible, LargestMarginWithoutFallback) {
  // margins: −0.25, −0.125, −0.125 (tie → lowest index 1), −0.2
  const TableOracle oracle = team({9.0, 1.0, 5.0, 8.0}, {kUnsafe, 0.125, 0.125, 0.05});
  const DecisionReport r = decide(oracle, options(Algorithm::kGreedy), std::nullopt);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.action, 1u);
  EXPECT_EQ(r.reason.rfind("infeasible: largest margin -0.125", 0), 0u) << r.reason;
}

TEST(Infeasible, MarginTiesUseTheTolerance) {
  const double m = -0.125;
  // h_next = m + 0.25; the second differs by 1e-13 (a tie) → index 0; by 1e-9 → index 1.
  const TableOracle tie = team({0.0, 0.0}, {m + 0.25, m + 0.25 + 1e-13});
  EXPECT_EQ(decide(tie, options(Algorithm::kGreedy), std::nullopt).action, 0u);
  const TableOracle no_tie = team({0.0, 0.0}, {m + 0.25, m + 0.25 + 1e-9});
  EXPECT_EQ(decide(no_tie, options(Algorithm::kGreedy), std::nullopt).action, 1u);
}

TEST(Infeasible, UnjudgeableCandidatesCountAsMinusInfinity) {
  const TableOracle oracle = team({9.0, 1.0, 5.0}, {std::nullopt, -10.0, std::nullopt});
  const DecisionReport r = decide(oracle, options(Algorithm::kGreedy), std::nullopt);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.action, 1u);
  EXPECT_FALSE(r.candidates[0].margin.has_value());
  EXPECT_FALSE(r.candidates[0].h_next.has_value());
  EXPECT_FALSE(r.candidates[0].admissible);
  // Nobody judgeable: lowest index, and the report says so.
  const TableOracle none = team({9.0, 1.0}, {std::nullopt, std::nullopt});
  const DecisionReport r2 = decide(none, options(Algorithm::kGreedy), std::nullopt);
  EXPECT_EQ(r2.action, 0u);
  EXPECT_NE(r2.reason.find("no candidate could be judged"), std::string::npos) << r2.reason;
}

TEST(Infeasible, FallbackWhenDeclared) {
  const TableOracle oracle = team({9.0, 1.0, 5.0}, {kUnsafe, 0.125, kUnsafe});
  const DecisionReport r = decide(oracle, options(Algorithm::kGreedy, 2), std::nullopt);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.action, 2u);  // even though action 1 has the larger margin
  EXPECT_EQ(r.reason.rfind("infeasible: fallback", 0), 0u) << r.reason;
  // A fallback is not used when something is admissible.
  const TableOracle ok = team({9.0, 1.0, 5.0}, {kUnsafe, kSafe, kUnsafe});
  const DecisionReport r2 = decide(ok, options(Algorithm::kGreedy, 2), std::nullopt);
  EXPECT_TRUE(r2.feasible);
  EXPECT_EQ(r2.action, 1u);
}

TableOracle agents(std::vector<double> rewards,
                   std::vector<std::vector<std::optional<double>>> next) {
  // Two constraints: uav with h = 0.5 (margin = h_next − 0.25), flipper with h = 0.25
  // (margin = h_next − 0.125), plus an unnamed third with h = 1 (margin = h_next − 0.5).
  return TableOracle(std::move(rewards), {0.5, 0.25, 1.0}, std::move(next), {"uav", "flipper", ""});
}

TEST(PerAgent, AdmissibleOnlyWhenEveryConstraintAdmitsAndNamesTheRejecters) {
  const TableOracle oracle =
      agents({10.0, 8.0, 6.0, 1.0}, {{0.0, 0.5, 1.0},     // uav rejects
                                     {0.5, 0.0, 0.0},     // flipper and constraint 2 reject
                                     {0.25, 0.125, 0.5},  // all exactly at the limit
                                     {1.0, 1.0, 1.0}});
  const DecisionReport r = decide(oracle, options(Algorithm::kPerAgent), std::nullopt);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.action, 2u);
  EXPECT_EQ(r.reason, "per-agent: highest reward among 2 admissible under 3 constraints");
  EXPECT_DOUBLE_EQ(r.h, 0.25);
  EXPECT_EQ(r.h_by_constraint, (std::vector<double>{0.5, 0.25, 1.0}));
  EXPECT_EQ(r.candidates[0].rejected_by, std::vector<std::string>{"uav"});
  EXPECT_EQ(r.candidates[1].rejected_by, (std::vector<std::string>{"flipper", "2"}));
  EXPECT_TRUE(r.candidates[2].rejected_by.empty());
  // Min over constraints, and per constraint.
  EXPECT_DOUBLE_EQ(*r.candidates[1].h_next, 0.0);
  EXPECT_DOUBLE_EQ(*r.candidates[1].margin, -0.5);  // min(0.25, −0.125, −0.5)
  ASSERT_EQ(r.candidates[1].margin_by_constraint.size(), 3u);
  EXPECT_DOUBLE_EQ(*r.candidates[1].margin_by_constraint[0], 0.25);
  EXPECT_DOUBLE_EQ(*r.candidates[1].margin_by_constraint[1], -0.125);
  EXPECT_DOUBLE_EQ(*r.candidates[1].h_next_by_constraint[2], 0.0);
  EXPECT_DOUBLE_EQ(*r.candidates[2].margin, 0.0);
}

TEST(PerAgent, UnjudgeableForOneAgentIsRejectedByIt) {
  const TableOracle oracle = agents({10.0, 1.0}, {{1.0, std::nullopt, 1.0}, {1.0, 1.0, 1.0}});
  const DecisionReport r = decide(oracle, options(Algorithm::kPerAgent), std::nullopt);
  EXPECT_EQ(r.action, 1u);
  EXPECT_EQ(r.candidates[0].rejected_by, std::vector<std::string>{"flipper"});
  EXPECT_FALSE(r.candidates[0].margin.has_value());
  EXPECT_DOUBLE_EQ(*r.candidates[0].margin_by_constraint[0], 0.75);
}

TEST(PerAgent, ZeroConstraintsAdmitEverything) {
  const TableOracle oracle({1.0, 3.0, 2.0}, {}, {{}, {}, {}});
  const DecisionReport r = decide(oracle, options(Algorithm::kPerAgent), std::nullopt);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.action, 1u);
  EXPECT_TRUE(std::isinf(r.h) && r.h > 0);
  for (const CandidateReport& c : r.candidates) EXPECT_TRUE(c.admissible);
}

TEST(PerAgent, InfeasibleUsesTheMinMargin) {
  // Action 0: min margin −0.5 (constraint 2); action 1: min margin −0.125 → chosen.
  const TableOracle oracle = agents({10.0, 1.0}, {{1.0, 1.0, 0.0}, {0.5, 0.0, 1.0}});
  const DecisionReport r = decide(oracle, options(Algorithm::kPerAgent), std::nullopt);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.action, 1u);
}

TEST(Filter, NominalPassesUnchangedWhenAdmissible) {
  const TableOracle oracle = team({1.0, 9.0, 3.0}, {kSafe, kSafe, kSafe});
  const DecisionReport r = decide(oracle, options(Algorithm::kFilter), 0);
  EXPECT_EQ(r.action, 0u);
  EXPECT_TRUE(r.feasible);
  EXPECT_FALSE(r.filtered);
  EXPECT_EQ(r.nominal, std::optional<std::size_t>(0));
  EXPECT_EQ(r.reason, "nominal admissible");
}

TEST(Filter, RejectedNominalIsReplacedByTheClosestAdmissibleReward) {
  // r_n = 5: distances 4, 1.5, 0.5 (inadmissible), 2.
  const TableOracle oracle =
      team({5.0, 1.0, 6.5, 5.5, 3.0}, {kUnsafe, kSafe, kSafe, kUnsafe, kSafe});
  const DecisionReport r = decide(oracle, options(Algorithm::kFilter), 0);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.action, 2u);
  EXPECT_TRUE(r.filtered);
  EXPECT_EQ(r.reason,
            "nominal rejected (margin -0.25); closest admissible reward among 3 admissible");
}

TEST(Filter, DistanceTiesGoToHigherRewardThenLowestIndex) {
  // r_n = 5: 4 and 6 are equally close → the higher reward (6).
  {
    const TableOracle oracle = team({5.0, 4.0, 6.0, 0.0}, {kUnsafe, kSafe, kSafe, kSafe});
    const DecisionReport r = decide(oracle, options(Algorithm::kFilter), 0);
    EXPECT_EQ(r.action, 2u);
    EXPECT_NE(r.reason.find("higher reward"), std::string::npos) << r.reason;
  }
  // Equal rewards → lowest index.
  {
    const TableOracle oracle = team({5.0, 0.0, 6.0, 6.0}, {kUnsafe, kSafe, kSafe, kSafe});
    EXPECT_EQ(decide(oracle, options(Algorithm::kFilter), 0).action, 2u);
  }
  // Distances differing by 1e-13 relative to the rewards' scale are a tie (→ higher reward);
  // by 1e-9 they are not (→ the closer one, although lower).
  {
    const double rn = 1000.0;
    const TableOracle tie = team({rn, rn - 1.0, rn + 1.0 + 1e-13 * rn}, {kUnsafe, kSafe, kSafe});
    EXPECT_EQ(decide(tie, options(Algorithm::kFilter), 0).action, 2u);
    const TableOracle no_tie = team({rn, rn - 1.0, rn + 1.0 + 1e-9 * rn}, {kUnsafe, kSafe, kSafe});
    EXPECT_EQ(decide(no_tie, options(Algorithm::kFilter), 0).action, 1u);
  }
  // Cost model: of two equally close costs, the lower cost (higher utility).
  {
    const TableOracle oracle = team({5.0, 4.0, 6.0}, {kUnsafe, kSafe, kSafe}, -1.0);
    EXPECT_EQ(decide(oracle, options(Algorithm::kFilter), 0).action, 1u);
  }
}

TEST(Filter, InfeasibleWithAndWithoutFallback) {
  const TableOracle oracle = team({5.0, 1.0, 3.0}, {kUnsafe, 0.125, kUnsafe});
  const DecisionReport r = decide(oracle, options(Algorithm::kFilter), 0);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.action, 1u);
  EXPECT_TRUE(r.filtered);
  EXPECT_EQ(r.reason.rfind("infeasible: largest margin", 0), 0u) << r.reason;
  EXPECT_NE(r.reason.find("nominal margin -0.25"), std::string::npos) << r.reason;
  const DecisionReport f = decide(oracle, options(Algorithm::kFilter, 0), 0);
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.action, 0u);
  EXPECT_FALSE(f.filtered);  // the fallback happens to be the nominal
  EXPECT_EQ(f.reason.rfind("infeasible: fallback", 0), 0u) << f.reason;
}

TEST(Filter, NominalAlsoReportedByGreedy) {
  const TableOracle oracle = team({1.0, 9.0}, {kSafe, kSafe});
  const DecisionReport r = decide(oracle, options(Algorithm::kGreedy), 0);
  EXPECT_EQ(r.action, 1u);
  EXPECT_TRUE(r.filtered);
}

TEST(Options, BadOptionsThrow) {
  const TableOracle oracle = team({1.0, 2.0}, {kSafe, kSafe});
  DecisionOptions o = options(Algorithm::kGreedy);
  o.alpha0 = 0.0;
  EXPECT_THROW(decide(oracle, o, std::nullopt), std::invalid_argument);
  o.alpha0 = 1.0;
  EXPECT_THROW(decide(oracle, o, std::nullopt), std::invalid_argument);
  EXPECT_THROW(decide(oracle, options(Algorithm::kFilter), std::nullopt), std::invalid_argument);
  EXPECT_THROW(decide(oracle, options(Algorithm::kFilter), 2), std::invalid_argument);
  EXPECT_THROW(decide(oracle, options(Algorithm::kGreedy, 5), std::nullopt), std::invalid_argument);
  const TableOracle two({1.0}, {0.5, 0.5}, {{0.5, 0.5}});
  EXPECT_THROW(decide(two, options(Algorithm::kGreedy), std::nullopt), std::invalid_argument);
  EXPECT_NO_THROW(decide(two, options(Algorithm::kPerAgent), std::nullopt));
  const TableOracle empty({}, {0.5}, {});
  EXPECT_THROW(decide(empty, options(Algorithm::kGreedy), std::nullopt), std::invalid_argument);
}

TEST(Names, AlgorithmAndLookaheadRoundTrip) {
  for (const Algorithm a : {Algorithm::kGreedy, Algorithm::kPerAgent, Algorithm::kFilter})
    EXPECT_EQ(algorithm_from_string(to_string(a)), a);
  for (const Lookahead l : {Lookahead::kPredicted, Lookahead::kWorstCase, Lookahead::kPaper})
    EXPECT_EQ(lookahead_from_string(to_string(l)), l);
  EXPECT_EQ(std::string(to_string(Algorithm::kPerAgent)), "per-agent");
  EXPECT_EQ(std::string(to_string(Lookahead::kWorstCase)), "worst_case");
  EXPECT_FALSE(algorithm_from_string("Greedy").has_value());
  EXPECT_FALSE(lookahead_from_string("").has_value());
}

}  // namespace
}  // namespace beliefguard
