// The builder's semantics shared by both parsers: wildcards, last write wins, row checks that
// name the earliest bad line, the R(q,a) reduction, joint-action lookup.
#include "beliefguard/model/model_builder.hpp"

#include <gtest/gtest.h>

#include <random>

namespace beliefguard {
namespace {

constexpr std::size_t kAny = ModelBuilder::kAny;

ModelBuilder two_state_builder() {
  return ModelBuilder("m.pomdp", {AgentSpec{"robot", {"stay", "go"}, {"dark", "light"}}},
                      {"s0", "s1"});
}

TEST(ModelBuilder, LaterEntriesOverwriteEarlierOnes) {
  ModelBuilder b = two_state_builder();
  b.set_transition(kAny, kAny, kAny, 0.5, {1, 1});
  b.set_transition(1, 0, 0, 0.0, {2, 1});
  b.set_transition(1, 0, 1, 1.0, {3, 1});
  b.set_observation(kAny, kAny, 0, 1.0, {4, 1});
  b.set_observation(kAny, kAny, 1, 0.0, {4, 1});
  const Mpomdp m = std::move(b).build();
  EXPECT_DOUBLE_EQ(m.transitions[0].coeff(0, 0), 0.5);
  EXPECT_DOUBLE_EQ(m.transitions[1].coeff(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(m.transitions[1].coeff(0, 1), 1.0);
  EXPECT_EQ(m.transitions[1].nonZeros(), 3);  // the explicit zero is not stored
  EXPECT_DOUBLE_EQ(m.observations[1].coeff(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(m.start[0], 0.5);  // default start: uniform
}

TEST(ModelBuilder, BadRowNamesTheEarliestLineThatWroteABadRow) {
  ModelBuilder b = two_state_builder();
  b.set_transition(kAny, kAny, kAny, 0.5, {1, 1});
  b.set_observation(kAny, kAny, kAny, 0.5, {2, 1});
  b.set_observation(1, 1, 0, 0.6, {9, 3});  // row (go, s1) now sums to 1.1
  b.set_observation(0, 0, 0, 0.7, {7, 3});  // row (stay, s0) sums to 1.2, earlier line
  try {
    (void)std::move(b).build();
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostic().where.line, 7);
    EXPECT_NE(std::string(e.what()).find("m.pomdp:7:3: error: O row for action 'stay'"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("sums to 1.2"), std::string::npos) << e.what();
  }
}

TEST(ModelBuilder, MissingRowIsAnError) {
  ModelBuilder b = two_state_builder();
  b.set_end_location({40, 1});
  b.set_transition(0, kAny, kAny, 0.5, {1, 1});  // action "go" never given
  b.set_observation(kAny, kAny, kAny, 0.5, {2, 1});
  try {
    (void)std::move(b).build();
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostic().where.line, 40);
    EXPECT_NE(std::string(e.what()).find("never given"), std::string::npos) << e.what();
  }
}

TEST(ModelBuilder, RejectsOutOfRangeIndicesAndProbabilities) {
  ModelBuilder b = two_state_builder();
  EXPECT_THROW(b.set_transition(2, 0, 0, 0.5, {3, 4}), InputError);
  EXPECT_THROW(b.set_transition(0, 0, 5, 0.5, {3, 4}), InputError);
  EXPECT_THROW(b.set_observation(0, 0, 2, 0.5, {3, 4}), InputError);
  EXPECT_THROW(b.set_transition(0, 0, 0, -0.1, {3, 4}), InputError);
  EXPECT_THROW(b.set_transition(0, 0, 0, 1.5, {3, 4}), InputError);
  EXPECT_THROW(b.set_reward(0, 0, kAny, kAny, std::numeric_limits<double>::infinity(), {3, 4}),
               InputError);
}

TEST(ModelBuilder, RewardIsReducedOverSuccessorsAndObservations) {
  ModelBuilder b = two_state_builder();
  b.set_transition(kAny, kAny, kAny, 0.5, {1, 1});
  b.set_observation(kAny, 0, 0, 0.25, {2, 1});
  b.set_observation(kAny, 0, 1, 0.75, {2, 1});
  b.set_observation(kAny, 1, 0, 1.0, {2, 1});
  b.set_observation(kAny, 1, 1, 0.0, {2, 1});
  b.set_reward(kAny, kAny, kAny, kAny, 1.0, {3, 1});
  b.set_reward(1, 0, 0, 1, 10.0, {4, 1});  // only (go, s0 → s0, light)
  b.set_reward(1, 1, 1, kAny, -4.0, {5, 1});
  const Mpomdp m = std::move(b).build();
  EXPECT_DOUBLE_EQ(m.reward(0, 0), 1.0);
  // (go, s0): s0 w.p. .5 × (dark .25·1 + light .75·10) + s1 w.p. .5 × 1
  EXPECT_DOUBLE_EQ(m.reward(0, 1), 0.5 * (0.25 * 1.0 + 0.75 * 10.0) + 0.5 * 1.0);
  // (go, s1): s0 → 1, s1 → −4
  EXPECT_DOUBLE_EQ(m.reward(1, 1), 0.5 * 1.0 + 0.5 * -4.0);
}

TEST(ModelBuilder, RewardReductionKeepsRowMassOfInexactRows) {
  ModelBuilder b = two_state_builder();
  b.set_transition(kAny, kAny, 0, 0.4999995, {1, 1});
  b.set_transition(kAny, kAny, 1, 0.5, {1, 1});
  b.set_observation(kAny, kAny, 0, 1.0, {2, 1});
  b.set_reward(kAny, kAny, kAny, kAny, 2.0, {3, 1});
  const Mpomdp m = std::move(b).build();
  EXPECT_DOUBLE_EQ(m.reward(0, 0), 2.0 * 0.9999995);  // as pomdp-solve: not the written 2.0
}

TEST(ModelBuilder, LongRuleListsUseTheIndexedLookup) {
  // More than 16 rules on one (a, q) row exercises the hashed path; it must agree with last-wins.
  ModelBuilder b("m.dpomdp", {AgentSpec{"0", {"x"}, {"o0", "o1", "o2", "o3"}}},
                 {"a", "b", "c", "d", "e"});
  b.set_transition(kAny, kAny, kAny, 0.2, {});
  b.set_observation(kAny, kAny, kAny, 0.25, {});
  double expected = 0.0;
  std::vector<std::vector<double>> value(5, std::vector<double>(4, 0.0));
  for (int round = 0; round < 3; ++round)
    for (std::size_t q2 = 0; q2 < 5; ++q2)
      for (std::size_t z = 0; z < 4; ++z) {
        const double v = static_cast<double>(round * 100 + static_cast<int>(q2 * 4 + z));
        b.set_reward(0, 0, q2, z, v, {});
        value[q2][z] = v;
      }
  b.set_reward(0, 0, 2, kAny, -7.0, {});  // later partial wildcard wins over the exact ones
  for (std::size_t z = 0; z < 4; ++z) value[2][z] = -7.0;
  for (std::size_t q2 = 0; q2 < 5; ++q2)
    for (std::size_t z = 0; z < 4; ++z) expected += 0.2 * 0.25 * value[q2][z];
  const Mpomdp m = std::move(b).build();
  EXPECT_NEAR(m.reward(0, 0), expected, 1e-12);
  EXPECT_DOUBLE_EQ(m.reward(1, 0), 0.0);  // no rule: 0
}

TEST(ModelBuilder, RewardReductionMatchesNaiveLastMatchOnRandomWildcardRules) {
  // Random rules with every mix of wildcards, grouped by row, action, state or neither; the
  // reduction must equal "scan every rule, newest first" evaluated cell by cell.
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    std::mt19937_64 rng(seed);
    const std::size_t na = 3, nq = 4, nz = 3;
    ModelBuilder b("r", {AgentSpec{"0", {"a0", "a1", "a2"}, {"z0", "z1", "z2"}}},
                   {"s0", "s1", "s2", "s3"});
    b.set_transition(kAny, kAny, kAny, 0.25, {});
    b.set_observation(kAny, kAny, kAny, 1.0 / 3.0, {});
    struct Rule {
      std::size_t a, q, q2, z;
      double v;
    };
    std::vector<Rule> rules;
    const std::size_t count = 5 + rng() % 60;  // crosses the scan/index threshold of a group
    for (std::size_t i = 0; i < count; ++i) {
      auto pick = [&](std::size_t n) {
        return rng() % 3 == 0 ? kAny : static_cast<std::size_t>(rng() % n);
      };
      const Rule r{pick(na), pick(nq), pick(nq), pick(nz),
                   static_cast<double>(rng() % 1000) - 500.0};
      rules.push_back(r);
      b.set_reward(r.a, r.q, r.q2, r.z, r.v, {});
    }
    const Mpomdp m = std::move(b).build();
    for (std::size_t a = 0; a < na; ++a)
      for (std::size_t q = 0; q < nq; ++q) {
        double expected = 0.0;
        for (std::size_t q2 = 0; q2 < nq; ++q2)
          for (std::size_t z = 0; z < nz; ++z) {
            double v = 0.0;
            for (std::size_t k = rules.size(); k-- > 0;) {
              const Rule& r = rules[k];
              auto hit = [](std::size_t pattern, std::size_t x) {
                return pattern == kAny || pattern == x;
              };
              if (hit(r.a, a) && hit(r.q, q) && hit(r.q2, q2) && hit(r.z, z)) {
                v = r.v;
                break;
              }
            }
            expected += 0.25 * (1.0 / 3.0) * v;
          }
        ASSERT_NEAR(m.reward(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(a)), expected,
                    1e-9)
            << "seed " << seed << " a " << a << " q " << q;
      }
  }
}

TEST(ModelBuilder, StartMustBeADistribution) {
  ModelBuilder b = two_state_builder();
  b.set_transition(kAny, kAny, kAny, 0.5, {});
  b.set_observation(kAny, kAny, kAny, 0.5, {});
  Eigen::VectorXd start(2);
  start << 0.3, 0.3;
  b.set_start(start, {12, 8});
  try {
    (void)std::move(b).build();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostic().where.line, 12);
    EXPECT_NE(std::string(e.what()).find("start distribution sums to 0.6"), std::string::npos)
        << e.what();
  }
  ModelBuilder c = two_state_builder();
  EXPECT_THROW(c.set_start(Eigen::VectorXd::Ones(3), {1, 1}), InputError);
}

TEST(ModelBuilder, WildcardExpansionIsBounded) {
  std::vector<std::string> states(100000);
  for (std::size_t i = 0; i < states.size(); ++i) states[i] = std::to_string(i);
  ModelBuilder b("big.pomdp", {AgentSpec{"0", {"a"}, {"o"}}}, states);
  try {
    b.set_transition(kAny, kAny, kAny, 0.0, {5, 1});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("big.pomdp:5:1: error: model too large"),
              std::string::npos)
        << e.what();
  }
}

TEST(Mpomdp, FindsJointActionsByNamesIndicesOrJointIndex) {
  ModelBuilder b(
      "m.dpomdp",
      {AgentSpec{"uav", {"stay", "go"}, {"o"}}, AgentSpec{"ugv", {"l", "m", "r"}, {"o"}}}, {"s"});
  b.set_transition(kAny, kAny, kAny, 1.0, {});
  b.set_observation(kAny, kAny, kAny, 1.0, {});
  const Mpomdp m = std::move(b).build();
  std::string why;
  EXPECT_EQ(m.find_joint_action("go,m", &why), 4u);
  EXPECT_EQ(m.find_joint_action("1,1", &why), 4u);
  EXPECT_EQ(m.find_joint_action("go,2", &why), 5u);
  EXPECT_EQ(m.find_joint_action("3", &why), 3u);
  EXPECT_EQ(m.joint_action_name(5), "go,r");
  EXPECT_FALSE(m.find_joint_action("6", &why));
  EXPECT_NE(why.find("out of range"), std::string::npos) << why;
  EXPECT_FALSE(m.find_joint_action("go", &why));
  EXPECT_FALSE(m.find_joint_action("go,x", &why));
  EXPECT_NE(why.find("unknown action 'x' for agent 1"), std::string::npos) << why;
  EXPECT_FALSE(m.find_joint_action("go,m,l", &why));
  EXPECT_FALSE(m.find_joint_action("go,", &why));
  EXPECT_FALSE(m.find_joint_action("", &why));
}

}  // namespace
}  // namespace beliefguard
