// FlatOracle against a naive reference written here with plain loops over dense T and O
// (predicted, worst_case by enumerating every z, paper), on seeded random sparse models and tiger.
#include "beliefguard/synthesis/flat_oracle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "beliefguard/io/model_loader.hpp"
#include "random_model.hpp"
#include "test_paths.hpp"

namespace beliefguard {
namespace {

using testing::random_barrier;
using testing::random_belief;
using testing::random_model;

// The reference: dense matrices and loops, every posterior formed explicitly.
class NaiveOracle final : public DecisionOracle {
 public:
  NaiveOracle(const Mpomdp& model,
              std::vector<NamedBarrier> constraints,
              Lookahead lookahead,
              const Eigen::VectorXd& belief,
              const PreviousStep* previous)
      : model_(model),
        constraints_(std::move(constraints)),
        lookahead_(lookahead),
        belief_(belief),
        previous_(previous) {}

  std::size_t num_actions() const override { return model_.num_joint_actions(); }
  std::size_t num_constraints() const override { return constraints_.size(); }
  std::string constraint_name(std::size_t k) const override { return constraints_[k].name; }
  double utility_sign() const override { return model_.utility_sign(); }
  double reward(std::size_t a) const override {
    double r = 0.0;
    for (std::size_t q = 0; q < model_.num_states(); ++q)
      r += belief_(idx(q)) * model_.reward(idx(q), idx(a));
    return r;
  }
  double h(std::size_t k) const override {
    const bool paper = lookahead_ == Lookahead::kPaper && previous_ != nullptr;
    return constraints_[k].barrier.evaluate(paper ? previous_->belief : belief_);
  }
  std::optional<double> h_next(std::size_t a, std::size_t k) const override {
    const Barrier& h = constraints_[k].barrier;
    if (lookahead_ == Lookahead::kPaper && previous_ != nullptr) {
      const std::optional<Eigen::VectorXd> post =
          posterior(previous_->belief, a, previous_->observation, 1e-300);
      if (!post) return std::nullopt;
      return h.evaluate(*post);
    }
    if (lookahead_ == Lookahead::kWorstCase) {
      std::optional<double> worst;
      for (std::size_t z = 0; z < model_.num_joint_observations(); ++z) {
        const std::optional<Eigen::VectorXd> post =
            posterior(belief_, a, z, kWorstCaseMinLikelihood);
        if (!post) continue;
        const double v = h.evaluate(*post);
        if (!worst || v < *worst) worst = v;
      }
      return worst;
    }
    return h.evaluate(predicted(belief_, a));
  }

  Eigen::VectorXd predicted(const Eigen::VectorXd& b, std::size_t a) const {
    const Eigen::MatrixXd t(model_.transitions[a]);
    const std::size_t n = model_.num_states();
    Eigen::VectorXd out = Eigen::VectorXd::Zero(idx(n));
    for (std::size_t q = 0; q < n; ++q)
      for (std::size_t q2 = 0; q2 < n; ++q2) out(idx(q2)) += t(idx(q), idx(q2)) * b(idx(q));
    return out;
  }
  // Paper eq. (1), nullopt when P(z|b,a) ≤ threshold.
  std::optional<Eigen::VectorXd> posterior(const Eigen::VectorXd& b,
                                           std::size_t a,
                                           std::size_t z,
                                           double threshold) const {
    const Eigen::MatrixXd o(model_.observations[a]);
    const Eigen::VectorXd pred = predicted(b, a);
    Eigen::VectorXd out(pred.size());
    double likelihood = 0.0;
    for (Eigen::Index q2 = 0; q2 < pred.size(); ++q2) {
      out(q2) = o(q2, idx(z)) * pred(q2);
      likelihood += out(q2);
    }
    if (!(likelihood > threshold)) return std::nullopt;
    for (Eigen::Index q2 = 0; q2 < pred.size(); ++q2) out(q2) /= likelihood;
    return out;
  }

