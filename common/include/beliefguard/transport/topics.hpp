// Every topic of the service, declared once: its message type, its DDS names, whether receipt
// filters it by mission, and its QoS role. The transports, the receipt rules, the QoS defaults
// and the tests iterate over this table. Adding a topic: its entry here (the enum, the message
// list, the table row), its message and validate() (messages.hpp, transport_common.cpp), its
// .idl/.msg (idl/), its QoS profile entries (deploy/qos/) and its converters in each vendor folder.
#pragma once

#include <array>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <variant>
#include <vector>

#include "beliefguard/transport/messages.hpp"
#include "beliefguard/transport/ros_messages.hpp"

namespace beliefguard::transport {

/// ROS 2 naming: topic `rt/beliefguard/<name>`, type `beliefguard::msg::dds_::<Name>_`
/// (status: `rt/beliefguard/status` with type `std_msgs::msg::dds_::String_`). The last three are
/// views for ROS 2 tools in ROS 2's own types: the map and the interventions (rviz), and every
/// process's health on ROS 2's one `/diagnostics` topic.
enum class Topic {
  kSensing,
  kObservation,
  kBelief,
  kProposal,
  kCommand,
  kActuation,
  kStatus,
  kClock,
  kHeartbeat,
  kMap,
  kInterventions,
  kDiagnostics
};

/// The messages in Topic order: message i travels on Topic i.
template <typename... Msgs>
struct MessageList {
  static constexpr std::size_t size = sizeof...(Msgs);
};
using Messages = MessageList<SensingMsg,
                             ObservationMsg,
                             BeliefMsg,
                             ProposalMsg,
                             CommandMsg,
                             ActuationMsg,
                             StatusMsg,
                             ClockMsg,
                             HeartbeatMsg,
                             OccupancyGridMsg,
                             MarkerArrayMsg,
                             DiagnosticArrayMsg>;
constexpr std::size_t kTopicCount = Messages::size;

/// What a topic's QoS does beyond reliable delivery (deploy/qos/ and detail::default_qos).
enum class QosRole {
  kStream,      // volatile: only live readers get a sample
  kLatched,     // transient-local: a late joiner gets the writer's history
  kLatchedFew,  // transient-local, a late joiner gets the newest few (the clock: the open step)
  kOwned,       // transient-local, exclusive ownership with a lease and deadline (the belief)
  kNewest,      // transient-local, keep last 1: a newer sample replaces the older (the map)
};

struct TopicInfo {
  Topic topic;
  const char* name;        // "rt/beliefguard/belief"
  const char* short_name;  // "belief": the QoS profiles are keyed by it
  const char* type;        // "beliefguard::msg::dds_::Belief_"
  // Receipt drops another mission's samples. Not status (it has no mission) nor the control plane
  // (clock, heartbeat): the world must see a foreign heartbeat to refuse it, and the refused
  // process must hear the refusal; services::MissionGate judges those.
  bool mission_filtered;
  QosRole qos;
};

inline constexpr std::array<TopicInfo, kTopicCount> kTopics = {{
    {Topic::kSensing, "rt/beliefguard/sensing", "sensing", "beliefguard::msg::dds_::Sensing_", true,
     QosRole::kStream},
    {Topic::kObservation, "rt/beliefguard/observation", "observation",
     "beliefguard::msg::dds_::Observation_", true, QosRole::kStream},
    {Topic::kBelief, "rt/beliefguard/belief", "belief", "beliefguard::msg::dds_::Belief_", true,
     QosRole::kOwned},
    {Topic::kProposal, "rt/beliefguard/proposal", "proposal", "beliefguard::msg::dds_::Proposal_",
     true, QosRole::kStream},
    {Topic::kCommand, "rt/beliefguard/command", "command", "beliefguard::msg::dds_::Command_", true,
     QosRole::kLatched},
    {Topic::kActuation, "rt/beliefguard/actuation", "actuation",
     "beliefguard::msg::dds_::Actuation_", true, QosRole::kStream},
    {Topic::kStatus, "rt/beliefguard/status", "status", "std_msgs::msg::dds_::String_", false,
     QosRole::kLatched},
    {Topic::kClock, "rt/beliefguard/clock", "clock", "beliefguard::msg::dds_::Clock_", false,
     QosRole::kLatchedFew},
    {Topic::kHeartbeat, "rt/beliefguard/heartbeat", "heartbeat",
     "beliefguard::msg::dds_::Heartbeat_", false, QosRole::kStream},
    {Topic::kMap, "rt/beliefguard/map", "map", "nav_msgs::msg::dds_::OccupancyGrid_", false,
     QosRole::kNewest},
    // Every intervention reaches a live tool; a late one gets the newest few
    // (QosRole::kLatchedFew).
    {Topic::kInterventions, "rt/beliefguard/interventions", "interventions",
     "visualization_msgs::msg::dds_::MarkerArray_", false, QosRole::kLatchedFew},
    // ROS 2's /diagnostics: one topic for a whole system, so never under a mission's namespace.
    {Topic::kDiagnostics, "rt/diagnostics", "diagnostics",
     "diagnostic_msgs::msg::dds_::DiagnosticArray_", false, QosRole::kStream},
}};

/// Every topic, in Topic order.
inline constexpr std::array<Topic, kTopicCount> kAllTopics = [] {
  std::array<Topic, kTopicCount> out{};
  for (std::size_t i = 0; i < kTopicCount; ++i) out[i] = kTopics[i].topic;
  return out;
}();

constexpr std::size_t index_of(Topic t) { return static_cast<std::size_t>(t); }
constexpr const TopicInfo& info(Topic t) { return kTopics[index_of(t)]; }
constexpr const char* topic_name(Topic t) { return info(t).name; }  // "rt/beliefguard/belief"
constexpr const char* type_name(Topic t) { return info(t).type; }
constexpr const char* short_name(Topic t) { return info(t).short_name; }  // "belief"

namespace detail {
template <typename Msg, typename... Msgs>
constexpr std::size_t position_in(MessageList<Msgs...> /*list*/) {
  constexpr std::array<bool, sizeof...(Msgs)> same = {std::is_same_v<Msg, Msgs>...};
  for (std::size_t i = 0; i < same.size(); ++i)
    if (same[i]) return i;
  return sizeof...(Msgs);
}
template <typename List>
struct Rebind;
template <typename... Msgs>
struct Rebind<MessageList<Msgs...>> {
  using Ref = std::variant<const Msgs*...>;
  using Value = std::variant<Msgs...>;
  using Inbox = std::tuple<std::vector<Msgs>...>;
};
constexpr bool rows_in_topic_order() {
  for (std::size_t i = 0; i < kTopics.size(); ++i)
    if (index_of(kTopics[i].topic) != i) return false;
  return true;
}
static_assert(rows_in_topic_order(), "kTopics: row i must describe Topic i");
}  // namespace detail

/// The topic message `Msg` travels on (a compile error for a type not in Messages).
template <typename Msg>
constexpr Topic topic_of = [] {
  constexpr std::size_t i = detail::position_in<Msg>(Messages{});
  static_assert(i < kTopicCount, "not a message of the topic table");
  return static_cast<Topic>(i);
}();

/// One message of any topic, by reference: what a transport's write() receives.
using MessageRef = detail::Rebind<Messages>::Ref;
/// One message of any topic, held.
using OwnedMessage = detail::Rebind<Messages>::Value;
/// One vector per topic's message type, in Topic order.
using InboxTuple = detail::Rebind<Messages>::Inbox;

/// Calls `f.template operator()<Msg>()` for every message type, in Topic order.
template <typename F>
void for_each_message(F&& f) {
  [&]<typename... Msgs>(MessageList<Msgs...> /*list*/) {
    (f.template operator()<Msgs>(), ...);
  }(Messages{});
}

}  // namespace beliefguard::transport
