// decide_factored against decide() (enumeration, the reference) on seeded random structured
// problems: every algorithm, both utility signs, ties within and just outside the tolerance,
// unjudgeable and NaN margins, empty admissible sets with and without a declared fallback.
#include "beliefguard/synthesis/factored_search.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "beliefguard/synthesis/all_constraints_oracle.hpp"
#include "beliefguard/synthesis/synthesis.hpp"
#include "same_decision.hpp"

namespace beliefguard {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A DecisionOracle given by tables: per-agent reward shares, per constraint h and h_next over
/// its scope's moves, and moves that leave every candidate unjudgeable.
class TableOracle final : public DecisionOracle {
 public:
  struct Constraint {
    std::vector<std::size_t> scope;
    double h = 0.0;
    std::vector<std::optional<double>> h_next;  // by the scope's moves
  };

  TableOracle(std::vector<std::vector<double>> rewards,
              std::vector<Constraint> constraints,
              std::vector<std::vector<bool>> judgeable,
              double sign)
      : rewards_(std::move(rewards)),
        constraints_(std::move(constraints)),
        judgeable_(std::move(judgeable)),
        sign_(sign) {
    std::vector<std::size_t> radices;
    for (const auto& r : rewards_) radices.push_back(r.size());
    joint_ = JointSpace(radices);
  }

  std::size_t num_actions() const override { return joint_.size(); }
  std::size_t num_constraints() const override { return constraints_.size(); }
  std::string constraint_name(std::size_t k) const override { return "c" + std::to_string(k); }
  double reward(std::size_t a) const override { return joint_reward(rewards_, joint_, a); }
  double utility_sign() const override { return sign_; }
  double h(std::size_t k) const override { return constraints_[k].h; }
  std::optional<double> h_next(std::size_t a, std::size_t k) const override {
    for (std::size_t i = 0; i < judgeable_.size(); ++i)
      if (!judgeable_[i][joint_.component(a, i)]) return std::nullopt;
    const Constraint& c = constraints_[k];
    std::size_t key = 0;
    for (const std::size_t i : c.scope) key = key * rewards_[i].size() + joint_.component(a, i);
    return c.h_next[key];
  }

  /// The structure, built as GridOracle::factored builds its own.
  FactoredProblem problem(double alpha0) const {
    const LinearClassK alpha(alpha0);
    FactoredProblem p;
    p.rewards = rewards_;
    for (const Constraint& c : constraints_)
      p.constraints.push_back(margin_constraint(c.scope, c.h, c.h_next, alpha));
    if (constraints_.empty()) return p;
    for (std::size_t i = 0; i < judgeable_.size(); ++i)
      if (auto c = judgeability_constraint(i, judgeable_[i])) p.constraints.push_back(*c);
    return p;
  }

 private:
  std::vector<std::vector<double>> rewards_;
  std::vector<Constraint> constraints_;
  std::vector<std::vector<bool>> judgeable_;
  double sign_;
  JointSpace joint_;
};

struct Shape {
  std::size_t max_agents = 5;
  std::size_t max_moves = 5;
  std::size_t max_constraints = 3;
};

// Rewards drawn from a few values, so ties are common; some shares moved by less than the tie
// tolerance and some by a little more.
double random_share(std::mt19937_64& rng) {
  static const double kValues[] = {0.0, 0.5, 1.0, -1.0, 2.0, 0.25};
  double v = kValues[rng() % 6];
  switch (rng() % 8) {
    case 0:
      v += 1e-13;  // ties within the tolerance
      break;
    case 1:
      v += 1e-9;  // outside it
      break;
    case 2:
      v = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
      break;
    default:
      break;
  }
  return v;
}

std::optional<double> random_h_next(std::mt19937_64& rng) {
  switch (rng() % 12) {
    case 0:
      return std::nullopt;
    case 1:
      return kNaN;
    default:
      return std::uniform_real_distribution<double>(-0.4, 0.6)(rng);
  }
}

TableOracle random_oracle(std::mt19937_64& rng, const Shape& shape, std::size_t constraints) {
  const std::size_t agents = 1 + rng() % shape.max_agents;
  std::vector<std::vector<double>> rewards(agents);
  std::vector<std::vector<bool>> judgeable(agents);
  for (std::size_t i = 0; i < agents; ++i) {
    const std::size_t moves = 1 + rng() % shape.max_moves;
    for (std::size_t m = 0; m < moves; ++m) {
      rewards[i].push_back(random_share(rng));
      judgeable[i].push_back(rng() % 15 != 0);
    }
  }
  std::vector<TableOracle::Constraint> cs;
  for (std::size_t k = 0; k < constraints; ++k) {
    TableOracle::Constraint c;
    for (std::size_t i = 0; i < agents; ++i)
      if (rng() % 3 == 0) c.scope.push_back(i);
    std::size_t keys = 1;
    for (const std::size_t i : c.scope) keys *= rewards[i].size();
    c.h = std::uniform_real_distribution<double>(0.0, 0.5)(rng);
    for (std::size_t key = 0; key < keys; ++key) c.h_next.push_back(random_h_next(rng));
    cs.push_back(std::move(c));
  }
  return TableOracle(std::move(rewards), std::move(cs), std::move(judgeable),
                     rng() % 4 == 0 ? -1.0 : 1.0);
}

DecisionReport decide_both(const DecisionOracle& judge,
                           const FactoredProblem& problem,
                           const DecisionOptions& options,
                           std::optional<std::size_t> nominal) {
  const DecisionReport want = decide(judge, options, nominal);
  const DecisionReport got = decide_factored(judge, problem, options, nominal);
  testing::expect_same_decision(got, want);
  return want;
}

TEST(FactoredSearch, EqualsEnumerationOnRandomProblems) {
  std::mt19937_64 rng(20261218);
  std::size_t infeasible = 0, filtered = 0, tied = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Algorithm algorithm =
        std::array{Algorithm::kGreedy, Algorithm::kPerAgent, Algorithm::kFilter}[trial % 3];
    const std::size_t constraints =
        algorithm == Algorithm::kPerAgent ? rng() % 4 : std::min<std::size_t>(1, rng() % 3);
    const TableOracle oracle = random_oracle(rng, Shape{}, constraints);
    DecisionOptions options;
    options.algorithm = algorithm;
    options.alpha0 = 0.5;
    if (rng() % 4 == 0) options.fallback = rng() % oracle.num_actions();
    const std::optional<std::size_t> nominal =
        algorithm == Algorithm::kFilter || rng() % 2 == 0
            ? std::optional<std::size_t>(rng() % oracle.num_actions())
            : std::nullopt;
    const DecisionReport r = decide_both(oracle, oracle.problem(options.alpha0), options, nominal);
    infeasible += r.feasible ? 0 : 1;
    filtered += r.filtered ? 1 : 0;
    tied += r.reason.find("tied") != std::string::npos ? 1 : 0;
  }
  // The draws reach every branch often enough for the equality to mean something.
  EXPECT_GT(infeasible, 100u);
  EXPECT_GT(filtered, 300u);
  EXPECT_GT(tied, 300u);
}

