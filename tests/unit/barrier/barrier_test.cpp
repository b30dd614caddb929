// Tests for barrier atoms, Boolean composition (Proposition 1) and the class-K function:
// hand-computed beliefs, compose() against evaluate(), and the invalid inputs that must throw.
#include "beliefguard/barrier/barrier.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace beliefguard {
namespace {

Eigen::VectorXd belief(std::initializer_list<double> values) {
  Eigen::VectorXd b(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (const double v : values) b(i++) = v;
  return b;
}

TEST(BarrierAtom, AtLeastAndAtMostAreLinearInTheMass) {
  const Eigen::VectorXd b = belief({0.1, 0.2, 0.3, 0.4});
  EXPECT_DOUBLE_EQ(Barrier::at_least({1, 3}, 0.5).evaluate(b), (0.2 + 0.4) - 0.5);
  EXPECT_DOUBLE_EQ(Barrier::at_most({1, 3}, 0.5).evaluate(b), 0.5 - (0.2 + 0.4));
  EXPECT_DOUBLE_EQ(Barrier::at_least({0}, 0.0).evaluate(b), 0.1);
  EXPECT_DOUBLE_EQ(Barrier::at_most({0, 1, 2, 3}, 1.0).evaluate(b), 0.0);
}

TEST(BarrierAtom, StatesAreSortedAndDeduplicated) {
  const Barrier h = Barrier::at_least({3, 1, 3, 1}, 0.25);
  ASSERT_EQ(h.atoms().size(), 1u);
  EXPECT_EQ(h.atoms()[0].states, (std::vector<std::size_t>{1, 3}));
  // A repeated state must not be counted twice.
  EXPECT_DOUBLE_EQ(h.evaluate(belief({0.1, 0.2, 0.3, 0.4})), 0.6 - 0.25);
  EXPECT_EQ(h.min_states(), 4u);
}

TEST(BarrierComposition, AllIsMinAnyIsMaxNotIsNegation) {
  const Eigen::VectorXd b = belief({0.1, 0.2, 0.3, 0.4});
  const Barrier x = Barrier::at_least({0}, 0.2);     // -0.1
  const Barrier y = Barrier::at_most({3}, 0.5);      // +0.1
  const Barrier z = Barrier::at_least({1, 2}, 0.3);  // +0.2
  EXPECT_DOUBLE_EQ(Barrier::all({x, y, z}).evaluate(b), -0.1);
  EXPECT_DOUBLE_EQ(Barrier::any({x, y, z}).evaluate(b), 0.2);
  EXPECT_DOUBLE_EQ(Barrier::negate(x).evaluate(b), 0.1);
  EXPECT_DOUBLE_EQ(Barrier::negate(Barrier::negate(x)).evaluate(b), -0.1);
  // not(all(x, y)) = −min(x, y) = max(−x, −y) (De Morgan).
  EXPECT_DOUBLE_EQ(Barrier::negate(Barrier::all({x, y})).evaluate(b), 0.1);
  EXPECT_DOUBLE_EQ(Barrier::any({Barrier::negate(x), Barrier::negate(y)}).evaluate(b), 0.1);
  // The design's example shape: all(at_least, any(at_most, not(at_least))).
  const Barrier nested =
      Barrier::all({Barrier::at_least({0}, 0.05),                                    // +0.05
                    Barrier::any({Barrier::at_most({2, 3}, 0.1),                     // -0.6
                                  Barrier::negate(Barrier::at_least({1}, 0.5))})});  // +0.3
  EXPECT_DOUBLE_EQ(nested.evaluate(b), 0.05);
  const Barrier nested2 =
      Barrier::all({Barrier::at_least({0}, 0.05),
                    Barrier::any({Barrier::at_most({2, 3}, 0.1),
                                  Barrier::negate(Barrier::at_least({1}, 0.1))})});  // -0.1
  EXPECT_DOUBLE_EQ(nested2.evaluate(b), -0.1);
}

TEST(BarrierComposition, AtomsAreDistinctInDepthFirstOrder) {
  const Barrier a = Barrier::at_least({0}, 0.2);
  const Barrier b = Barrier::at_most({1}, 0.3);
  const Barrier h = Barrier::any({Barrier::all({b, a}), Barrier::negate(a), b});
  ASSERT_EQ(h.atoms().size(), 2u);
  EXPECT_EQ(h.atoms()[0].kind, BarrierAtom::Kind::kAtMost);
  EXPECT_EQ(h.atoms()[0].states, std::vector<std::size_t>{1});
  EXPECT_EQ(h.atoms()[1].kind, BarrierAtom::Kind::kAtLeast);
  // Same set and p but other kind is another atom.
  const Barrier k = Barrier::all({Barrier::at_least({0}, 0.2), Barrier::at_most({0}, 0.2)});
  EXPECT_EQ(k.atoms().size(), 2u);
}

TEST(BarrierComposition, ComposeFromMassesEqualsEvaluate) {
  const Barrier h = Barrier::all(
      {Barrier::at_least({0, 2}, 0.2),
       Barrier::any({Barrier::at_most({3, 4}, 0.1), Barrier::negate(Barrier::at_least({1}, 0.5)),
                     Barrier::all({Barrier::at_least({0, 2}, 0.2), Barrier::at_most({5}, 0.7)})})});
  ASSERT_EQ(h.atoms().size(), 4u);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd b(6);
    for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = u(rng);
    b /= b.sum();
    std::vector<double> masses;
    for (const BarrierAtom& atom : h.atoms()) {
      double m = 0.0;
      for (const std::size_t q : atom.states) m += b(static_cast<Eigen::Index>(q));
      masses.push_back(m);
    }
    EXPECT_DOUBLE_EQ(h.compose(masses), h.evaluate(b));
  }
}

TEST(BarrierComposition, ComposeUsesTheGivenMassesNotABelief) {
  // A model may compute masses its own way (e.g. a factored belief): compose trusts them.
  const Barrier h =
      Barrier::any({Barrier::at_least({0}, 0.9), Barrier::negate(Barrier::at_most({1}, 0.4))});
  const std::vector<double> masses{0.5, 0.7};
  EXPECT_DOUBLE_EQ(h.compose(masses), std::max(0.5 - 0.9, -(0.4 - 0.7)));
}

TEST(BarrierComposition, ToStringShowsTheTree) {
  const Barrier h =
      Barrier::all({Barrier::at_least({0}, 0.2), Barrier::negate(Barrier::at_most({4, 3}, 0.1))});
  EXPECT_EQ(h.to_string(), "all(at_least({0}, 0.2), not(at_most({3,4}, 0.1)))");
  EXPECT_EQ(Barrier::any({Barrier::at_least({}, 1)}).to_string(), "any(at_least({}, 1))");
}

TEST(BarrierValidation, RejectsBadProbabilitiesAndEmptyCompositions) {
  EXPECT_THROW(Barrier::at_least({0}, -0.01), std::invalid_argument);
  EXPECT_THROW(Barrier::at_most({0}, 1.01), std::invalid_argument);
  EXPECT_THROW(Barrier::at_most({0}, std::nan("")), std::invalid_argument);
  EXPECT_NO_THROW(Barrier::at_most({0}, 0.0));
  EXPECT_NO_THROW(Barrier::at_most({0}, 1.0));
  EXPECT_THROW(Barrier::all({}), std::invalid_argument);
  EXPECT_THROW(Barrier::any({}), std::invalid_argument);
}

TEST(BarrierValidation, ShortBeliefThrows) {
  const Barrier h = Barrier::all({Barrier::at_least({0}, 0.2), Barrier::at_most({7}, 0.1)});
  EXPECT_EQ(h.min_states(), 8u);
  EXPECT_THROW(h.evaluate(Eigen::VectorXd::Constant(7, 1.0 / 7)), std::invalid_argument);
  EXPECT_NO_THROW(h.evaluate(Eigen::VectorXd::Constant(8, 0.125)));
}

TEST(BarrierValidation, ManyAtomsStillEvaluate) {
  // More atoms than the evaluator's inline buffer.
  std::vector<Barrier> parts;
  for (std::size_t i = 0; i < 40; ++i)
    parts.push_back(Barrier::at_least({i}, 0.001 * static_cast<double>(i)));
  const Barrier h = Barrier::all(parts);
  const Eigen::VectorXd b = Eigen::VectorXd::Constant(40, 1.0 / 40);
  EXPECT_NEAR(h.evaluate(b), 1.0 / 40 - 0.039, 1e-15);
}

TEST(ClassK, LinearAlphaValidatesAndScales) {
  EXPECT_THROW(LinearClassK(0.0), std::invalid_argument);
  EXPECT_THROW(LinearClassK(1.0), std::invalid_argument);
  EXPECT_THROW(LinearClassK(-0.3), std::invalid_argument);
  EXPECT_THROW(LinearClassK(std::nan("")), std::invalid_argument);
  const LinearClassK alpha(0.3);
  EXPECT_DOUBLE_EQ(alpha(2.0), 0.6);
  EXPECT_DOUBLE_EQ(alpha.alpha0(), 0.3);
}

TEST(ClassK, MarginIsEquationTen) {
  const LinearClassK alpha(0.5);
  // h(b) = 0.2: a drop to 0.1 is exactly the limit (margin 0), below it is not admissible.
  EXPECT_DOUBLE_EQ(barrier_margin(0.2, 0.1, alpha), 0.0);
  EXPECT_TRUE(is_admissible(0.2, 0.1, alpha));
  EXPECT_FALSE(is_admissible(0.2, 0.0999, alpha));
  // Outside the safe set (h < 0) the step must recover: h_next ≥ (1 − α0) h.
  EXPECT_TRUE(is_admissible(-0.2, -0.1, alpha));
  EXPECT_FALSE(is_admissible(-0.2, -0.11, alpha));
}

}  // namespace
}  // namespace beliefguard
