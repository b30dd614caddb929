// BeliefSafetyCount: each belief judged once, b^0 starts the audit, nothing after the mission's
// end counts, and a resumed count continues the logged one.
#include "belief_safety_count.hpp"

#include <gtest/gtest.h>

namespace beliefguard::services {
namespace {

TEST(BeliefSafetyCount, CountsViolationsOfConstraintsThatHeldAtTheStart) {
  BeliefSafetyCount c;
  EXPECT_EQ(c.through(), std::nullopt);
  c.judge(0, {0.1, -0.2}, std::nullopt);
  c.judge(1, {-0.1, -0.3}, std::nullopt);  // the first held at b^0 and fails: one
  c.judge(2, {0.2, -0.4}, std::nullopt);   // the second never held: none
  EXPECT_EQ(c.violations(), 1u);
  EXPECT_FALSE(c.needs(2));
  EXPECT_TRUE(c.needs(3));
  EXPECT_EQ(c.through(), std::optional<std::uint32_t>(2));
}

TEST(BeliefSafetyCount, BeliefsAfterTheEndAreNotJudged) {
  BeliefSafetyCount c;
  c.judge(0, {0.1}, 2);
  c.judge(3, {-1.0}, 2);
  EXPECT_EQ(c.violations(), 0u);
  c.judge(2, {-1.0}, 2);
  EXPECT_EQ(c.violations(), 1u);
}

TEST(BeliefSafetyCount, AResumedCountContinuesTheLoggedOne) {
  BeliefSafetyCount c;
  c.resume(9, {0.1}, 2);
  EXPECT_EQ(c.violations(), 2u);
  EXPECT_TRUE(c.judged(9));
  EXPECT_FALSE(c.needs(5));
  EXPECT_TRUE(c.needs(10));
  c.judge(10, {-0.5}, std::nullopt);
  EXPECT_EQ(c.violations(), 3u);
  EXPECT_EQ(c.through(), std::optional<std::uint32_t>(10));
}

TEST(BeliefSafetyCount, AResumeWithoutTheStartJudgesNoMore) {
  BeliefSafetyCount c;
  c.resume(4, {}, 1);  // step 0 was a fallback: h(b^0) is unknown
  c.judge(5, {-0.5}, std::nullopt);
  EXPECT_EQ(c.violations(), 1u);
}

TEST(BeliefSafetyCount, ForgottenStepsStayCovered) {
  BeliefSafetyCount c;
  c.judge(0, {0.1}, std::nullopt);
  c.judge(1, {0.1}, std::nullopt);
  c.forget_before(5);
  EXPECT_FALSE(c.needs(1));
  EXPECT_FALSE(c.needs(4));
  EXPECT_EQ(c.through(), std::optional<std::uint32_t>(4));
}

}  // namespace
}  // namespace beliefguard::services
