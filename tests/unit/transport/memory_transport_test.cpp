// The in-memory transport and the receipt validation every transport applies.
#include "beliefguard/transport/memory_transport.hpp"

#include <gtest/gtest.h>

#include <cmath>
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
  const auto got = b->take_beliefs();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].step, 3u);
  EXPECT_TRUE(b->take_beliefs().empty());  // taken once
  EXPECT_TRUE(c->take_beliefs().empty());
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
  EXPECT_TRUE(b->take_beliefs().empty());
  EXPECT_TRUE(b->take_observations().empty());
  EXPECT_EQ(b->counters(Topic::kBelief).malformed, 3u);
  EXPECT_EQ(b->counters(Topic::kObservation).malformed, 2u);
}

TEST(MemoryTransport, WaitWakesOnArrivalAndTimesOut) {
  auto bus = MemoryBus::create();
  auto a = bus->endpoint("a"), b = bus->endpoint("b");
  b->subscribe(Topic::kStatus);
  EXPECT_FALSE(b->wait(std::chrono::milliseconds(10)));
  std::thread writer([&] { a->publish(StatusMsg{"agent-uav alive"}); });
  EXPECT_TRUE(b->wait(std::chrono::milliseconds(2000)));
  writer.join();
  EXPECT_EQ(b->take_status().at(0).data, "agent-uav alive");
}

TEST(Transport, RosNamesAndDigest) {
  EXPECT_STREQ(topic_name(Topic::kObservation), "rt/beliefguard/observation");
  EXPECT_STREQ(type_name(Topic::kCommand), "beliefguard::msg::dds_::Command_");
  EXPECT_STREQ(type_name(Topic::kStatus), "std_msgs::msg::dds_::String_");
  EXPECT_EQ(belief_digest({}), 14695981039346656037ULL);
  EXPECT_NE(belief_digest({0.0}), belief_digest({-0.0}));  // bit-level: replicas must agree exactly
}

}  // namespace
}  // namespace beliefguard::transport
