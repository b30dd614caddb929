// The in-memory transport and the receipt rules every transport applies: validation and the mission
// filter.
#include "beliefguard/transport/memory_transport.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <optional>
#include <random>
#include <thread>

namespace beliefguard::transport {
namespace {

BeliefMsg belief(std::uint32_t step) {
  BeliefMsg b;
  b.step = step;
  b.cells = 2;
  b.robots = 1;
  b.values = {1.0, 0.0, 0.5, 0.5, 0.25, 0.75};
  b.digest = belief_digest(b.values);
  return b;
}

TEST(MemoryTransport, DeliversToSubscribedEndpointsOnly) {
  auto bus = MemoryBus::create();
  auto a = bus->endpoint("a"), b = bus->endpoint("b"), c = bus->endpoint("c");
  b->subscribe(Topic::kBelief);
  c->subscribe(Topic::kCommand);
  a->publish(belief(3));
  const auto got = b->take<transport::BeliefMsg>();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].step, 3u);
  EXPECT_TRUE(b->take<transport::BeliefMsg>().empty());  // taken once
  EXPECT_TRUE(c->take<transport::BeliefMsg>().empty());
  EXPECT_EQ(b->counters(Topic::kBelief).accepted, 1u);
}

TEST(MemoryTransport, DropsAndCountsMalformedSamples) {
  auto bus = MemoryBus::create();
  auto a = bus->endpoint("a"), b = bus->endpoint("b");
  b->subscribe(Topic::kBelief);
  b->subscribe(Topic::kObservation);
  BeliefMsg wrong_digest = belief(1);
  wrong_digest.digest ^= 1;
  a->publish(wrong_digest);
  BeliefMsg nan = belief(1);
  nan.values[2] = std::nan("");
  nan.digest = belief_digest(nan.values);
  a->publish(nan);
  BeliefMsg short_values = belief(1);
  short_values.values.pop_back();
  short_values.digest = belief_digest(short_values.values);
  a->publish(short_values);
  ObservationMsg obs;
  obs.sample_cells = {3, 2};
  obs.sample_positive = {0, 1};
  a->publish(obs);  // cells not increasing
  obs.sample_cells = {2, 3};
  obs.sample_positive = {0, 2};
  a->publish(obs);  // reading not 0/1
  EXPECT_TRUE(b->take<transport::BeliefMsg>().empty());
  EXPECT_TRUE(b->take<transport::ObservationMsg>().empty());
  EXPECT_EQ(b->counters(Topic::kBelief).malformed, 3u);
  EXPECT_EQ(b->counters(Topic::kObservation).malformed, 2u);
}

// One valid sample of each of the six typed topics, of mission `mission`.
template <typename Publish>
void publish_every_typed_topic(std::uint64_t mission, Publish publish) {
  SensingMsg s;
  s.mission = mission;
  publish(s);
  ObservationMsg o;
  o.mission = mission;
  publish(o);
  BeliefMsg b = belief(1);
  b.mission = mission;
  publish(b);
  publish(ProposalMsg{.step = 1, .mission = mission, .joint_action = 2, .source = "test"});
  CommandMsg c;
  c.step = 1;
  c.mission = mission;
  c.local_actions = {0, 2};
  publish(c);
  publish(ActuationMsg{.step = 1, .mission = mission, .agent = 0, .action = 2});
}

constexpr std::array<Topic, 6> kTypedTopics = {Topic::kSensing, Topic::kObservation,
                                               Topic::kBelief,  Topic::kProposal,
                                               Topic::kCommand, Topic::kActuation};