 private:
  static Eigen::Index idx(std::size_t i) { return static_cast<Eigen::Index>(i); }
  const Mpomdp& model_;
  std::vector<NamedBarrier> constraints_;
  Lookahead lookahead_;
  const Eigen::VectorXd& belief_;
  const PreviousStep* previous_;
};

void expect_same(const DecisionOracle& fast,
                 const DecisionOracle& naive,
                 const std::string& where) {
  ASSERT_EQ(fast.num_actions(), naive.num_actions()) << where;
  ASSERT_EQ(fast.num_constraints(), naive.num_constraints()) << where;
  EXPECT_EQ(fast.utility_sign(), naive.utility_sign()) << where;
  for (std::size_t k = 0; k < fast.num_constraints(); ++k) {
    EXPECT_EQ(fast.constraint_name(k), naive.constraint_name(k)) << where;
    EXPECT_NEAR(fast.h(k), naive.h(k), 1e-12) << where << " k=" << k;
  }
  for (std::size_t a = 0; a < fast.num_actions(); ++a) {
    EXPECT_NEAR(fast.reward(a), naive.reward(a), 1e-12) << where << " a=" << a;
    for (std::size_t k = 0; k < fast.num_constraints(); ++k) {
      const std::optional<double> x = fast.h_next(a, k);
      const std::optional<double> y = naive.h_next(a, k);
      ASSERT_EQ(x.has_value(), y.has_value()) << where << " a=" << a << " k=" << k;
      if (x) {
        EXPECT_NEAR(*x, *y, 1e-12) << where << " a=" << a << " k=" << k;
      }
    }
  }
}

struct Case {
  Lookahead lookahead;
  bool with_previous;
};

class FlatOracleVsNaive : public ::testing::TestWithParam<Case> {};

TEST_P(FlatOracleVsNaive, RandomSparseModelsAgreeTo1e12) {
  const Case c = GetParam();
  std::size_t unjudgeable = 0;
  std::size_t admissible_differs = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    testing::RandomModelShape shape;
    shape.states = 4 + seed % 6;
    if (seed % 5 == 0) shape.values = ValueSense::kCost;
    const Mpomdp model = random_model(seed, shape);
    std::mt19937_64 rng(seed * 7919);
    const Eigen::VectorXd b = random_belief(rng, model.num_states());
    PreviousStep previous{
        random_belief(rng, model.num_states()),
        std::uniform_int_distribution<std::size_t>(0, model.num_joint_observations() - 1)(rng)};
    std::vector<NamedBarrier> constraints;
    const std::size_t k_count = 1 + seed % 3;
    for (std::size_t k = 0; k < k_count; ++k)
      constraints.push_back(
          {"agent" + std::to_string(k), random_barrier(rng, model.num_states(), 3)});
    const PreviousStep* prev = c.with_previous ? &previous : nullptr;
    const FlatOracle fast(model, constraints, c.lookahead, b, prev);
    const NaiveOracle naive(model, constraints, c.lookahead, b, prev);
    const std::string where = "seed " + std::to_string(seed);
    expect_same(fast, naive, where);
    for (std::size_t a = 0; a < model.num_joint_actions(); ++a)
      if (!fast.h_next(a, 0)) ++unjudgeable;

    // The decisions built on them agree too, reports included.
    DecisionOptions options;
    options.algorithm = Algorithm::kPerAgent;
    options.alpha0 = 0.3;
    const DecisionReport x = decide(fast, options, std::nullopt);
    const DecisionReport y = decide(naive, options, std::nullopt);
    EXPECT_EQ(x.action, y.action) << where;
    EXPECT_EQ(x.feasible, y.feasible) << where;
    EXPECT_EQ(x.reason, y.reason) << where;
    for (std::size_t a = 0; a < model.num_joint_actions(); ++a) {
      EXPECT_EQ(x.candidates[a].rejected_by, y.candidates[a].rejected_by) << where << " a=" << a;
      if (!x.candidates[a].admissible) ++admissible_differs;
    }
  }
  // Non-vacuous: some candidates were rejected; under `paper` some were unjudgeable.
  EXPECT_GT(admissible_differs, 0u);
  if (c.lookahead == Lookahead::kPaper && c.with_previous) {
    EXPECT_GT(unjudgeable, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Lookaheads,
                         FlatOracleVsNaive,
                         ::testing::Values(Case{Lookahead::kPredicted, false},
                                           Case{Lookahead::kPredicted, true},
                                           Case{Lookahead::kWorstCase, false},
                                           Case{Lookahead::kWorstCase, true},
                                           Case{Lookahead::kPaper, false},
                                           Case{Lookahead::kPaper, true}),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return std::string(param_info.param.lookahead == Lookahead::kPredicted
                                                  ? "predicted"
                                              : param_info.param.lookahead == Lookahead::kWorstCase
                                                  ? "worst_case"
                                                  : "paper") +
                                  (param_info.param.with_previous ? "_with_previous"
                                                                  : "_first_step");
                         });

// Two states, a perfect-memory "listen" (T = I, 85% correct) and a "reset" that mixes.
// Under `peek`, observation `right` never occurs (O(·, peek, right) = 0).
Mpomdp listen_model() {
  ModelBuilder b("listen", {AgentSpec{"robot", {"listen", "reset", "peek"}, {"left", "right"}}},
                 {"sl", "sr"});
  constexpr std::size_t kAny = ModelBuilder::kAny;
  b.set_transition(0, 0, 0, 1.0, {});
  b.set_transition(0, 1, 1, 1.0, {});
  b.set_transition(1, kAny, kAny, 0.5, {});
  b.set_transition(2, 0, 0, 1.0, {});
  b.set_transition(2, 1, 1, 1.0, {});
  b.set_observation(0, 0, 0, 0.85, {});
  b.set_observation(0, 0, 1, 0.15, {});
  b.set_observation(0, 1, 0, 0.15, {});
  b.set_observation(0, 1, 1, 0.85, {});
  b.set_observation(1, kAny, kAny, 0.5, {});
  b.set_observation(2, kAny, 0, 1.0, {});
  b.set_reward(0, kAny, kAny, kAny, -1.0, {});
  b.set_reward(1, 0, kAny, kAny, 4.0, {});
  b.set_reward(1, 1, kAny, kAny, -2.0, {});
  b.set_reward(2, kAny, kAny, kAny, -3.0, {});
  return std::move(b).build();
}

TEST(FlatOracle, HandComputedLookaheads) {
  const Mpomdp model = listen_model();
  const Eigen::VectorXd b = Eigen::Vector2d(0.5, 0.5);
  const std::vector<NamedBarrier> team{{"", Barrier::at_least({0}, 0.3)}};
  const FlatOracle predicted(model, team, Lookahead::kPredicted, b, nullptr);
  EXPECT_DOUBLE_EQ(predicted.h(0), 0.2);
  EXPECT_DOUBLE_EQ(*predicted.h_next(0, 0), 0.2);  // T = I
  EXPECT_DOUBLE_EQ(predicted.reward(1), 1.0);      // 0.5·4 + 0.5·(−2)
  const FlatOracle worst(model, team, Lookahead::kWorstCase, b, nullptr);
  EXPECT_NEAR(*worst.h_next(0, 0), 0.15 - 0.3, 1e-15);  // hearing `right`
  EXPECT_NEAR(*worst.h_next(1, 0), 0.2, 1e-15);         // reset: uninformative
  EXPECT_NEAR(*worst.h_next(2, 0), 0.2, 1e-15);  // peek: only `left` is possible, skipped `right`
}

TEST(FlatOracle, PaperJudgesFromThePreviousBeliefAndRejectsImpossibleObservations) {
  const Mpomdp model = listen_model();
  const Eigen::VectorXd previous_belief = Eigen::Vector2d(0.5, 0.5);
  const Eigen::VectorXd now = Eigen::Vector2d(0.15, 0.85);  // after listen, heard right
  const PreviousStep previous{previous_belief, 1};
  const std::vector<NamedBarrier> team{{"", Barrier::at_least({0}, 0.1)}};
  const FlatOracle oracle(model, team, Lookahead::kPaper, now, &previous);
  EXPECT_DOUBLE_EQ(oracle.h(0), 0.4);                       // h(b^{t−1})
  EXPECT_NEAR(*oracle.h_next(0, 0), 0.15 - 0.1, 1e-15);     // update(b^{t−1}, listen, right)
  EXPECT_FALSE(oracle.h_next(2, 0).has_value());            // right is impossible under peek
  EXPECT_DOUBLE_EQ(oracle.reward(1), 0.15 * 4 - 0.85 * 2);  // rewards at b^t
  DecisionOptions options;
  options.alpha0 = 0.5;
  const DecisionReport r = decide(oracle, options, std::nullopt);
  EXPECT_FALSE(r.candidates[2].admissible);
  EXPECT_FALSE(r.candidates[2].margin.has_value());

  // First decision: no previous step, `paper` judges the prediction like `predicted`.
  const FlatOracle first(model, team, Lookahead::kPaper, now, nullptr);
  const FlatOracle pred(model, team, Lookahead::kPredicted, now, nullptr);
  EXPECT_DOUBLE_EQ(first.h(0), pred.h(0));
  for (std::size_t a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(*first.h_next(a, 0), *pred.h_next(a, 0));
}

TEST(FlatOracle, RepeatedQueriesAreStable) {
  // The per-action cache and shared scratch vectors must not leak one action into another.
  const Mpomdp model = random_model(99);
  std::mt19937_64 rng(5);
  const Eigen::VectorXd b = random_belief(rng, model.num_states());
  const std::vector<NamedBarrier> constraints{{"x", random_barrier(rng, model.num_states(), 2)},
                                              {"y", random_barrier(rng, model.num_states(), 2)}};
  for (const Lookahead l : {Lookahead::kPredicted, Lookahead::kWorstCase}) {
    const FlatOracle oracle(model, constraints, l, b, nullptr);
    const NaiveOracle naive(model, constraints, l, b, nullptr);
    for (std::size_t a = model.num_joint_actions(); a-- > 0;) {
      for (std::size_t k = 0; k < 2; ++k) {
        const auto first = oracle.h_next(a, k);
        EXPECT_EQ(first, oracle.h_next(a, k));
        EXPECT_NEAR(*first, *naive.h_next(a, k), 1e-12);
      }
    }
  }
}

TEST(FlatOracle, CostModelsReportTheirSign) {
  testing::RandomModelShape shape;
  shape.values = ValueSense::kCost;
  const Mpomdp model = random_model(3, shape);
  const Eigen::VectorXd b = model.start;
  const FlatOracle oracle(model, {}, Lookahead::kPredicted, b, nullptr);
  EXPECT_EQ(oracle.utility_sign(), -1.0);
  EXPECT_EQ(oracle.num_constraints(), 0u);
  // With no constraints, greedy on a cost model picks the lowest expected cost.
  const DecisionReport r = decide(oracle, DecisionOptions{}, std::nullopt);
  for (std::size_t a = 0; a < model.num_joint_actions(); ++a)
    EXPECT_LE(oracle.reward(r.action), oracle.reward(a));
}

TEST(FlatOracle, RejectsMismatchedInputs) {
  const Mpomdp model = listen_model();
  const Eigen::VectorXd b = Eigen::Vector2d(0.5, 0.5);
  const Eigen::VectorXd wrong = Eigen::Vector3d(0.2, 0.3, 0.5);
  const std::vector<NamedBarrier> ok{{"", Barrier::at_least({1}, 0.3)}};
  EXPECT_THROW(FlatOracle(model, ok, Lookahead::kPredicted, wrong, nullptr), std::invalid_argument);
  EXPECT_THROW(
      FlatOracle(model, {{"", Barrier::at_least({2}, 0.3)}}, Lookahead::kPredicted, b, nullptr),
      std::invalid_argument);
  const PreviousStep bad_z{b, 2};
  EXPECT_THROW(FlatOracle(model, ok, Lookahead::kPaper, b, &bad_z), std::invalid_argument);
  const PreviousStep bad_b{wrong, 0};
  EXPECT_THROW(FlatOracle(model, ok, Lookahead::kPaper, b, &bad_b), std::invalid_argument);
  const FlatOracle oracle(model, ok, Lookahead::kPredicted, b, nullptr);
  EXPECT_THROW((void)oracle.h_next(3, 0), std::out_of_range);
  EXPECT_THROW((void)oracle.h_next(0, 1), std::out_of_range);
}

TEST(FlatOracle, TigerAgreesWithTheNaiveReference) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const std::filesystem::path path = dir / "pomdp" / "pomdp-solve" / "tiger.95.POMDP";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  const Mpomdp model = load_model(path.string()).model;
  const std::size_t left = *model.find_state("tiger-left");
  const std::vector<NamedBarrier> team{
      {"", Barrier::all({Barrier::at_least({left}, 0.2), Barrier::at_most({left}, 0.8)})}};
  const Eigen::VectorXd b = model.start;
  const PreviousStep previous{Eigen::Vector2d(0.5, 0.5),
                              *model.find_joint_observation("tiger-left", nullptr)};
  for (const Lookahead l : {Lookahead::kPredicted, Lookahead::kWorstCase, Lookahead::kPaper}) {
    const FlatOracle fast(model, team, l, b, &previous);
    const NaiveOracle naive(model, team, l, b, &previous);
    expect_same(fast, naive, std::string("tiger ") + to_string(l));
  }
  // At the uniform start greedy listens (−1 beats opening a door, −45 in expectation).
  const FlatOracle oracle(model, team, Lookahead::kPredicted, b, nullptr);
  const DecisionReport r = decide(oracle, DecisionOptions{}, std::nullopt);
  EXPECT_EQ(model.joint_action_name(r.action), "listen");
}

}  // namespace
}  // namespace beliefguard
