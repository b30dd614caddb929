// The DDS transports on loopback: every topic within each vendor and across vendors in both
// directions, malformed and other missions' samples dropped and counted, ROS 2-style readers of the
// status topic, and the names on the wire.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <tuple>

#include "beliefguard/transport/transport.hpp"
#include "cyclonedds_types/beliefguard/msg/Command.h"
#include "cyclonedds_types/beliefguard/msg/Heartbeat.h"
#include "cyclonedds_types/beliefguard/msg/Observation.h"
#include "cyclonedds_types/beliefguard/msg/Proposal.h"
#include "cyclonedds_types/std_msgs/msg/String.h"
#include "fastdds/fastdds_qos.hpp"
#include "fastdds_in_one_process.hpp"
#include "fastdds_types/beliefguard/msg/HeartbeatPubSubTypes.h"
#include "qos_file.hpp"

namespace beliefguard::transport {
namespace {

using namespace std::chrono_literals;

TransportOptions options(std::uint32_t domain, const std::string& vendor, const std::string& name) {
  TransportOptions o;
  o.domain = domain;
  o.participant_name = name;
  o.qos_file =
      std::string(BELIEFGUARD_QOS_DIR) + (vendor == "fastdds" ? "/fastdds.xml" : "/cyclonedds.xml");
  o.loopback = true;
  o.belief_strength = 10;
  return o;
}

// ---- one valid sample per topic, distinguishable by `seq`, and field-by-field comparison
// -------------------

// Every bit of the 64 used, so a truncating codec shows.
constexpr std::uint64_t kMission = 0xFEDCBA9876543210ULL;

SensingMsg sensing(std::uint32_t seq) {
  return {.step = seq,
          .agent = 1,
          .mission = kMission,
          .kind = ObservationKind::kGrid,
          .position_reading = 7 + seq,
          .sample_cells = {2, 3, 9},
          .sample_positive = {1, 0, 1},
          .habitability_cells = {4},
          .habitability_positive = {0}};
}
ObservationMsg observation(std::uint32_t seq) {
  return {.step = seq,
          .agent = 2,
          .mission = kMission,
          .kind = ObservationKind::kGrid,
          .position_reading = 11,
          .sample_cells = {5, 6},
          .sample_positive = {0, 1},
          .habitability_cells = {},
          .habitability_positive = {}};
}
ObservationMsg flat_observation(std::uint32_t seq) {
  ObservationMsg m;
  m.step = seq;
  m.agent = 1;
  m.mission = kMission;
  m.kind = ObservationKind::kFlat;
  m.observation = 3;
  return m;
}
BeliefMsg belief(std::uint32_t seq) {
  BeliefMsg b{.step = seq,
              .mission = kMission,
              .last_command = static_cast<std::int32_t>(seq) - 1,
              .replica = 3,
              .cells = 4,
              .robots = 1,
              .values = {},
              .digest = 0};
  for (int i = 0; i < 12; ++i) b.values.push_back(0.125 * (i % 8) + 1e-3 * seq);
  b.digest = belief_digest(b.values);
  return b;
}
ProposalMsg proposal(std::uint32_t seq) {
  return {.step = seq, .mission = kMission, .joint_action = 17, .source = "planner é"};
}
CommandMsg command(std::uint32_t seq) {
  return {.step = seq,
          .mission = kMission,
          .joint_action = 17,
          .local_actions = {1, 0, 2},
          .proposed = 16,
          .h = 0.25,
          .margin = -1.5,
          .filtered = true,
          .feasible = false,
          .fallback = true,
          .reason = "late observation"};
}
ActuationMsg actuation(std::uint32_t seq) {
  return {.step = seq,
          .mission = kMission,
          .agent = 2,
          .action = 7,
          .incarnation = 0xFEED000000000000ULL + seq};
}
StatusMsg status(std::uint32_t seq) {
  return {"{\"process\":\"test\",\"seq\":" + std::to_string(seq) + "}"};
}
ClockMsg clock_sample(std::uint32_t seq) {
  // Every event in turn, with every field set.
  return {.mission = kMission,
          .event = static_cast<ClockEvent>(seq % 3),
          .step = seq,
          .outcome = static_cast<ClockOutcome>(seq % 5),
          .process = "agent-ugv é",
          .theirs = kMission ^ seq,
          .agent_incarnations = {0xF00D0000ULL + seq, 0, ~0ULL}};
}
HeartbeatMsg heartbeat(std::uint32_t seq) {
  return {.mission = kMission,
          .process = "agent-" + std::to_string(seq),
          .state = static_cast<HeartbeatState>(seq % 2),
          .incarnation = 0xF00D0000ULL + seq};
}

// ROS 2's own types, every field set (the views' layout must survive each vendor's codec).
ros::Header header(std::uint32_t seq) {
  return {{1'700'000'000 + static_cast<std::int32_t>(seq), 999'999'999}, "map"};
}
OccupancyGridMsg occupancy_grid(std::uint32_t seq) {
  OccupancyGridMsg m;
  m.header = header(seq);
  m.info.map_load_time = {7, 8};
  m.info.resolution = 0.5F;
  m.info.width = 3;
  m.info.height = 2;
  m.info.origin.position = {-1.5, 2.25, 0.0};
  m.info.origin.orientation = {0.0, 0.0, 0.6, 0.8};
  m.data = {-1, 0, 100, static_cast<std::int8_t>(seq % 100), 42, 7};
  return m;
}
MarkerArrayMsg marker_array(std::uint32_t seq) {
  ros::Marker clear;
  clear.action = ros::Marker::kDeleteAll;
  ros::Marker m;
  m.header = header(seq);
  m.ns = "beliefguard/interventions";
  m.id = static_cast<std::int32_t>(seq);
  m.type = ros::Marker::kArrow;
  m.pose.position = {1.0, 2.0, 3.0};
  m.pose.orientation = {0.1, 0.2, 0.3, 0.9};
  m.scale = {0.12, 0.25, 0.3};
  m.color = {0.9F, 0.1F, 0.1F, 0.8F};
  m.lifetime = {2, 500};
  m.frame_locked = true;
  m.points = {{0.5, 0.5, 0.2}, {1.5, 0.5, 0.2}};
  m.colors = {{1.0F, 0.0F, 0.0F, 1.0F}};
  m.texture_resource = "embedded://t";
  m.texture = {header(seq + 1), "png", {1, 2, 3}};
  m.uv_coordinates = {{0.25F, 0.75F}};
  m.text = "ugv: north → stay";
  m.mesh_resource = "package://m";
  m.mesh_file = {"m.stl", {4, 5}};
  m.mesh_use_embedded_materials = true;
  return {{clear, m}};
}
DiagnosticArrayMsg diagnostic_array(std::uint32_t seq) {
  DiagnosticArrayMsg m;
  m.header = header(seq);
  m.status.push_back({ros::DiagnosticStatus::kOk,
                      "beliefguard/arbiter",
                      "deciding step 3",
                      "host-a",
                      {{"decisions", std::to_string(seq)}, {"interventions", "2"}}});
  m.status.push_back(
      {ros::DiagnosticStatus::kError, "team_a/beliefguard/belief-1", "stopped é", "", {}});
  return m;
}

auto fields(const SensingMsg& m) {
  return std::tie(m.step, m.agent, m.mission, m.kind, m.observation, m.position_reading,
                  m.sample_cells, m.sample_positive, m.habitability_cells, m.habitability_positive);
}
auto fields(const ObservationMsg& m) {
  return std::tie(m.step, m.agent, m.mission, m.kind, m.observation, m.position_reading,
                  m.sample_cells, m.sample_positive, m.habitability_cells, m.habitability_positive);
}
auto fields(const BeliefMsg& m) {
  return std::tie(m.step, m.mission, m.last_command, m.replica, m.cells, m.robots, m.values,
                  m.digest);
}
auto fields(const ProposalMsg& m) { return std::tie(m.step, m.mission, m.joint_action, m.source); }
auto fields(const CommandMsg& m) {
  return std::tie(m.step, m.mission, m.joint_action, m.local_actions, m.proposed, m.h, m.margin,
                  m.filtered, m.feasible, m.fallback, m.reason);
}
auto fields(const ActuationMsg& m) {
  return std::tie(m.step, m.mission, m.agent, m.action, m.incarnation);
}
auto fields(const StatusMsg& m) { return std::tie(m.data); }
auto fields(const ClockMsg& m) {
  return std::tie(m.mission, m.event, m.step, m.outcome, m.process, m.theirs, m.agent_incarnations);
}
auto fields(const HeartbeatMsg& m) {
  return std::tie(m.mission, m.process, m.state, m.incarnation);
}
auto fields(const OccupancyGridMsg& m) { return std::tie(m); }
auto fields(const MarkerArrayMsg& m) { return std::tie(m); }
auto fields(const DiagnosticArrayMsg& m) { return std::tie(m); }

/// Publishes through `pub` and takes from `sub`, per topic: a probe until discovery has matched the
/// two (volatile topics lose what is written before), then a burst that must arrive whole, in
/// order, unchanged.
class Exchange {
 public:
  Exchange(Transport& pub, Transport& sub) : pub_(pub), sub_(sub) {}

  template <typename Msg>
  void check(Topic t, Msg (*make)(std::uint32_t), std::vector<Msg> (Transport::*take)()) {
    SCOPED_TRACE(std::string(topic_name(t)) + " " + pub_.vendor() + " -> " + sub_.vendor());
    const auto deadline = std::chrono::steady_clock::now() + 8s;
    bool matched = false;
    while (!matched && std::chrono::steady_clock::now() < deadline) {
      pub_.publish(make(0));
      sub_.wait(100ms);
      matched = !(sub_.*take)().empty();
    }
    ASSERT_TRUE(matched) << "no sample arrived within 8 s";
    std::this_thread::sleep_for(200ms);  // late probes in flight
    (sub_.*take)();

    constexpr std::uint32_t kBurst = 50;
    for (std::uint32_t i = 1; i <= kBurst; ++i) pub_.publish(make(i));
    std::vector<Msg> got;
    if (info(t).qos == QosRole::kNewest) {
      // Keep last 1: a newer sample may replace an older one in flight, but what arrives is in
      // order and unchanged, and the newest always arrives.
      std::vector<std::uint32_t> seen;
      while ((seen.empty() || seen.back() != kBurst) &&
             std::chrono::steady_clock::now() < deadline) {
        sub_.wait(100ms);
        for (Msg& m : (sub_.*take)()) {
          std::uint32_t i = 1;
          while (i <= kBurst && !(fields(m) == fields(make(i)))) ++i;
          ASSERT_LE(i, kBurst) << "a sample that was not sent";
          if (!seen.empty()) {
            EXPECT_GT(i, seen.back()) << "out of order";
          }
          seen.push_back(i);
        }
      }
      ASSERT_FALSE(seen.empty());
      EXPECT_EQ(seen.back(), kBurst) << "the newest did not arrive";
      return;
    }
    while (got.size() < kBurst && std::chrono::steady_clock::now() < deadline) {
      sub_.wait(100ms);
      for (Msg& m : (sub_.*take)()) got.push_back(std::move(m));
    }
    ASSERT_EQ(got.size(), kBurst) << "reliable, deep history: nothing may be dropped";
    for (std::uint32_t i = 0; i < kBurst; ++i)
      EXPECT_TRUE(fields(got[i]) == fields(make(i + 1))) << "sample " << i;
    EXPECT_EQ(sub_.counters(t).malformed, 0U);
  }

  void every_topic() {
    for (Topic t : kAllTopics) sub_.subscribe(t);
    check(Topic::kSensing, &sensing, &Transport::take<SensingMsg>);
    check(Topic::kObservation, &observation, &Transport::take<ObservationMsg>);
    check(Topic::kObservation, &flat_observation, &Transport::take<ObservationMsg>);
    check(Topic::kBelief, &belief, &Transport::take<BeliefMsg>);
    check(Topic::kProposal, &proposal, &Transport::take<ProposalMsg>);
    check(Topic::kCommand, &command, &Transport::take<CommandMsg>);
    check(Topic::kActuation, &actuation, &Transport::take<ActuationMsg>);
    check(Topic::kStatus, &status, &Transport::take<StatusMsg>);
    check(Topic::kClock, &clock_sample, &Transport::take<ClockMsg>);
    check(Topic::kHeartbeat, &heartbeat, &Transport::take<HeartbeatMsg>);
    check(Topic::kMap, &occupancy_grid, &Transport::take<OccupancyGridMsg>);
    check(Topic::kInterventions, &marker_array, &Transport::take<MarkerArrayMsg>);
    check(Topic::kDiagnostics, &diagnostic_array, &Transport::take<DiagnosticArrayMsg>);
  }

 private:
  Transport& pub_;
  Transport& sub_;
};

void exchange(const std::string& from, const std::string& to, std::uint32_t domain) {
  auto pub = make_transport(from, options(domain, from, "test-pub"));
  auto sub = make_transport(to, options(domain, to, "test-sub"));
  ASSERT_EQ(pub->vendor(), from);
  ASSERT_EQ(sub->vendor(), to);
  Exchange(*pub, *sub).every_topic();
}

TEST(DdsTransport, FastDdsEveryTopic) { exchange("fastdds", "fastdds", 40); }
TEST(DdsTransport, CycloneDdsEveryTopic) { exchange("cyclonedds", "cyclonedds", 41); }
TEST(DdsTransport, FastDdsToCycloneDdsEveryTopic) { exchange("fastdds", "cyclonedds", 42); }
TEST(DdsTransport, CycloneDdsToFastDdsEveryTopic) { exchange("cyclonedds", "fastdds", 43); }

TEST(DdsTransport, UnknownVendorIsATransportError) {
  EXPECT_THROW(make_transport("opendds", options(44, "fastdds", "x")), TransportError);
}

TEST(DdsTransport, MissingQosFileIsATransportError) {
  TransportOptions o = options(44, "cyclonedds", "x");
  o.qos_file = "/nonexistent/cyclonedds.xml";
  EXPECT_THROW(make_transport("cyclonedds", o), TransportError);
  o.qos_file = "/nonexistent/fastdds.xml";
  EXPECT_THROW(make_transport("fastdds", o), TransportError);
}

// ---- malformed samples: publish() does not validate, so the test sends them through a transport,
// and the receiving vendor must drop and count every one while still delivering the valid samples
// around them ----------

// Publishes valid samples until one arrives (the endpoints matched), then lets the rest arrive and
// drops them, so the counters afterwards see only what the test sends next.
template <typename Msg>
bool matched_and_drained(Transport& pub,
                         Transport& sub,
                         Msg (*make)(std::uint32_t),
                         std::vector<Msg> (Transport::*take)()) {
  const auto deadline = std::chrono::steady_clock::now() + 8s;
  bool matched = false;
  while (!matched && std::chrono::steady_clock::now() < deadline) {
    pub.publish(make(0));
    sub.wait(100ms);
    matched = !(sub.*take)().empty();
  }
  if (!matched) return false;
  std::this_thread::sleep_for(200ms);
  (sub.*take)();
  return true;
}

// The malformed samples, then a valid one that must arrive alone. `one_by_one`: each is counted
// before the next is sent, for the map, which keeps its newest sample only (a burst could replace
// one in flight before it was judged).
template <typename Msg>
void send_malformed(Transport& pub,
                    Transport& sub,
                    Topic t,
                    Msg (*make)(std::uint32_t),
                    std::vector<Msg> (Transport::*take)(),
                    const std::vector<std::function<void(Msg&)>>& breakers,
                    bool one_by_one = false) {
  SCOPED_TRACE(std::string(topic_name(t)) + " " + pub.vendor() + " -> " + sub.vendor());
  ASSERT_TRUE(matched_and_drained(pub, sub, make, take));
  const auto deadline = std::chrono::steady_clock::now() + 8s;
  const ReceiveCounters before = sub.counters(t);
  for (std::size_t k = 0; k < breakers.size(); ++k) {
    Msg m = make(1);
    breakers[k](m);
    ASSERT_FALSE(validate(m).empty()) << "the test's malformed sample " << k << " is valid";
    pub.publish(m);
    if (!one_by_one) continue;
    while (sub.counters(t).malformed - before.malformed < k + 1 &&
           std::chrono::steady_clock::now() < deadline)
      sub.wait(20ms);
    ASSERT_EQ(sub.counters(t).malformed - before.malformed, k + 1) << "sample " << k;
  }
  pub.publish(
      make(2));  // a valid sample after the bad ones: it arrives after them (reliable, in order)
  std::vector<Msg> got;
  while (got.empty() && std::chrono::steady_clock::now() < deadline) {
    sub.wait(100ms);
    got = (sub.*take)();
  }
  ASSERT_EQ(got.size(), 1U);
  EXPECT_TRUE(fields(got[0]) == fields(make(2)));
  const ReceiveCounters after = sub.counters(t);
  EXPECT_EQ(after.malformed - before.malformed, breakers.size());
  EXPECT_EQ(after.accepted - before.accepted, 1U);
}

void malformed_every_topic(const std::string& from, const std::string& to, std::uint32_t domain) {
  auto pub = make_transport(from, options(domain, from, "test-bad-pub"));
  auto sub = make_transport(to, options(domain, to, "test-bad-sub"));
  for (Topic t : kAllTopics) sub->subscribe(t);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  send_malformed<SensingMsg>(
      *pub, *sub, Topic::kSensing, &sensing, &Transport::take<SensingMsg>,
      {[](SensingMsg& m) { m.sample_positive.pop_back(); },  // mismatched lengths
       [](SensingMsg& m) { m.agent = 99; }});
  send_malformed<ObservationMsg>(
      *pub, *sub, Topic::kObservation, &observation, &Transport::take<ObservationMsg>,
      {[](ObservationMsg& m) { m.sample_positive[0] = 2; },
       [](ObservationMsg& m) {
         m.sample_cells = {6, 5};
       },
       [](ObservationMsg& m) { m.habitability_cells.push_back(1); },
       [](ObservationMsg& m) { m.kind = static_cast<ObservationKind>(2); },
       [](ObservationMsg& m) { m.observation = 3; },                  // a grid observation
       [](ObservationMsg& m) { m.kind = ObservationKind::kFlat; }});  // with cells
  send_malformed<BeliefMsg>(*pub, *sub, Topic::kBelief, &belief, &Transport::take<BeliefMsg>,
                            {[](BeliefMsg& m) { m.digest ^= 1; },  // wrong digest
                             [nan](BeliefMsg& m) {
                               m.values[3] = nan;
                               m.digest = belief_digest(m.values);
                             },
                             [](BeliefMsg& m) {
                               m.values.pop_back();  // length does not match (robots + 2)·cells
                               m.digest = belief_digest(m.values);
                             }});
  send_malformed<ProposalMsg>(*pub, *sub, Topic::kProposal, &proposal,
                              &Transport::take<ProposalMsg>,
                              {[](ProposalMsg& m) { m.source.assign(5000, 'x'); }});
  send_malformed<CommandMsg>(
      *pub, *sub, Topic::kCommand, &command, &Transport::take<CommandMsg>,
      {[nan](CommandMsg& m) { m.h = nan; },
       [](CommandMsg& m) {
         m.stamp = {5, 2'000'000'000};
       },
       [](CommandMsg& m) { m.margin = std::numeric_limits<double>::infinity(); },
       [](CommandMsg& m) { m.local_actions.assign(17, 0); }});  // more than 16 agents
  send_malformed<ActuationMsg>(*pub, *sub, Topic::kActuation, &actuation,
                               &Transport::take<ActuationMsg>,
                               {[](ActuationMsg& m) { m.agent = 16; }});
  send_malformed<StatusMsg>(*pub, *sub, Topic::kStatus, &status, &Transport::take<StatusMsg>,
                            {[](StatusMsg& m) { m.data.assign(5000, 's'); }});
  send_malformed<ClockMsg>(*pub, *sub, Topic::kClock, &clock_sample, &Transport::take<ClockMsg>,
                           {[](ClockMsg& m) { m.event = static_cast<ClockEvent>(3); },
                            [](ClockMsg& m) {
                              m.event = ClockEvent::kEnd;
                              m.outcome = static_cast<ClockOutcome>(5);
                            },
                            [](ClockMsg& m) {
                              m.event = ClockEvent::kRefused;
                              m.process.clear();
                            },
                            [](ClockMsg& m) { m.agent_incarnations.assign(17, 1); }});
  send_malformed<HeartbeatMsg>(*pub, *sub, Topic::kHeartbeat, &heartbeat,
                               &Transport::take<HeartbeatMsg>,
                               {[](HeartbeatMsg& m) { m.incarnation = 0; },
                                [](HeartbeatMsg& m) { m.stamp.nanosec = 1'000'000'000; },
                                [](HeartbeatMsg& m) { m.state = static_cast<HeartbeatState>(2); },
                                [](HeartbeatMsg& m) { m.process.clear(); }});
  send_malformed<OccupancyGridMsg>(
      *pub, *sub, Topic::kMap, &occupancy_grid, &Transport::take<OccupancyGridMsg>,
      {[](OccupancyGridMsg& m) { m.data.pop_back(); },  // not width × height
       [](OccupancyGridMsg& m) { m.data[0] = 101; },
       [](OccupancyGridMsg& m) { m.header.stamp.nanosec = 1'000'000'000; },
       [](OccupancyGridMsg& m) { m.info.resolution = 0.0F; },
       [nan](OccupancyGridMsg& m) { m.info.origin.position.x = nan; }},
      true);
  send_malformed<MarkerArrayMsg>(
      *pub, *sub, Topic::kInterventions, &marker_array, &Transport::take<MarkerArrayMsg>,
      {[nan](MarkerArrayMsg& m) { m.markers[1].points[0].y = nan; },
       [](MarkerArrayMsg& m) { m.markers[1].lifetime.nanosec = 2'000'000'000; },
       [](MarkerArrayMsg& m) { m.markers.resize(1025); }});
  send_malformed<DiagnosticArrayMsg>(
      *pub, *sub, Topic::kDiagnostics, &diagnostic_array, &Transport::take<DiagnosticArrayMsg>,
      {[](DiagnosticArrayMsg& m) { m.status[0].level = 4; },
       [](DiagnosticArrayMsg& m) { m.status[1].message.assign(5000, 'd'); }});
}

// ---- stamps: a sample sent without one is stamped as it is written, one with its own keeps it

bool not_after(const ros::Time& a, const ros::Time& b) {
  return std::pair(a.sec, a.nanosec) <= std::pair(b.sec, b.nanosec);
}

template <typename Msg>
void expect_stamped(Transport& pub,
                    Transport& sub,
                    Topic t,
                    Msg (*make)(std::uint32_t),
                    std::vector<Msg> (Transport::*take)()) {
  SCOPED_TRACE(std::string(topic_name(t)) + " " + pub.vendor() + " -> " + sub.vendor());
  ASSERT_TRUE(matched_and_drained(pub, sub, make, take));
  const ros::Time before = ros::wall_clock_now();
  pub.publish(make(1));  // no stamp of its own
  const ros::Time after = ros::wall_clock_now();
  Msg own = make(2);
  own.stamp = {1'700'000'123, 456'789};
  pub.publish(own);
  std::vector<Msg> got;
  const auto deadline = std::chrono::steady_clock::now() + 8s;
  while (got.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    sub.wait(100ms);
    for (Msg& m : (sub.*take)()) got.push_back(std::move(m));
  }
  ASSERT_EQ(got.size(), 2U);
  EXPECT_TRUE(not_after(before, got[0].stamp) && not_after(got[0].stamp, after))
      << "stamped " << got[0].stamp.sec << "." << got[0].stamp.nanosec << ", written between "
      << before.sec << "." << before.nanosec << " and " << after.sec << "." << after.nanosec;
  EXPECT_EQ(got[1].stamp, own.stamp) << "a sender's own stamp is kept";
}

void stamps_every_topic(const std::string& from, const std::string& to, std::uint32_t domain) {
  auto pub = make_transport(from, options(domain, from, "test-stamp-pub"));
  auto sub = make_transport(to, options(domain, to, "test-stamp-sub"));
  for (Topic t : kAllTopics) sub->subscribe(t);
  expect_stamped(*pub, *sub, Topic::kSensing, &sensing, &Transport::take<SensingMsg>);
  expect_stamped(*pub, *sub, Topic::kObservation, &observation, &Transport::take<ObservationMsg>);
  expect_stamped(*pub, *sub, Topic::kBelief, &belief, &Transport::take<BeliefMsg>);
  expect_stamped(*pub, *sub, Topic::kProposal, &proposal, &Transport::take<ProposalMsg>);
  expect_stamped(*pub, *sub, Topic::kCommand, &command, &Transport::take<CommandMsg>);
  expect_stamped(*pub, *sub, Topic::kActuation, &actuation, &Transport::take<ActuationMsg>);
  expect_stamped(*pub, *sub, Topic::kClock, &clock_sample, &Transport::take<ClockMsg>);
  expect_stamped(*pub, *sub, Topic::kHeartbeat, &heartbeat, &Transport::take<HeartbeatMsg>);
}

TEST(DdsTransport, EveryMessageIsStampedCycloneDdsToFastDds) {
  stamps_every_topic("cyclonedds", "fastdds", 61);
}
TEST(DdsTransport, EveryMessageIsStampedFastDdsToCycloneDds) {
  stamps_every_topic("fastdds", "cyclonedds", 62);
}

TEST(DdsTransport, MalformedSamplesDroppedAndCountedCycloneDdsToFastDds) {
  malformed_every_topic("cyclonedds", "fastdds", 45);
}
TEST(DdsTransport, MalformedSamplesDroppedAndCountedFastDdsToCycloneDds) {
  malformed_every_topic("fastdds", "cyclonedds", 46);
}

// ---- the mission filter: a receiver with TransportOptions::mission drops another mission's
// samples as foreign (not malformed) and still delivers its own mission's around them

template <typename Msg>
void send_foreign(Transport& pub,
                  Transport& sub,
                  Topic t,
                  Msg (*make)(std::uint32_t),
                  std::vector<Msg> (Transport::*take)()) {
  SCOPED_TRACE(std::string(topic_name(t)) + " " + pub.vendor() + " -> " + sub.vendor());
  ASSERT_TRUE(matched_and_drained(pub, sub, make, take));
  const auto deadline = std::chrono::steady_clock::now() + 8s;
  const ReceiveCounters before = sub.counters(t);
  Msg other = make(1);
  other.mission = kMission ^ 1;  // one bit off
  pub.publish(other);
  other.mission = 0;  // what a sender that does not fill the field sends
  pub.publish(other);
  pub.publish(make(2));  // after the foreign ones (reliable, in order)
  std::vector<Msg> got;
  while (got.empty() && std::chrono::steady_clock::now() < deadline) {
    sub.wait(100ms);
    got = (sub.*take)();
  }
  ASSERT_EQ(got.size(), 1U);
  EXPECT_TRUE(fields(got[0]) == fields(make(2)));
  const ReceiveCounters after = sub.counters(t);
  EXPECT_EQ(after.foreign - before.foreign, 2U);
  EXPECT_EQ(after.malformed - before.malformed, 0U);
  EXPECT_EQ(after.accepted - before.accepted, 1U);
}

void foreign_mission_every_topic(const std::string& from,
                                 const std::string& to,
                                 std::uint32_t domain) {
  auto pub = make_transport(from, options(domain, from, "test-foreign-pub"));
  TransportOptions sub_options = options(domain, to, "test-foreign-sub");
  sub_options.mission = kMission;
  auto sub = make_transport(to, sub_options);
  for (Topic t : kAllTopics) sub->subscribe(t);
  send_foreign<SensingMsg>(*pub, *sub, Topic::kSensing, &sensing, &Transport::take<SensingMsg>);
  send_foreign<ObservationMsg>(*pub, *sub, Topic::kObservation, &flat_observation,
                               &Transport::take<ObservationMsg>);
  send_foreign<BeliefMsg>(*pub, *sub, Topic::kBelief, &belief, &Transport::take<BeliefMsg>);
  send_foreign<ProposalMsg>(*pub, *sub, Topic::kProposal, &proposal, &Transport::take<ProposalMsg>);
  send_foreign<CommandMsg>(*pub, *sub, Topic::kCommand, &command, &Transport::take<CommandMsg>);
  send_foreign<ActuationMsg>(*pub, *sub, Topic::kActuation, &actuation,
                             &Transport::take<ActuationMsg>);
  // The control plane is delivered whatever its mission: the world refuses another mission's
  // process by its heartbeat, and that process hears the refusal on the clock (MissionGate judges).
  ASSERT_TRUE(matched_and_drained(*pub, *sub, &clock_sample, &Transport::take<ClockMsg>));
  ClockMsg other = clock_sample(2);  // a refusal
  other.mission = kMission ^ 1;
  pub->publish(other);
  std::vector<ClockMsg> got;
  for (const auto deadline = std::chrono::steady_clock::now() + 8s;
       got.empty() && std::chrono::steady_clock::now() < deadline;) {
    sub->wait(100ms);
    got = sub->take<transport::ClockMsg>();
  }
  ASSERT_EQ(got.size(), 1U);
  EXPECT_TRUE(fields(got[0]) == fields(other));
  EXPECT_EQ(sub->counters(Topic::kClock).foreign, 0U);
}

TEST(DdsTransport, ForeignMissionDroppedAndCountedCycloneDdsToFastDds) {
  foreign_mission_every_topic("cyclonedds", "fastdds", 58);
}
TEST(DdsTransport, ForeignMissionDroppedAndCountedFastDdsToCycloneDds) {
  foreign_mission_every_topic("fastdds", "cyclonedds", 59);
}

// ---- raw Cyclone participants: what a ROS 2 node (rmw_cyclonedds) would see

/// A bare Cyclone participant on a domain that a Cyclone transport in this process has already
/// configured.
class RawParticipant {
 public:
  explicit RawParticipant(std::uint32_t domain)
      : pp_(dds_create_participant(domain, nullptr, nullptr)) {
    if (pp_ < 0)
      throw std::runtime_error(std::string("dds_create_participant: ") + dds_strretcode(pp_));
  }
  ~RawParticipant() { dds_delete(pp_); }
  RawParticipant(const RawParticipant&) = delete;
  RawParticipant& operator=(const RawParticipant&) = delete;
  dds_entity_t get() const { return pp_; }

 private:
  dds_entity_t pp_;
};

/// ROS 2 defaults (rmw_qos_profile_default): reliable, volatile, keep last 10, shared, infinite
/// lease and deadline.
dds_qos_t* ros_default_qos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  return q;
}

void status_as_ros_string(const std::string& vendor, std::uint32_t domain) {
  // The Cyclone transport holds the domain's loopback configuration for the raw participant.
  auto holder = make_transport("cyclonedds", options(domain, "cyclonedds", "test-domain-holder"));
  auto pub = make_transport(vendor, options(domain, vendor, "test-status-pub"));
  RawParticipant raw(domain);
  const dds_entity_t topic = dds_create_topic(raw.get(), &std_msgs_msg_dds__String__desc,
                                              "rt/beliefguard/status", nullptr, nullptr);
  ASSERT_GT(topic, 0) << dds_strretcode(topic);
  dds_qos_t* qos = ros_default_qos();
  const dds_entity_t reader = dds_create_reader(raw.get(), topic, qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_GT(reader, 0) << dds_strretcode(reader);

  std::set<std::string> seen;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  std::uint32_t seq = 0;
  while (seen.empty() && std::chrono::steady_clock::now() < deadline) {
    pub->publish(status(++seq));
    std::this_thread::sleep_for(100ms);
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    const dds_return_t n = dds_take(reader, samples, infos, 8, 8);
    for (dds_return_t i = 0; i < n; ++i)
      if (infos[i].valid_data)
        seen.insert(static_cast<std_msgs_msg_dds__String_*>(samples[i])->data);
    if (n > 0) dds_return_loan(reader, samples, n);
  }
  ASSERT_FALSE(seen.empty()) << "a ROS-default std_msgs/String reader did not match the " << vendor
                             << " status writer";
  std::set<std::string> sent;
  for (std::uint32_t i = 1; i <= seq; ++i) sent.insert(status(i).data);
  for (const std::string& s : seen) EXPECT_EQ(sent.count(s), 1U) << "unexpected status text " << s;
}

TEST(DdsTransport, StatusReadableAsRosStringFromFastDds) { status_as_ros_string("fastdds", 47); }
TEST(DdsTransport, StatusReadableAsRosStringFromCycloneDds) {
  status_as_ros_string("cyclonedds", 48);
}

/// Writes `sample` with a ROS-default writer on `topic` (descriptor `desc`) until both vendors'
/// transports, subscribed to it, have received one; what each received.
template <typename Msg, typename CSample>
std::pair<std::vector<Msg>, std::vector<Msg>> from_a_ros_default_writer(
    std::uint32_t domain, Topic t, const dds_topic_descriptor_t* desc, const CSample& sample) {
  auto cyclone = make_transport("cyclonedds", options(domain, "cyclonedds", "test-cyclone-sub"));
  auto fast = make_transport("fastdds", options(domain, "fastdds", "test-fast-sub"));
  cyclone->subscribe(t);
  fast->subscribe(t);
  RawParticipant raw(domain);
  const dds_entity_t topic = dds_create_topic(raw.get(), desc, topic_name(t), nullptr, nullptr);
  EXPECT_GT(topic, 0) << dds_strretcode(topic);
  dds_qos_t* qos = ros_default_qos();
  const dds_entity_t writer = dds_create_writer(raw.get(), topic, qos, nullptr);
  dds_delete_qos(qos);
  EXPECT_GT(writer, 0) << dds_strretcode(writer);
  std::pair<std::vector<Msg>, std::vector<Msg>> got;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((got.first.empty() || got.second.empty()) && std::chrono::steady_clock::now() < deadline) {
    EXPECT_EQ(dds_write(writer, &sample), DDS_RETCODE_OK);
    std::this_thread::sleep_for(100ms);
    for (Msg& m : cyclone->take<Msg>()) got.first.push_back(std::move(m));
    for (Msg& m : fast->take<Msg>()) got.second.push_back(std::move(m));
  }
  return got;
}

/// A ROS-default writer (volatile, infinite lease, shared) on the proposal topic, as an outside ROS
/// 2 planner would publish: the ROS-facing readers of both vendors must match it — why they request
/// no lease and no deadline.
TEST(DdsTransport, RosDefaultProposalWriterMatchesBothVendors) {
  const std::string source = "ros2-planner";
  beliefguard_msg_dds__Proposal_ sample{};
  sample.step = 3;
  sample.joint_action = 5;
  sample.source = const_cast<char*>(source.c_str());
  const auto [at_cyclone, at_fast] = from_a_ros_default_writer<ProposalMsg>(
      49, Topic::kProposal, &beliefguard_msg_dds__Proposal__desc, sample);
  ASSERT_FALSE(at_cyclone.empty())
      << "the Cyclone transport's proposal reader did not match a ROS-default writer";
  ASSERT_FALSE(at_fast.empty())
      << "the Fast DDS transport's proposal reader did not match a ROS-default writer";
  const ProposalMsg expected{.step = 3, .joint_action = 5, .source = source};
  EXPECT_TRUE(fields(at_cyclone[0]) == fields(expected));
  EXPECT_TRUE(fields(at_fast[0]) == fields(expected));
}

/// What a ROS 2 agent node writes besides proposals, with ROS 2's default QoS (reliable, volatile,
/// keep last 10): its observation and its heartbeat reach both vendors' readers.
TEST(DdsTransport, RosDefaultObservationAndHeartbeatWritersMatchBothVendors) {
  std::uint32_t cells[] = {4, 9};
  std::uint8_t positive[] = {1, 0};
  beliefguard_msg_dds__Observation_ z{};
  z.step = 2;
  z.agent = 1;
  z.mission = kMission;
  z.kind = 1;  // grid: a position reading and cell readings
  z.position_reading = 3;
  z.sample_cells = {2, 2, cells, false};
  z.sample_positive = {2, 2, positive, false};
  const auto [z_cyclone, z_fast] = from_a_ros_default_writer<ObservationMsg>(
      56, Topic::kObservation, &beliefguard_msg_dds__Observation__desc, z);
  ASSERT_FALSE(z_cyclone.empty()) << "Cyclone's observation reader did not match a ROS writer";
  ASSERT_FALSE(z_fast.empty()) << "Fast DDS's observation reader did not match a ROS writer";
  ObservationMsg expected;
  expected.step = 2;
  expected.agent = 1;
  expected.mission = kMission;
  expected.kind = ObservationKind::kGrid;
  expected.position_reading = 3;
  expected.sample_cells = {4, 9};
  expected.sample_positive = {1, 0};
  EXPECT_TRUE(fields(z_cyclone[0]) == fields(expected));
  EXPECT_TRUE(fields(z_fast[0]) == fields(expected));

  const std::string process = "agent-uav";
  beliefguard_msg_dds__Heartbeat_ h{};
  h.mission = kMission;
  h.process = const_cast<char*>(process.c_str());
  h.state = 1;
  h.incarnation = 77;
  const auto [h_cyclone, h_fast] = from_a_ros_default_writer<HeartbeatMsg>(
      57, Topic::kHeartbeat, &beliefguard_msg_dds__Heartbeat__desc, h);
  ASSERT_FALSE(h_cyclone.empty()) << "Cyclone's heartbeat reader did not match a ROS writer";
  ASSERT_FALSE(h_fast.empty()) << "Fast DDS's heartbeat reader did not match a ROS writer";
  const HeartbeatMsg hb{kMission, process, HeartbeatState::kAlive, 77};
  EXPECT_TRUE(fields(h_cyclone[0]) == fields(hb));
  EXPECT_TRUE(fields(h_fast[0]) == fields(hb));
}

/// A plain Fast DDS participant (the shipped loopback transport settings, nothing of the project's
/// endpoint QoS) writing heartbeats with ROS 2's default QoS, as rmw_fastrtps would: both vendors'
/// transports hear it.
TEST(DdsTransport, ARosDefaultFastDdsWriterReachesBothVendors) {
  namespace fdds = eprosima::fastdds::dds;
  using eprosima::fastrtps::types::ReturnCode_t;
  constexpr std::uint32_t kDomain = 60;
  auto cyclone = make_transport("cyclonedds", options(kDomain, "cyclonedds", "test-cyclone-sub"));
  auto fast = make_transport("fastdds", options(kDomain, "fastdds", "test-fast-sub"));
  cyclone->subscribe(Topic::kHeartbeat);
  fast->subscribe(Topic::kHeartbeat);

  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  const std::string file = std::string(BELIEFGUARD_QOS_DIR) + "/fastdds.xml";
  ASSERT_EQ(factory->load_XML_profiles_file(file), ReturnCode_t::RETCODE_OK) << file;
  fdds::DomainParticipantQos pqos;
  ASSERT_EQ(factory->get_participant_qos_from_profile("beliefguard.participant.loopback", pqos),
            ReturnCode_t::RETCODE_OK);
  fdds::DomainParticipant* participant = factory->create_participant(kDomain, pqos);
  ASSERT_NE(participant, nullptr);
  fdds::TypeSupport type(new beliefguard::msg::HeartbeatPubSubType());
  type->auto_fill_type_information(false);
  type->auto_fill_type_object(false);
  ASSERT_EQ(type.register_type(participant), ReturnCode_t::RETCODE_OK);
  fdds::Topic* topic = participant->create_topic(topic_name(Topic::kHeartbeat),
                                                 type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  ASSERT_NE(topic, nullptr);
  fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  ASSERT_NE(publisher, nullptr);
  fdds::DataWriterQos wqos = fdds::DATAWRITER_QOS_DEFAULT;  // then ROS 2's default profile
  wqos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wqos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  wqos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  wqos.history().depth = 10;
  fdds::DataWriter* writer = publisher->create_datawriter(topic, wqos);
  ASSERT_NE(writer, nullptr);

  beliefguard::msg::Heartbeat sample;
  sample.mission(kMission);
  sample.process("agent-segway");
  sample.state(1);
  sample.incarnation(99);
  std::vector<HeartbeatMsg> at_cyclone, at_fast;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((at_cyclone.empty() || at_fast.empty()) && std::chrono::steady_clock::now() < deadline) {
    EXPECT_TRUE(writer->write(&sample));
    std::this_thread::sleep_for(100ms);
    for (HeartbeatMsg& m : cyclone->take<HeartbeatMsg>()) at_cyclone.push_back(std::move(m));
    for (HeartbeatMsg& m : fast->take<HeartbeatMsg>()) at_fast.push_back(std::move(m));
  }
  EXPECT_EQ(participant->delete_contained_entities(), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(factory->delete_participant(participant), ReturnCode_t::RETCODE_OK);
  ASSERT_FALSE(at_cyclone.empty()) << "Cyclone's heartbeat reader did not match a ROS writer";
  ASSERT_FALSE(at_fast.empty()) << "Fast DDS's heartbeat reader did not match a ROS writer";
  const HeartbeatMsg expected{kMission, "agent-segway", HeartbeatState::kAlive, 99};
  EXPECT_TRUE(fields(at_cyclone[0]) == fields(expected));
  EXPECT_TRUE(fields(at_fast[0]) == fields(expected));
}

/// What a ROS 2 agent node reads, with ROS 2's default QoS: a volatile reader matches the
/// transient-local command writers of both vendors and hears the live commands.
TEST(DdsTransport, ARosDefaultReaderHearsTheCommandsOfBothVendors) {
  for (const std::string vendor : {"fastdds", "cyclonedds"}) {
    SCOPED_TRACE(vendor);
    const std::uint32_t domain = vendor == "fastdds" ? 58 : 59;
    auto holder = make_transport("cyclonedds", options(domain, "cyclonedds", "test-holder"));
    auto arbiter = make_transport(vendor, options(domain, vendor, "test-arbiter"));
    RawParticipant raw(domain);
    const dds_entity_t topic = dds_create_topic(raw.get(), &beliefguard_msg_dds__Command__desc,
                                                topic_name(Topic::kCommand), nullptr, nullptr);
    ASSERT_GT(topic, 0) << dds_strretcode(topic);
    dds_qos_t* qos = ros_default_qos();
    const dds_entity_t reader = dds_create_reader(raw.get(), topic, qos, nullptr);
    dds_delete_qos(qos);
    ASSERT_GT(reader, 0) << dds_strretcode(reader);
    CommandMsg c;
    c.step = 4;
    c.mission = kMission;
    c.joint_action = 7;
    c.local_actions = {2, 1};
    c.reason = "admissible";
    bool heard = false;
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!heard && std::chrono::steady_clock::now() < deadline) {
      arbiter->publish(c);
      std::this_thread::sleep_for(100ms);
      void* samples[8] = {};
      dds_sample_info_t infos[8];
      const dds_return_t n = dds_take(reader, samples, infos, 8, 8);
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* got = static_cast<const beliefguard_msg_dds__Command_*>(samples[i]);
        heard = heard ||
                (got->step == 4 && got->joint_action == 7 && got->local_actions._length == 2 &&
                 got->local_actions._buffer[0] == 2 && std::string(got->reason) == "admissible");
      }
      if (n > 0) (void)dds_return_loan(reader, samples, n);
    }
    EXPECT_TRUE(heard) << "a ROS-default reader did not hear " << vendor << "'s commands";
  }
}

// ---- what each transport announces: DCPSPublication as a Cyclone participant sees it

TEST(DdsTransport, AnnouncedTopicAndTypeNamesAreRos2Names) {
  constexpr std::uint32_t kDomain = 50;
  auto cyclone =
      make_transport("cyclonedds", options(kDomain, "cyclonedds", "test-announce-cyclone"));
  auto fast = make_transport("fastdds", options(kDomain, "fastdds", "test-announce-fast"));
  RawParticipant raw(kDomain);
  const dds_entity_t builtin =
      dds_create_reader(raw.get(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  ASSERT_GT(builtin, 0) << dds_strretcode(builtin);

  std::map<std::string, std::string> expected;  // topic → type
  for (Topic t : kAllTopics) expected[topic_name(t)] = type_name(t);
  // topic → participant GUIDs announcing a writer
  std::map<std::string, std::set<std::string>> writers;
  std::vector<std::string> wrong;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  auto complete = [&] {
    for (const auto& [topic, type] : expected)
      if (writers[topic].size() < 2) return false;
    return true;
  };
  while (!complete() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(100ms);
    void* samples[32] = {};
    dds_sample_info_t infos[32];
    const dds_return_t n = dds_take(builtin, samples, infos, 32, 32);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      const std::string topic = ep->topic_name;
      const auto it = expected.find(topic);
      if (it == expected.end()) continue;
      if (it->second != ep->type_name) wrong.push_back(topic + " announced as " + ep->type_name);
      writers[topic].insert(std::string(reinterpret_cast<const char*>(ep->participant_key.v), 16));
    }
    if (n > 0) dds_return_loan(builtin, samples, n);
  }
  EXPECT_TRUE(wrong.empty()) << wrong.front();
  for (const auto& [topic, type] : expected)
    EXPECT_EQ(writers[topic].size(), 2U)
        << topic << ": a writer from each transport (Fast DDS and Cyclone DDS)";
}

/// Liveliness: a reader sees the writer of another participant alive, and notices when it goes
/// away.
void alive_writers_follow_peers(const std::string& from,
                                const std::string& to,
                                std::uint32_t domain) {
  auto sub = make_transport(to, options(domain, to, "test-live-sub"));
  sub->subscribe(Topic::kBelief);
  auto pub = make_transport(from, options(domain, from, "test-live-pub"));
  auto until = [&](auto done) {
    const auto deadline = std::chrono::steady_clock::now() + 8s;
    while (!done(sub->alive_writers(Topic::kBelief)) && std::chrono::steady_clock::now() < deadline)
      sub->wait(100ms);
    return sub->alive_writers(Topic::kBelief);
  };
  // Every transport writes every topic, so the reader's own participant contributes one live
  // writer.
  pub->publish(belief(1));
  EXPECT_EQ(until([](std::int32_t n) { return n == 2; }), 2)
      << "the peer's writer never became alive";
  pub.reset();
  // Only the peer's departure is asserted: on a loaded machine (sanitizer builds under ctest -j2)
  // the reader's own writer can miss a 1 s liveliness lease for a moment, so 0 is accepted too.
  EXPECT_LE(until([](std::int32_t n) { return n <= 1; }), 1)
      << "the peer's writer is still counted alive after it went away";
}

TEST(DdsTransport, AliveWritersFollowPeersFastDds) {
  alive_writers_follow_peers("fastdds", "fastdds", 51);
}
TEST(DdsTransport, AliveWritersFollowPeersCycloneDds) {
  alive_writers_follow_peers("cyclonedds", "cyclonedds", 52);
}
TEST(DdsTransport, AliveWritersFollowPeersFastDdsToCycloneDds) {
  alive_writers_follow_peers("fastdds", "cyclonedds", 53);
}
TEST(DdsTransport, AliveWritersFollowPeersCycloneDdsToFastDds) {
  alive_writers_follow_peers("cyclonedds", "fastdds", 54);
}

/// Exclusive ownership of the belief topic: the strongest writer's samples reach the readers, and a
/// writer that withdraws (and stops publishing) hands the topic over, although its participant
/// stays alive: Cyclone DDS deletes the writer (it would otherwise keep it owner for as long as its
/// lease holds); Fast DDS keeps it and the readers move on its missed 500 ms deadline. Its next
/// publish takes the topic back. The withdrawing participant's own reader, which is how a replica
/// hears the others' snapshots, follows too.
void withdrawn_owner_hands_over(const std::string& writers,
                                const std::string& reader,
                                std::uint32_t domain) {
  TransportOptions strong_options = options(domain, writers, "test-strong");
  strong_options.belief_strength = 100;
  TransportOptions weak_options = options(domain, writers, "test-weak");
  weak_options.belief_strength = 99;
  auto strong = make_transport(writers, strong_options);
  auto weak = make_transport(writers, weak_options);
  auto sub = make_transport(reader, options(domain, reader, "test-owner-sub"));
  sub->subscribe(Topic::kBelief);
  strong->subscribe(Topic::kBelief);
  auto tagged = [](std::uint32_t step, std::uint32_t replica) {
    BeliefMsg b = belief(1);  // values stay probabilities (belief(seq) shifts them by seq)
    b.step = step;
    b.last_command = static_cast<std::int32_t>(step) - 1;
    b.replica = replica;
    return b;
  };
  struct Seen {
    std::size_t strong = 0, weak = 0;
  };
  // Both writers publish every 50 ms for `span`; what each reader received from which, per phase.
  std::uint32_t step = 1;
  auto phase = [&](std::chrono::milliseconds span, bool strong_writes, auto done) {
    Seen remote, own;
    const auto deadline = std::chrono::steady_clock::now() + span;
    while (std::chrono::steady_clock::now() < deadline && !done(remote, own)) {
      if (strong_writes) strong->publish(tagged(step, 0));
      weak->publish(tagged(step, 1));
      ++step;
      sub->wait(50ms);
      for (const BeliefMsg& b : sub->take<transport::BeliefMsg>())
        ++(b.replica == 0 ? remote.strong : remote.weak);
      for (const BeliefMsg& b : strong->take<transport::BeliefMsg>())
        ++(b.replica == 0 ? own.strong : own.weak);
    }
    return std::pair{remote, own};
  };
  const auto never = [](const Seen&, const Seen&) { return false; };
  // Matching: until both readers get the strong writer's samples.
  auto [remote0, own0] =
      phase(10s, true, [](const Seen& r, const Seen& o) { return r.strong >= 5 && o.strong >= 5; });
  ASSERT_GE(remote0.strong, 5U) << "the strong writer's samples never reached the reader";
  ASSERT_GE(own0.strong, 5U);
  auto [remote1, own1] = phase(1500ms, true, never);
  EXPECT_GT(remote1.strong, 0U);
  EXPECT_EQ(remote1.weak, 0U)
      << "exclusive ownership: the weaker writer's samples must be dropped while the owner writes";
  EXPECT_EQ(own1.weak, 0U);

  strong->withdraw(Topic::kBelief);
  const auto withdrawn = std::chrono::steady_clock::now();
  auto [remote2, own2] =
      phase(8s, false, [](const Seen& r, const Seen& o) { return r.weak >= 3 && o.weak >= 3; });
  EXPECT_GE(remote2.weak, 3U)
      << "the reader did not move to the next-strongest writer after the owner withdrew";
  EXPECT_GE(own2.weak, 3U)
      << "the withdrawing participant's own reader did not hear the other writer";
  std::cout << writers << " writers, " << reader << " reader: the other writer's samples flowed "
            << std::chrono::duration_cast<std::chrono::milliseconds>(
                   std::chrono::steady_clock::now() - withdrawn)
                   .count()
            << " ms after the owner withdrew\n";

  // Publishing again creates the writer anew; once it has matched it owns the topic again.
  auto [remote3, own3] = phase(10s, true, [](const Seen& r, const Seen&) { return r.strong >= 5; });
  ASSERT_GE(remote3.strong, 5U) << "the re-created writer's samples never reached the reader";
  auto [remote4, own4] = phase(1500ms, true, never);
  EXPECT_GT(remote4.strong, 0U);
  EXPECT_EQ(remote4.weak, 0U) << "the re-created strongest writer did not take the topic back";
}

TEST(DdsTransport, WithdrawnOwnerHandsOverFastDds) {
  withdrawn_owner_hands_over("fastdds", "fastdds", 55);
}
TEST(DdsTransport, WithdrawnOwnerHandsOverCycloneDds) {
  withdrawn_owner_hands_over("cyclonedds", "cyclonedds", 56);
}
TEST(DdsTransport, WithdrawnOwnerHandsOverCycloneDdsToFastDds) {
  withdrawn_owner_hands_over("cyclonedds", "fastdds", 57);
}

// ---- the built-in QoS (no qos_file) is what the shipped profiles say

TEST(DdsQos, BuiltInDefaultsAreTheCycloneProfile) {
  const std::string file = std::string(BELIEFGUARD_QOS_DIR) + "/cyclonedds.xml";
  const detail::CycloneProfile shipped = detail::read_cyclone_profile(file, false);
  for (Topic t : kAllTopics) {
    SCOPED_TRACE(topic_name(t));
    const detail::TopicQos& f = shipped.topics[index_of(t)];
    const detail::TopicQos d = detail::default_qos(t);
    EXPECT_EQ(d.reliable, f.reliable);
    EXPECT_EQ(d.transient_local, f.transient_local);
    EXPECT_EQ(d.keep_all, f.keep_all);
    EXPECT_EQ(d.depth, f.depth);
    EXPECT_EQ(d.late_joiner_depth, f.late_joiner_depth);
    EXPECT_EQ(d.exclusive, f.exclusive);
    EXPECT_EQ(d.lease_ms, f.lease_ms);
    EXPECT_EQ(d.reader_lease_ms, f.reader_lease_ms);
    EXPECT_EQ(d.deadline_ms, f.deadline_ms);
    EXPECT_EQ(d.reader_deadline_ms, f.reader_deadline_ms);
  }
}

TEST(DdsQos, ABadCycloneProfileAttributeNamesTheFileAndTheValue) {
  const std::string path = ::testing::TempDir() + "bad-cyclonedds.xml";
  auto error_of = [&](const std::string& topic_attrs) {
    std::ofstream(path) << "<CycloneDDS><BeliefguardQos><Topic name=\"belief\" " << topic_attrs
                        << "/></BeliefguardQos></CycloneDDS>\n";
    try {
      detail::read_cyclone_profile(path, false);
    } catch (const TransportError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string zero = error_of("late_joiner_depth=\"0\"");
  EXPECT_NE(zero.find(path), std::string::npos) << zero;
  EXPECT_NE(zero.find("late_joiner_depth=\"0\": expected a whole number of samples"),
            std::string::npos)
      << zero;
  EXPECT_NE(error_of("late_joiner_depth=\"x\"").find("late_joiner_depth"), std::string::npos);
  EXPECT_NE(error_of("late_depth=\"1\"").find("unknown attribute late_depth"), std::string::npos);
  EXPECT_NE(error_of("depth=\"infinite\"").find("depth=\"infinite\": expected a whole number"),
            std::string::npos);
  EXPECT_EQ(error_of("late_joiner_depth=\"8\""), "");
}

TEST(DdsQos, BuiltInDefaultsAreTheFastDdsProfile) {
  namespace fdds = eprosima::fastdds::dds;
  using eprosima::fastrtps::types::ReturnCode_t;
  const std::string file = std::string(BELIEFGUARD_QOS_DIR) + "/fastdds.xml";
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(factory->load_XML_profiles_file(file), ReturnCode_t::RETCODE_OK) << file;
  fdds::DomainParticipantQos pqos;
  ASSERT_EQ(factory->get_participant_qos_from_profile("beliefguard.participant.loopback", pqos),
            ReturnCode_t::RETCODE_OK);
  // Only to read the profiles: its own domain id, nothing is created on it.
  fdds::DomainParticipant* participant = factory->create_participant(55, pqos);
  ASSERT_NE(participant, nullptr);
  fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  ASSERT_NE(publisher, nullptr);
  ASSERT_NE(subscriber, nullptr);
  for (Topic t : kAllTopics) {
    SCOPED_TRACE(topic_name(t));
    const std::string name = short_name(t);
    fdds::DataWriterQos w;
    ASSERT_EQ(publisher->get_datawriter_qos_from_profile(name + ".writer", w),
              ReturnCode_t::RETCODE_OK);
    const fdds::DataWriterQos dw = detail::fastdds_default_writer_qos(t);
    EXPECT_EQ(dw.reliability().kind, w.reliability().kind);
    EXPECT_EQ(dw.durability().kind, w.durability().kind);
    EXPECT_EQ(dw.history().kind, w.history().kind);
    EXPECT_EQ(dw.history().depth, w.history().depth);
    EXPECT_EQ(dw.ownership().kind, w.ownership().kind);
    EXPECT_EQ(dw.liveliness().kind, w.liveliness().kind);
    EXPECT_EQ(dw.liveliness().lease_duration, w.liveliness().lease_duration);
    EXPECT_EQ(dw.liveliness().announcement_period, w.liveliness().announcement_period);
    EXPECT_EQ(dw.deadline().period, w.deadline().period);
    EXPECT_EQ(dw.publish_mode().kind, w.publish_mode().kind);
    EXPECT_EQ(dw.reliable_writer_qos().times.heartbeatPeriod,
              w.reliable_writer_qos().times.heartbeatPeriod);
    EXPECT_TRUE(dw == w) << "another writer QoS differs";

    fdds::DataReaderQos r;
    ASSERT_EQ(subscriber->get_datareader_qos_from_profile(name + ".reader", r),
              ReturnCode_t::RETCODE_OK);
    const fdds::DataReaderQos dr = detail::fastdds_default_reader_qos(t);
    EXPECT_EQ(dr.reliability().kind, r.reliability().kind);
    EXPECT_EQ(dr.durability().kind, r.durability().kind);
    EXPECT_EQ(dr.history().kind, r.history().kind);
    EXPECT_EQ(dr.history().depth, r.history().depth);
    EXPECT_EQ(dr.ownership().kind, r.ownership().kind);
    EXPECT_EQ(dr.liveliness().kind, r.liveliness().kind);
    EXPECT_EQ(dr.liveliness().lease_duration, r.liveliness().lease_duration);
    EXPECT_EQ(dr.deadline().period, r.deadline().period);
    EXPECT_TRUE(dr == r) << "another reader QoS differs";
  }
  EXPECT_EQ(participant->delete_contained_entities(), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(factory->delete_participant(participant), ReturnCode_t::RETCODE_OK);
}

// Without a qos_file the transport runs on those defaults (and the 4 MiB receive buffers): its own
// reader gets its writer's sample (same participant, so no discovery is needed in a bare
// namespace).
TEST(DdsQos, FastDdsRunsWithoutAQosFile) {
  TransportOptions o;
  o.domain = 56;
  o.participant_name = "test-defaults";
  auto t = make_transport("fastdds", o);
  t->subscribe(Topic::kStatus);
  t->publish(status(7));
  std::vector<StatusMsg> got;
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (got.empty() && std::chrono::steady_clock::now() < until) {
    t->wait(50ms);
    got = t->take<transport::StatusMsg>();
  }
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].data, status(7).data);
}

}  // namespace
}  // namespace beliefguard::transport