TEST(MemoryTransport, DropsAndCountsOtherMissionsSamplesAsForeign) {
  auto bus = MemoryBus::create();
  auto a = bus->endpoint("a");
  auto ours = bus->endpoint("ours", 42);
  auto any = bus->endpoint("any");  // no mission: today's behaviour, every mission accepted
  for (Topic t : kTypedTopics) {
    ours->subscribe(t);
    any->subscribe(t);
  }
  ours->subscribe(Topic::kStatus);
  auto publish = [&](const auto& m) { a->publish(m); };
  publish_every_typed_topic(7, publish);
  publish_every_typed_topic(0, publish);  // a sender that does not fill the field is foreign too
  publish_every_typed_topic(42, publish);
  a->publish(StatusMsg{"status has no mission"});
  for (Topic t : kTypedTopics) {
    SCOPED_TRACE(topic_name(t));
    EXPECT_EQ(ours->counters(t).foreign, 2u);
    EXPECT_EQ(ours->counters(t).accepted, 1u);
    EXPECT_EQ(ours->counters(t).malformed, 0u);
    EXPECT_EQ(any->counters(t).accepted, 3u);
    EXPECT_EQ(any->counters(t).foreign, 0u);
  }
  const auto sensing = ours->take<transport::SensingMsg>();
  ASSERT_EQ(sensing.size(), 1u);
  EXPECT_EQ(sensing[0].mission, 42u);
  const auto commands = ours->take<transport::CommandMsg>();
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_EQ(commands[0].mission, 42u);
  EXPECT_EQ(ours->take<transport::ObservationMsg>().size(), 1u);
  EXPECT_EQ(ours->take<transport::BeliefMsg>().size(), 1u);
  EXPECT_EQ(ours->take<transport::ProposalMsg>().size(), 1u);
  EXPECT_EQ(ours->take<transport::ActuationMsg>().size(), 1u);
  EXPECT_EQ(ours->take<transport::StatusMsg>().size(), 1u);
  EXPECT_EQ(any->take<transport::SensingMsg>().size(), 3u);
  EXPECT_EQ(any->take<transport::CommandMsg>().size(), 3u);
}

TEST(MemoryTransport, AMalformedSampleOfAnotherMissionCountsAsMalformed) {
  auto bus = MemoryBus::create();
  auto a = bus->endpoint("a"), b = bus->endpoint("b", 42);
  b->subscribe(Topic::kBelief);
  BeliefMsg m = belief(1);
  m.mission = 7;
  m.digest ^= 1;
  a->publish(m);
  EXPECT_EQ(b->counters(Topic::kBelief).malformed, 1u);
  EXPECT_EQ(b->counters(Topic::kBelief).foreign, 0u);
  EXPECT_EQ(receipt(m, std::optional<std::uint64_t>{}), Receipt::kMalformed);
  m.digest ^= 1;
  EXPECT_EQ(receipt(m, std::optional<std::uint64_t>{42}), Receipt::kForeign);
  EXPECT_EQ(receipt(m, std::optional<std::uint64_t>{7}), Receipt::kAccepted);
  EXPECT_EQ(receipt(m, std::optional<std::uint64_t>{}), Receipt::kAccepted);
}

TEST(Transport, ValidateChecksTheObservationKind) {
  ObservationMsg flat;
  flat.kind = ObservationKind::kFlat;
  flat.observation = 3;
  EXPECT_EQ(validate(flat), "");
  ObservationMsg grid;  // the C++ default: the grid case study
  grid.position_reading = 5;
  grid.sample_cells = {2};
  grid.sample_positive = {1};
  EXPECT_EQ(validate(grid), "");

  ObservationMsg m = flat;
  m.kind = static_cast<ObservationKind>(2);
  EXPECT_EQ(validate(m), "kind 2 is neither flat (0) nor grid (1)");
  m = flat;
  m.position_reading = 5;
  EXPECT_NE(validate(m), "") << "a flat observation with a position reading";
  m = flat;
  m.sample_cells = {2};
  m.sample_positive = {1};
  EXPECT_NE(validate(m), "") << "a flat observation with sample readings";
  m = flat;
  m.habitability_cells = {2};
  m.habitability_positive = {0};
  EXPECT_NE(validate(m), "") << "a flat observation with habitability readings";
  m = grid;
  m.observation = 1;
  EXPECT_EQ(validate(m), "kind grid (1) with observation 1 (must be 0)");

  // Sensing has the same layout and the same rules.
  SensingMsg s;
  s.kind = ObservationKind::kFlat;
  s.observation = 9;
  EXPECT_EQ(validate(s), "");
  s.position_reading = 1;
  EXPECT_NE(validate(s), "");
  s = SensingMsg{};
  s.observation = 9;
  EXPECT_NE(validate(s), "");
  s = SensingMsg{};
  s.kind = static_cast<ObservationKind>(255);
  EXPECT_EQ(validate(s), "kind 255 is neither flat (0) nor grid (1)");
}

