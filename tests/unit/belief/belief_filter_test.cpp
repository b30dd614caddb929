// The sparse belief filter against a naive loop implementation of eq. (1) and hand-worked tiger
// steps.
#include "beliefguard/belief/belief_filter.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <optional>
#include <string>

#include "beliefguard/io/model_loader.hpp"
#include "beliefguard/model/model_builder.hpp"
#include "random_model.hpp"
#include "test_paths.hpp"

namespace beliefguard {
namespace {

constexpr std::size_t kAny = ModelBuilder::kAny;

// Eq. (1) written as plain loops over dense T and O: the reference the fast path must match.
Eigen::VectorXd naive_update(const Mpomdp& m,
                             const Eigen::VectorXd& b,
                             std::size_t a,
                             std::size_t z) {
  const Eigen::MatrixXd t = Eigen::MatrixXd(m.transitions[a]);
  const Eigen::MatrixXd o = Eigen::MatrixXd(m.observations[a]);
  const auto n = static_cast<Eigen::Index>(m.num_states());
  Eigen::VectorXd out(n);
  double norm = 0.0;
  for (Eigen::Index q2 = 0; q2 < n; ++q2) {
    double s = 0.0;
    for (Eigen::Index q = 0; q < n; ++q) s += t(q, q2) * b[q];
    out[q2] = o(q2, static_cast<Eigen::Index>(z)) * s;
    norm += out[q2];
  }
  return out / norm;
}

// Eq. (1) as the filter computed it before its fast paths (scatter every row with mass in state
// order, walk O's whole column, divide every entry): the fast paths must give these bits.
std::optional<Eigen::VectorXd> plain_sparse_update(const Mpomdp& m,
                                                   const Eigen::VectorXd& b,
                                                   std::size_t a,
                                                   std::size_t z) {
  const TransitionMatrix& t = m.transitions[a];
  Eigen::VectorXd pred = Eigen::VectorXd::Zero(t.cols());
  for (Eigen::Index q = 0; q < t.outerSize(); ++q) {
    if (b[q] == 0.0) continue;
    for (TransitionMatrix::InnerIterator it(t, q); it; ++it) pred[it.col()] += b[q] * it.value();
  }
  Eigen::VectorXd out = Eigen::VectorXd::Zero(pred.size());
  double likelihood = 0.0;
  for (ObservationMatrix::InnerIterator it(m.observations[a], static_cast<Eigen::Index>(z)); it;
       ++it) {
    out[it.row()] = it.value() * pred[it.row()];
    likelihood += out[it.row()];
  }
  if (!(likelihood > kMinObservationLikelihood)) return std::nullopt;
  return out / likelihood;
}

// Every entry the same to the bit (so +0.0 and -0.0 differ, and NaN equals itself).
::testing::AssertionResult same_bits(const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
  if (x.size() != y.size())
    return ::testing::AssertionFailure() << "sizes " << x.size() << " and " << y.size();
  for (Eigen::Index q = 0; q < x.size(); ++q)
    if (std::bit_cast<std::uint64_t>(x[q]) != std::bit_cast<std::uint64_t>(y[q]))
      return ::testing::AssertionFailure() << "state " << q << ": " << x[q] << " vs " << y[q];
  return ::testing::AssertionSuccess();
}

// update_into, correct_into after predict_into, update and try_update against the plain loops on
// one step, bit for bit, likelihood included.
void expect_same_bits_as_plain(
    const Mpomdp& m, const Belief& b, std::size_t a, std::size_t z, const std::string& where) {
  SCOPED_TRACE(where);
  const std::optional<Eigen::VectorXd> expected = plain_sparse_update(m, b, a, z);
  Belief out = Belief::Constant(3, 7.0);  // a stale vector of another size must not matter
  const std::optional<double> likelihood = update_into(m, b, a, z, out);
  Belief pred, corrected;
  predict_into(m, b, a, pred);
  const std::optional<double> likelihood2 = correct_into(m, pred, a, z, corrected);
  ASSERT_EQ(expected.has_value(), likelihood.has_value());
  ASSERT_EQ(expected.has_value(), likelihood2.has_value());
  EXPECT_EQ(expected.has_value(), try_update(m, b, a, z).has_value());
  if (!expected) return;
  EXPECT_TRUE(same_bits(out, *expected));
  EXPECT_TRUE(same_bits(corrected, *expected));
  EXPECT_TRUE(same_bits(update(m, b, a, z), *expected));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(*likelihood), std::bit_cast<std::uint64_t>(*likelihood2));
}

Mpomdp tiger() {
  ModelBuilder b(
      "tiger", {AgentSpec{"0", {"listen", "open-left", "open-right"}, {"hear-left", "hear-right"}}},
      {"tiger-left", "tiger-right"});
  b.set_transition(0, kAny, kAny, 0.0, {});
  b.set_transition(0, 0, 0, 1.0, {});
  b.set_transition(0, 1, 1, 1.0, {});
  b.set_transition(1, kAny, kAny, 0.5, {});
  b.set_transition(2, kAny, kAny, 0.5, {});
  b.set_observation(0, 0, 0, 0.85, {});
  b.set_observation(0, 0, 1, 0.15, {});
  b.set_observation(0, 1, 0, 0.15, {});
  b.set_observation(0, 1, 1, 0.85, {});
  b.set_observation(1, kAny, kAny, 0.5, {});
  b.set_observation(2, kAny, kAny, 0.5, {});
  b.set_reward(0, kAny, kAny, kAny, -1.0, {});
  b.set_reward(1, 0, kAny, kAny, -100.0, {});
  b.set_reward(1, 1, kAny, kAny, 10.0, {});
  b.set_reward(2, 0, kAny, kAny, 10.0, {});
  b.set_reward(2, 1, kAny, kAny, -100.0, {});
  return std::move(b).build();
}

TEST(BeliefFilter, TigerListenHearLeftFromUniform) {
  const Mpomdp m = tiger();
  const Belief b = update(m, m.start, 0, 0);
  EXPECT_DOUBLE_EQ(b[0], 0.85);
  EXPECT_DOUBLE_EQ(b[1], 0.15);
  // Twice: 0.85² / (0.85² + 0.15²) = 0.7225 / 0.745
  const Belief b2 = update(m, b, 0, 0);
  EXPECT_NEAR(b2[0], 0.7225 / 0.745, 1e-15);
  // Opening a door resets to uniform whatever is heard.
  const Belief b3 = update(m, b2, 1, 1);
  EXPECT_DOUBLE_EQ(b3[0], 0.5);
}

TEST(BeliefFilter, TigerExpectedRewards) {
  const Mpomdp m = tiger();
  Belief b(2);
  b << 0.85, 0.15;
  const Eigen::VectorXd r = expected_rewards(m, b);
  EXPECT_DOUBLE_EQ(r[0], -1.0);
  EXPECT_DOUBLE_EQ(r[1], 0.85 * -100.0 + 0.15 * 10.0);
  EXPECT_DOUBLE_EQ(r[2], 0.85 * 10.0 + 0.15 * -100.0);
}

TEST(BeliefFilter, LikelihoodsSumToOneAndMatchTheNormaliser) {
  const Mpomdp m = tiger();
  Belief b(2);
  b << 0.3, 0.7;
  const Belief pred = predict(m, b, 0);
  const Eigen::VectorXd p = observation_likelihoods(m, pred, 0);
  EXPECT_NEAR(p.sum(), 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(p[0], 0.3 * 0.85 + 0.7 * 0.15);
  Belief out;
  const std::optional<double> norm = correct_into(m, pred, 0, 0, out);
  ASSERT_TRUE(norm);
  EXPECT_DOUBLE_EQ(*norm, p[0]);
}

TEST(BeliefFilter, DecTigerBothListenBothHearLeft) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(data);
  const Mpomdp m = load_model((data / "dpomdp/madp/dectiger.dpomdp").string()).model;
  std::string why;
  const std::optional<std::size_t> listen = m.find_joint_action("listen,listen", &why);
  const std::optional<std::size_t> hl = m.find_joint_observation("hear-left,hear-left", &why);
  const std::optional<std::size_t> hlr = m.find_joint_observation("hear-left,hear-right", &why);
  ASSERT_TRUE(listen && hl && hlr) << why;
  ASSERT_EQ(m.states[0], "tiger-left");
  // Independent 0.85-accurate ears: P(HL,HL | TL) = 0.85², P(HL,HL | TR) = 0.15².
  const Belief b = update(m, m.start, *listen, *hl);
  EXPECT_NEAR(b[0], 0.7225 / (0.7225 + 0.0225), 1e-15);
  // Contradicting ears leave the uniform belief unchanged.
  const Belief c = update(m, m.start, *listen, *hlr);
  EXPECT_NEAR(c[0], 0.5, 1e-15);
  // Then the two agreeing readings again: 0.9698… → 0.9988…
  const Belief d = update(m, b, *listen, *hl);
  const double l = 0.7225 * b[0], r = 0.0225 * b[1];
  EXPECT_NEAR(d[0], l / (l + r), 1e-15);
}

TEST(BeliefFilter, ImpossibleObservationIsATypedErrorNamingActionAndObservation) {
  ModelBuilder b("det", {AgentSpec{"0", {"look"}, {"red", "blue"}}}, {"r", "b"});
  b.set_transition(kAny, kAny, kAny, 0.0, {});
  b.set_transition(0, 0, 0, 1.0, {});
  b.set_transition(0, 1, 1, 1.0, {});
  b.set_observation(0, 0, 0, 1.0, {});
  b.set_observation(0, 1, 1, 1.0, {});
  b.set_observation(0, 0, 1, 0.0, {});
  b.set_observation(0, 1, 0, 0.0, {});
  Eigen::VectorXd start(2);
  start << 1.0, 0.0;
  b.set_start(start, {});
  const Mpomdp m = std::move(b).build();
  try {
    (void)update(m, m.start, 0, 1);
    FAIL() << "expected ImpossibleObservation";
  } catch (const ImpossibleObservation& e) {
    EXPECT_EQ(e.action(), 0u);
    EXPECT_EQ(e.observation(), 1u);
    EXPECT_EQ(e.likelihood(), 0.0);
    EXPECT_NE(std::string(e.what()).find("observation 1 (blue) after action 0 (look)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(try_update(m, m.start, 0, 1));
  EXPECT_TRUE(try_update(m, m.start, 0, 0));
}

TEST(BeliefFilter, SparseUpdateMatchesNaiveLoopsOnRandomModels) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    testing::RandomModelShape shape;
    shape.states = 5 + seed % 17;
    shape.successors_per_row = 1 + seed % 4;
    shape.observations_per_row = 1 + seed % 3;
    shape.actions_per_agent = {2, 1 + seed % 3};
    shape.observations_per_agent = {2, 2};
    const Mpomdp m = testing::random_model(seed, shape);
    std::mt19937_64 rng(seed * 7919);
    Belief b = m.start;
    for (int step = 0; step < 30; ++step) {
      const std::size_t a = rng() % m.num_joint_actions();
      const Belief pred = predict(m, b, a);
      const Eigen::VectorXd pz = observation_likelihoods(m, pred, a);
      ASSERT_NEAR(pz.sum(), 1.0, 1e-12);
      // Draw an observation with positive likelihood.
      std::discrete_distribution<std::size_t> draw(pz.data(), pz.data() + pz.size());
      const std::size_t z = draw(rng);
      const Belief fast = update(m, b, a, z);
      const Eigen::VectorXd slow = naive_update(m, b, a, z);
      ASSERT_LE((fast - slow).cwiseAbs().maxCoeff(), 1e-13) << "seed " << seed << " step " << step;
      ASSERT_NEAR(fast.sum(), 1.0, 1e-12);
      b = fast;
    }
  }
}

// Shapes that reach every path: beliefs concentrated on a few of up to 45 states (blocks of
// eight without mass, a ragged tail), O columns from one state to every state (full columns are
// indexed directly), observations that are impossible.
TEST(BeliefFilter, FastPathsGiveThePlainLoopsBitsOnRandomModels) {
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    testing::RandomModelShape shape;
    shape.states = 3 + seed % 43;
    shape.successors_per_row = 1 + seed % 3;
    shape.actions_per_agent = {2, 1 + seed % 2};
    shape.observations_per_agent = {2, 2};
    shape.observations_per_row = 1 + seed % 4;  // 4: every column is full
    const Mpomdp m = testing::random_model(seed, shape);
    std::mt19937_64 rng(seed * 104729);
    Belief b = Belief::Zero(static_cast<Eigen::Index>(m.num_states()));
    b[static_cast<Eigen::Index>(rng() % m.num_states())] = 1.0;  // a point mass
    for (int step = 0; step < 40; ++step) {
      const std::size_t a = rng() % m.num_joint_actions();
      for (std::size_t z = 0; z < m.num_joint_observations(); ++z)
        expect_same_bits_as_plain(m, b, a, z,
                                  "seed " + std::to_string(seed) + " step " + std::to_string(step) +
                                      " z " + std::to_string(z));
      const Eigen::VectorXd pz = observation_likelihoods(m, predict(m, b, a), a);
      std::discrete_distribution<std::size_t> draw(pz.data(), pz.data() + pz.size());
      b = update(m, b, a, draw(rng));
    }
  }
}

TEST(BeliefFilter, FastPathsGiveThePlainLoopsBitsOnTheBenchmarkModels) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(data);
  for (const char* file : {"pomdp/sarsop/Hallway2.pomdp", "pomdp/sarsop/TagAvoid.pomdp",
                           "dpomdp/madp/Mars.dpomdp", "dpomdp/madp/fireFighting_2_4_3.dpomdp"}) {
    const Mpomdp m = load_model((data / file).string()).model;
    std::mt19937_64 rng(42);
    Belief b = m.start;
    for (int step = 0; step < 64; ++step) {
      const std::size_t a = rng() % m.num_joint_actions();
      const Eigen::VectorXd pz = observation_likelihoods(m, predict(m, b, a), a);
      std::discrete_distribution<std::size_t> draw(pz.data(), pz.data() + pz.size());
      const std::size_t z = draw(rng);
      expect_same_bits_as_plain(m, b, a, z, std::string(file) + " step " + std::to_string(step));
      b = update(m, b, a, z);
    }
  }
}

}  // namespace
}  // namespace beliefguard