TEST(FactoredSearch, FilterAgainstSeveralConstraintsEqualsEnumeration) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 800; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const TableOracle oracle = random_oracle(rng, Shape{}, 2 + rng() % 2);
    const AllConstraintsOracle all(oracle, 0.4);
    DecisionOptions options;
    options.algorithm = Algorithm::kFilter;
    options.alpha0 = 0.4;
    decide_both(all, oracle.problem(options.alpha0), options, rng() % oracle.num_actions());
  }
}

TEST(FactoredSearch, LargeTeamsDecideWithoutListingTheirJointActions) {
  // 10 agents × 5 moves: 9 765 625 joint actions, three constraints of a few agents each.
  std::mt19937_64 rng(3);
  std::vector<std::vector<double>> rewards(10);
  for (auto& r : rewards)
    for (int m = 0; m < 5; ++m) r.push_back(std::uniform_real_distribution<double>(0, 1)(rng));
  std::vector<TableOracle::Constraint> cs;
  for (const std::size_t carrier : {7u, 8u, 9u}) {
    TableOracle::Constraint c{{carrier}, 0.1, {}};
    for (int m = 0; m < 5; ++m) c.h_next.push_back(m % 2 == 0 ? 0.2 : -0.3);
    cs.push_back(c);
  }
  const TableOracle oracle(rewards, cs,
                           std::vector<std::vector<bool>>(10, std::vector<bool>(5, true)), 1.0);
  DecisionOptions options;
  options.algorithm = Algorithm::kPerAgent;
  options.alpha0 = 0.5;
  const DecisionReport r = decide_factored(oracle, oracle.problem(0.5), options, std::nullopt);
  EXPECT_EQ(r.num_candidates, 9765625u);
  EXPECT_EQ(r.num_admissible, 9765625u / 125 * 27);  // three allowed moves per carrier
  EXPECT_LE(r.candidates.size(), 2u);
  // The best admissible: every agent's largest share, the carriers' among moves 0, 2 and 4.
  const JointSpace joint(std::vector<std::size_t>(10, 5));
  for (std::size_t i = 0; i < 10; ++i) {
    std::size_t best = 0;
    for (std::size_t m = 0; m < 5; ++m)
      if ((i < 7 || m % 2 == 0) && rewards[i][m] > rewards[i][best]) best = m;
    EXPECT_EQ(joint.component(r.action, i), best) << "agent " << i;
  }
}

TEST(FactoredSearch, MostRewardingInadmissibleEqualsTheScan) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 1000; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const TableOracle oracle = random_oracle(rng, Shape{}, rng() % 4);
    DecisionOptions options;
    options.algorithm = Algorithm::kPerAgent;
    options.alpha0 = 0.5;
    const FactoredProblem p = oracle.problem(options.alpha0);
    // Rewards compare in the model's own values, whatever the oracle's sign.
    const DecisionReport all = decide(oracle, options, std::nullopt);
    EXPECT_EQ(most_rewarding_inadmissible(p), most_rewarding_inadmissible(all));
    for (std::size_t a = 0; a < oracle.num_actions(); ++a)
      ASSERT_EQ(is_admissible(p, a), all.candidate(a).admissible) << "action " << a;
  }
}

TEST(FactoredSearch, RefusesAProblemThatDoesNotFitTheOracle) {
  const TableOracle oracle({{1.0, 2.0}, {0.0, 1.0, 2.0}}, {}, {{true, true}, {true, true, true}},
                           1.0);
  FactoredProblem wrong = oracle.problem(0.5);
  wrong.rewards.pop_back();
  DecisionOptions options;
  EXPECT_THROW(decide_factored(oracle, wrong, options, std::nullopt), std::invalid_argument);
  FactoredProblem bad_scope = oracle.problem(0.5);
  bad_scope.constraints.push_back({{1, 0}, std::vector<std::optional<double>>(6, 1.0)});
  EXPECT_THROW(decide_factored(oracle, bad_scope, options, std::nullopt), std::invalid_argument);
  FactoredProblem bad_table = oracle.problem(0.5);
  bad_table.constraints.push_back({{1}, {1.0}});
  EXPECT_THROW(decide_factored(oracle, bad_table, options, std::nullopt), std::invalid_argument);
}

}  // namespace
}  // namespace beliefguard