TEST(Transport, ValidateBoundsLocalActionsAndLeavesActionsToTheModel) {
  CommandMsg c;
  c.local_actions.assign(16, 4);
  EXPECT_EQ(validate(c), "");
  c.local_actions.push_back(0);
  EXPECT_EQ(validate(c), "17 local actions, at most 16");
  ActuationMsg a;
  a.action = 1000;  // the receiver checks it against its model
  EXPECT_EQ(validate(a), "");
  a.agent = 16;
  EXPECT_NE(validate(a), "");
}

TEST(MemoryTransport, WaitWakesOnArrivalAndTimesOut) {
  auto bus = MemoryBus::create();
  auto a = bus->endpoint("a"), b = bus->endpoint("b");
  b->subscribe(Topic::kStatus);
  EXPECT_FALSE(b->wait(std::chrono::milliseconds(10)));
  std::thread writer([&] { a->publish(StatusMsg{"agent-uav alive"}); });
  EXPECT_TRUE(b->wait(std::chrono::milliseconds(2000)));
  writer.join();
  EXPECT_EQ(b->take<transport::StatusMsg>().at(0).data, "agent-uav alive");
}

TEST(Transport, RosNamesAndDigest) {
  EXPECT_STREQ(topic_name(Topic::kObservation), "rt/beliefguard/observation");
  EXPECT_STREQ(type_name(Topic::kCommand), "beliefguard::msg::dds_::Command_");
  EXPECT_STREQ(type_name(Topic::kStatus), "std_msgs::msg::dds_::String_");
  EXPECT_NE(belief_digest({0.0}), belief_digest({-0.0}));  // bit-level: replicas must agree exactly
}

// The digest as transport.hpp specifies it, written out naively: a ROS 2 node checking digests
// implements exactly this.
std::uint64_t reference_digest(const std::vector<double>& values) {
  const std::uint64_t m = 0x9E3779B97F4A7C15ULL;
  std::uint64_t lane[4] = {0x243F6A8885A308D3ULL, 0x13198A2E03707344ULL, 0xA4093822299F31D0ULL,
                           0x082EFA98EC4E6C89ULL};
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::uint64_t w = 0;
    std::memcpy(&w, &values[i], sizeof w);
    lane[i % 4] = (lane[i % 4] ^ w) * m;
  }
  std::uint64_t z = values.size();
  for (int k = 0; k < 4; ++k) z = (z ^ (lane[k] >> 29) ^ lane[k]) * m;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

TEST(Transport, DigestIsTheSpecifiedFunctionAndSeesOrderAndLength) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> p(0.0, 1.0);
  for (std::size_t n = 0; n < 11; ++n) {
    std::vector<double> v(n);
    for (double& x : v) x = p(rng);
    EXPECT_EQ(belief_digest(v), reference_digest(v)) << n << " values";
  }
  EXPECT_NE(belief_digest({0.25, 0.75}), belief_digest({0.75, 0.25}));
  EXPECT_NE(belief_digest({}), belief_digest({0.0}));
  EXPECT_NE(belief_digest({0.5}), belief_digest({0.5, 0.0}));
}

}  // namespace
}  // namespace beliefguard::transport
