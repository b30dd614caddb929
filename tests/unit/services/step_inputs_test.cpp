// StepInputs: the first input of each kind stands, repeats are no news, decided steps take no more
// inputs and are remembered only by their proposal and the digest they used.
#include "step_inputs.hpp"

#include <gtest/gtest.h>

namespace beliefguard::services {
namespace {

transport::ProposalMsg proposal(std::uint32_t step, std::uint32_t joint, std::string source) {
  transport::ProposalMsg p;
  p.step = step;
  p.joint_action = joint;
  p.source = std::move(source);
  return p;
}

transport::BeliefMsg belief(std::uint32_t step, std::uint32_t replica, std::uint64_t digest) {
  transport::BeliefMsg m;
  m.step = step;
  m.replica = replica;
  m.digest = digest;
  return m;
}

TEST(StepInputs, AStepOpensOnceAndNotWhenDecided) {
  StepInputs in;
  const Clock::time_point t0{};
  EXPECT_TRUE(in.open(3, 3, t0));
  EXPECT_FALSE(in.open(3, 3, t0 + std::chrono::seconds(1)));  // the first opening stands
  EXPECT_EQ(in.find(3)->opened, t0);
  EXPECT_FALSE(in.open(2, 3, t0));  // decided
  EXPECT_EQ(in.find(2), nullptr);
}

TEST(StepInputs, TheFirstBeliefStandsAndTheFirstDigestIsNews) {
  StepInputs in;
  EXPECT_TRUE(in.add_digest(0, 1, 0xaa, 0));
  EXPECT_FALSE(in.add_digest(0, 2, 0xbb, 0));
  in.add_belief(belief(0, 2, 0xbb), 0);
  in.add_belief(belief(0, 1, 0xaa), 0);
  EXPECT_EQ(in.find(0)->belief->replica, 2u);
  EXPECT_EQ(in.find(0)->digests, (std::map<std::uint32_t, std::uint64_t>{{1, 0xaa}, {2, 0xbb}}));
  EXPECT_FALSE(in.add_digest(0, 3, 0xcc, 1));  // step 0 decided meanwhile
}

TEST(StepInputs, ProposalsAreTakenOnceAndTheRestDropped) {
  StepInputs in;
  EXPECT_EQ(in.add_proposal(proposal(1, 4, "planner"), 1, 25), ProposalFate::kTaken);
  EXPECT_EQ(in.add_proposal(proposal(1, 4, "planner"), 1, 25), ProposalFate::kRepeat);
  EXPECT_EQ(in.add_proposal(proposal(1, 4, "other"), 1, 25), ProposalFate::kSecond);
  EXPECT_EQ(in.add_proposal(proposal(1, 5, "other"), 1, 25), ProposalFate::kConflicting);
  EXPECT_EQ(in.add_proposal(proposal(2, 25, "planner"), 1, 25), ProposalFate::kOutOfRange);
  EXPECT_EQ(in.add_proposal(proposal(0, 3, "planner"), 1, 25), ProposalFate::kDecided);
  EXPECT_EQ(in.find(1)->proposal->joint_action, 4u);
  EXPECT_FALSE(is_dropped(ProposalFate::kTaken));
  EXPECT_FALSE(is_dropped(ProposalFate::kRepeat));
  EXPECT_TRUE(is_dropped(ProposalFate::kSecond));
  EXPECT_TRUE(is_dropped(ProposalFate::kConflicting));
}

TEST(StepInputs, ADecidedStepKeepsItsProposalAndDigestUntilForgotten) {
  StepInputs in;
  ASSERT_EQ(in.add_proposal(proposal(0, 4, "planner"), 0, 25), ProposalFate::kTaken);
  in.add_belief(belief(1, 0, 0x11), 0);  // an early belief of the next step
  in.close(0, 4, 0xabc);
  EXPECT_EQ(in.find(0), nullptr);
  EXPECT_NE(in.find(1), nullptr);
  EXPECT_EQ(in.used_digest(0), std::optional<std::uint64_t>(0xabc));
  // The planner re-sends until it sees the command: no news, not a late proposal.
  EXPECT_EQ(in.add_proposal(proposal(0, 4, "planner"), 1, 25), ProposalFate::kRepeat);
  EXPECT_EQ(in.add_proposal(proposal(0, 6, "planner"), 1, 25), ProposalFate::kDecided);
  in.forget_before(1);
  EXPECT_EQ(in.used_digest(0), std::nullopt);
  EXPECT_EQ(in.add_proposal(proposal(0, 4, "planner"), 1, 25), ProposalFate::kDecided);
}

TEST(StepInputs, ObservationsFillOneSlotPerAgent) {
  StepInputs in;
  in.add_observation(2, 1, std::uint32_t{7}, 2, 0);
  EXPECT_FALSE(in.find(2)->has_observations(2));
  in.add_observation(2, 1, std::uint32_t{8}, 2, 0);  // the first stands
  in.add_observation(2, 0, std::uint32_t{5}, 2, 0);
  EXPECT_TRUE(in.find(2)->has_observations(2));
  EXPECT_EQ(std::get<std::uint32_t>(*in.find(2)->observations[1]), 7u);
  in.add_observation(1, 0, std::uint32_t{5}, 2, 2);  // decided
  EXPECT_EQ(in.find(1), nullptr);
}

}  // namespace
}  // namespace beliefguard::services
