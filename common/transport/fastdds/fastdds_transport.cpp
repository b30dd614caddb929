// Fast DDS 2.9 behind the Transport interface: generated types (fastddsgen -typeros2), QoS from XML
// profiles, type information never announced (Cyclone 0.10 would not match otherwise), XCDR1 on the
// wire.
#include "fastdds/fastdds_transport.hpp"

#include <fastrtps/utils/IPLocator.h>

#include <array>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <functional>
#include <mutex>
#include <variant>

#include "beliefguard/transport/ros_names.hpp"
#include "deferred_calls.hpp"
#include "fastdds/fastdds_qos.hpp"
#include "fastdds_types/beliefguard/msg/ActuationPubSubTypes.h"
#include "fastdds_types/beliefguard/msg/BeliefPubSubTypes.h"
#include "fastdds_types/beliefguard/msg/ClockPubSubTypes.h"
#include "fastdds_types/beliefguard/msg/CommandPubSubTypes.h"
#include "fastdds_types/beliefguard/msg/HeartbeatPubSubTypes.h"
#include "fastdds_types/beliefguard/msg/ObservationPubSubTypes.h"
#include "fastdds_types/beliefguard/msg/ProposalPubSubTypes.h"
#include "fastdds_types/beliefguard/msg/SensingPubSubTypes.h"
#include "fastdds_types/diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "fastdds_types/nav_msgs/msg/OccupancyGridPubSubTypes.h"
#include "fastdds_types/std_msgs/msg/StringPubSubTypes.h"
#include "fastdds_types/visualization_msgs/msg/MarkerArrayPubSubTypes.h"
#include "qos_file.hpp"
#include "secure_options.hpp"

namespace beliefguard::transport {
namespace {

namespace fdds = eprosima::fastdds::dds;
using detail::TopicQos;
using eprosima::fastrtps::types::ReturnCode_t;

void check(const ReturnCode_t& rc, const std::string& what) {
  if (rc != ReturnCode_t::RETCODE_OK)
    throw TransportError("Fast DDS: " + what + " failed (code " + std::to_string(rc()) + ")");
}

template <typename T>
T* check_ptr(T* p, const std::string& what) {
  if (p == nullptr) throw TransportError("Fast DDS: " + what + " failed");
  return p;
}

// ---- conversions between the plain messages and the generated types

template <typename Dds, typename Msg>
void readings_to_dds(const Msg& m, Dds& d) {
  d.step(m.step);
  d.agent(m.agent);
  d.mission(m.mission);
  d.kind(static_cast<std::uint8_t>(m.kind));
  d.observation(m.observation);
  d.position_reading(m.position_reading);
  d.sample_cells(m.sample_cells);
  d.sample_positive(m.sample_positive);
  d.habitability_cells(m.habitability_cells);
  d.habitability_positive(m.habitability_positive);
}

template <typename Msg, typename Dds>
Msg readings_from_dds(Dds& d) {
  Msg m;
  m.step = d.step();
  m.agent = d.agent();
  m.mission = d.mission();
  // Any byte: validate() rejects a kind other than 0 and 1.
  m.kind = static_cast<ObservationKind>(d.kind());
  m.observation = d.observation();
  m.position_reading = d.position_reading();
  m.sample_cells = std::move(d.sample_cells());
  m.sample_positive = std::move(d.sample_positive());
  m.habitability_cells = std::move(d.habitability_cells());
  m.habitability_positive = std::move(d.habitability_positive());
  return m;
}

void to_dds(const SensingMsg& m, beliefguard::msg::Sensing& d) { readings_to_dds(m, d); }
void to_dds(const ObservationMsg& m, beliefguard::msg::Observation& d) { readings_to_dds(m, d); }
SensingMsg from_dds(beliefguard::msg::Sensing& d) { return readings_from_dds<SensingMsg>(d); }
ObservationMsg from_dds(beliefguard::msg::Observation& d) {
  return readings_from_dds<ObservationMsg>(d);
}

void to_dds(const BeliefMsg& m, beliefguard::msg::Belief& d) {
  d.step(m.step);
  d.mission(m.mission);
  d.last_command(m.last_command);
  d.replica(m.replica);
  d.cells(m.cells);
  d.robots(m.robots);
  d.values(m.values);
  d.digest(m.digest);
}
BeliefMsg from_dds(beliefguard::msg::Belief& d) {
  BeliefMsg m;
  m.step = d.step();
  m.mission = d.mission();
  m.last_command = d.last_command();
  m.replica = d.replica();
  m.cells = d.cells();
  m.robots = d.robots();
  m.values = std::move(d.values());
  m.digest = d.digest();
  return m;
}

void to_dds(const ProposalMsg& m, beliefguard::msg::Proposal& d) {
  d.step(m.step);
  d.mission(m.mission);
  d.joint_action(m.joint_action);
  d.source(m.source);
}
ProposalMsg from_dds(beliefguard::msg::Proposal& d) {
  ProposalMsg m;
  m.step = d.step();
  m.mission = d.mission();
  m.joint_action = d.joint_action();
  m.source = std::move(d.source());
  return m;
}

void to_dds(const CommandMsg& m, beliefguard::msg::Command& d) {
  d.step(m.step);
  d.mission(m.mission);
  d.joint_action(m.joint_action);
  d.local_actions(m.local_actions);
  d.proposed(m.proposed);
  d.h(m.h);
  d.margin(m.margin);
  d.filtered(m.filtered);
  d.feasible(m.feasible);
  d.fallback(m.fallback);
  d.reason(m.reason);
}
CommandMsg from_dds(beliefguard::msg::Command& d) {
  CommandMsg m;
  m.step = d.step();
  m.mission = d.mission();
  m.joint_action = d.joint_action();
  m.local_actions = std::move(d.local_actions());
  m.proposed = d.proposed();
  m.h = d.h();
  m.margin = d.margin();
  m.filtered = d.filtered();
  m.feasible = d.feasible();
  m.fallback = d.fallback();
  m.reason = std::move(d.reason());
  return m;
}

void to_dds(const ActuationMsg& m, beliefguard::msg::Actuation& d) {
  d.step(m.step);
  d.mission(m.mission);
  d.agent(m.agent);
  d.action(m.action);
  d.incarnation(m.incarnation);
}
ActuationMsg from_dds(beliefguard::msg::Actuation& d) {
  ActuationMsg m;
  m.step = d.step();
  m.mission = d.mission();
  m.agent = d.agent();
  m.action = d.action();
  m.incarnation = d.incarnation();
  return m;
}

void to_dds(const StatusMsg& m, std_msgs::msg::String& d) { d.data(m.data); }
StatusMsg from_dds(std_msgs::msg::String& d) { return StatusMsg{std::move(d.data())}; }

void to_dds(const ClockMsg& m, beliefguard::msg::Clock& d) {
  d.mission(m.mission);
  d.event(static_cast<std::uint8_t>(m.event));
  d.step(m.step);
  d.outcome(static_cast<std::uint8_t>(m.outcome));
  d.process(m.process);
  d.theirs(m.theirs);
  d.agent_incarnations(m.agent_incarnations);
}
ClockMsg from_dds(beliefguard::msg::Clock& d) {
  ClockMsg m;
  m.mission = d.mission();
  m.event = static_cast<ClockEvent>(d.event());
  m.step = d.step();
  m.outcome = static_cast<ClockOutcome>(d.outcome());
  m.process = std::move(d.process());
  m.theirs = d.theirs();
  m.agent_incarnations = std::move(d.agent_incarnations());
  return m;
}

void to_dds(const HeartbeatMsg& m, beliefguard::msg::Heartbeat& d) {
  d.mission(m.mission);
  d.process(m.process);
  d.state(static_cast<std::uint8_t>(m.state));
  d.incarnation(m.incarnation);
}
HeartbeatMsg from_dds(beliefguard::msg::Heartbeat& d) {
  HeartbeatMsg m;
  m.mission = d.mission();
  m.process = std::move(d.process());
  m.state = static_cast<HeartbeatState>(d.state());
  m.incarnation = d.incarnation();
  return m;
}

// ROS 2's own types (ros_messages.hpp): one pair of functions per type, nested as the types are.

template <typename Dds>
void time_to_dds(const ros::Time& m, Dds& d) {
  d.sec(m.sec);
  d.nanosec(m.nanosec);
}
template <typename Dds>
ros::Time time_from_dds(const Dds& d) {
  return {d.sec(), d.nanosec()};
}
void to_dds(const ros::Header& m, std_msgs::msg::Header& d) {
  time_to_dds(m.stamp, d.stamp());
  d.frame_id(m.frame_id);
}
ros::Header from_dds(const std_msgs::msg::Header& d) {
  return {time_from_dds(d.stamp()), d.frame_id()};
}
template <typename Dds>
void xyz_to_dds(const auto& m, Dds& d) {
  d.x(m.x);
  d.y(m.y);
  d.z(m.z);
}
template <typename Msg, typename Dds>
Msg xyz_from_dds(const Dds& d) {
  Msg m;
  m.x = d.x();
  m.y = d.y();
  m.z = d.z();
  return m;
}
void to_dds(const ros::Pose& m, geometry_msgs::msg::Pose& d) {
  xyz_to_dds(m.position, d.position());
  xyz_to_dds(m.orientation, d.orientation());
  d.orientation().w(m.orientation.w);
}
ros::Pose from_dds(const geometry_msgs::msg::Pose& d) {
  ros::Pose m;
  m.position = xyz_from_dds<ros::Point>(d.position());
  m.orientation = xyz_from_dds<ros::Quaternion>(d.orientation());
  m.orientation.w = d.orientation().w();
  return m;
}
void to_dds(const ros::ColorRGBA& m, std_msgs::msg::ColorRGBA& d) {
  d.r(m.r);
  d.g(m.g);
  d.b(m.b);
  d.a(m.a);
}
ros::ColorRGBA from_dds(const std_msgs::msg::ColorRGBA& d) { return {d.r(), d.g(), d.b(), d.a()}; }

void to_dds(const OccupancyGridMsg& m, nav_msgs::msg::OccupancyGrid& d) {
  to_dds(m.header, d.header());
  nav_msgs::msg::MapMetaData& info = d.info();
  time_to_dds(m.info.map_load_time, info.map_load_time());
  info.resolution(m.info.resolution);
  info.width(m.info.width);
  info.height(m.info.height);
  to_dds(m.info.origin, info.origin());
  d.data(m.data);
}
OccupancyGridMsg from_dds(nav_msgs::msg::OccupancyGrid& d) {
  OccupancyGridMsg m;
  m.header = from_dds(d.header());
  const nav_msgs::msg::MapMetaData& info = d.info();
  m.info.map_load_time = time_from_dds(info.map_load_time());
  m.info.resolution = info.resolution();
  m.info.width = info.width();
  m.info.height = info.height();
  m.info.origin = from_dds(info.origin());
  m.data = std::move(d.data());
  return m;
}

void to_dds(const ros::Marker& m, visualization_msgs::msg::Marker& d) {
  to_dds(m.header, d.header());
  d.ns(m.ns);
  d.id(m.id);
  d.type(m.type);
  d.action(m.action);
  to_dds(m.pose, d.pose());
  xyz_to_dds(m.scale, d.scale());
  to_dds(m.color, d.color());
  time_to_dds(ros::Time{m.lifetime.sec, m.lifetime.nanosec}, d.lifetime());
  d.frame_locked(m.frame_locked);
  d.points().resize(m.points.size());
  for (std::size_t i = 0; i < m.points.size(); ++i) xyz_to_dds(m.points[i], d.points()[i]);
  d.colors().resize(m.colors.size());
  for (std::size_t i = 0; i < m.colors.size(); ++i) to_dds(m.colors[i], d.colors()[i]);
  d.texture_resource(m.texture_resource);
  to_dds(m.texture.header, d.texture().header());
  d.texture().format(m.texture.format);
  d.texture().data(m.texture.data);
  d.uv_coordinates().resize(m.uv_coordinates.size());
  for (std::size_t i = 0; i < m.uv_coordinates.size(); ++i) {
    d.uv_coordinates()[i].u(m.uv_coordinates[i].u);
    d.uv_coordinates()[i].v(m.uv_coordinates[i].v);
  }
  d.text(m.text);
  d.mesh_resource(m.mesh_resource);
  d.mesh_file().filename(m.mesh_file.filename);
  d.mesh_file().data(m.mesh_file.data);
  d.mesh_use_embedded_materials(m.mesh_use_embedded_materials);
}
ros::Marker from_dds(const visualization_msgs::msg::Marker& d) {
  ros::Marker m;
  m.header = from_dds(d.header());
  m.ns = d.ns();
  m.id = d.id();
  m.type = d.type();
  m.action = d.action();
  m.pose = from_dds(d.pose());
  m.scale = xyz_from_dds<ros::Vector3>(d.scale());
  m.color = from_dds(d.color());
  const ros::Time lifetime = time_from_dds(d.lifetime());
  m.lifetime = {lifetime.sec, lifetime.nanosec};
  m.frame_locked = d.frame_locked();
  for (const geometry_msgs::msg::Point& p : d.points())
    m.points.push_back(xyz_from_dds<ros::Point>(p));
  for (const std_msgs::msg::ColorRGBA& c : d.colors()) m.colors.push_back(from_dds(c));
  m.texture_resource = d.texture_resource();
  m.texture.header = from_dds(d.texture().header());
  m.texture.format = d.texture().format();
  m.texture.data = d.texture().data();
  for (const visualization_msgs::msg::UVCoordinate& uv : d.uv_coordinates())
    m.uv_coordinates.push_back({uv.u(), uv.v()});
  m.text = d.text();
  m.mesh_resource = d.mesh_resource();
  m.mesh_file.filename = d.mesh_file().filename();
  m.mesh_file.data = d.mesh_file().data();
  m.mesh_use_embedded_materials = d.mesh_use_embedded_materials();
  return m;
}
void to_dds(const MarkerArrayMsg& m, visualization_msgs::msg::MarkerArray& d) {
  d.markers().resize(m.markers.size());
  for (std::size_t i = 0; i < m.markers.size(); ++i) to_dds(m.markers[i], d.markers()[i]);
}
MarkerArrayMsg from_dds(visualization_msgs::msg::MarkerArray& d) {
  MarkerArrayMsg m;
  for (const visualization_msgs::msg::Marker& marker : d.markers())
    m.markers.push_back(from_dds(marker));
  return m;
}

void to_dds(const DiagnosticArrayMsg& m, diagnostic_msgs::msg::DiagnosticArray& d) {
  to_dds(m.header, d.header());
  d.status().resize(m.status.size());
  for (std::size_t i = 0; i < m.status.size(); ++i) {
    const ros::DiagnosticStatus& s = m.status[i];
    diagnostic_msgs::msg::DiagnosticStatus& ds = d.status()[i];
    ds.level(s.level);
    ds.name(s.name);
    ds.message(s.message);
    ds.hardware_id(s.hardware_id);
    ds.values().resize(s.values.size());
    for (std::size_t k = 0; k < s.values.size(); ++k) {
      ds.values()[k].key(s.values[k].key);
      ds.values()[k].value(s.values[k].value);
    }
  }
}
DiagnosticArrayMsg from_dds(diagnostic_msgs::msg::DiagnosticArray& d) {
  DiagnosticArrayMsg m;
  m.header = from_dds(d.header());
  for (const diagnostic_msgs::msg::DiagnosticStatus& ds : d.status()) {
    ros::DiagnosticStatus s;
    s.level = ds.level();
    s.name = ds.name();
    s.message = ds.message();
    s.hardware_id = ds.hardware_id();
    for (const diagnostic_msgs::msg::KeyValue& kv : ds.values())
      s.values.push_back({kv.key(), kv.value()});
    m.status.push_back(std::move(s));
  }
  return m;
}

// ---- the vendor types of each topic of the table (topics.hpp): the generated type and its
// type support

template <typename Msg>
struct FastTypes;
template <>
struct FastTypes<SensingMsg> {
  using Dds = beliefguard::msg::Sensing;
  using PubSub = beliefguard::msg::SensingPubSubType;
};
template <>
struct FastTypes<ObservationMsg> {
  using Dds = beliefguard::msg::Observation;
  using PubSub = beliefguard::msg::ObservationPubSubType;
};
template <>
struct FastTypes<BeliefMsg> {
  using Dds = beliefguard::msg::Belief;
  using PubSub = beliefguard::msg::BeliefPubSubType;
};
template <>
struct FastTypes<ProposalMsg> {
  using Dds = beliefguard::msg::Proposal;
  using PubSub = beliefguard::msg::ProposalPubSubType;
};
template <>
struct FastTypes<CommandMsg> {
  using Dds = beliefguard::msg::Command;
  using PubSub = beliefguard::msg::CommandPubSubType;
};
template <>
struct FastTypes<ActuationMsg> {
  using Dds = beliefguard::msg::Actuation;
  using PubSub = beliefguard::msg::ActuationPubSubType;
};
template <>
struct FastTypes<StatusMsg> {
  using Dds = std_msgs::msg::String;
  using PubSub = std_msgs::msg::StringPubSubType;
};
template <>
struct FastTypes<ClockMsg> {
  using Dds = beliefguard::msg::Clock;
  using PubSub = beliefguard::msg::ClockPubSubType;
};
template <>
struct FastTypes<HeartbeatMsg> {
  using Dds = beliefguard::msg::Heartbeat;
  using PubSub = beliefguard::msg::HeartbeatPubSubType;
};
template <>
struct FastTypes<OccupancyGridMsg> {
  using Dds = nav_msgs::msg::OccupancyGrid;
  using PubSub = nav_msgs::msg::OccupancyGridPubSubType;
};
template <>
struct FastTypes<MarkerArrayMsg> {
  using Dds = visualization_msgs::msg::MarkerArray;
  using PubSub = visualization_msgs::msg::MarkerArrayPubSubType;
};
template <>
struct FastTypes<DiagnosticArrayMsg> {
  using Dds = diagnostic_msgs::msg::DiagnosticArray;
  using PubSub = diagnostic_msgs::msg::DiagnosticArrayPubSubType;
};

// ---- QoS

eprosima::fastrtps::Duration_t duration_of(std::int64_t ms) {
  if (ms == detail::kInfinite) return eprosima::fastrtps::c_TimeInfinite;
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ms / 1000),
                                        static_cast<std::uint32_t>((ms % 1000) * 1000000));
}

// Used only without a profile file: the same table the Cyclone transport uses, so both vendors
// agree.
template <typename Qos>
void apply_common(const TopicQos& q, Qos& qos) {
  qos.reliability().kind =
      q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind =
      q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = q.keep_all ? fdds::KEEP_ALL_HISTORY_QOS : fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = q.depth;
  qos.ownership().kind = q.exclusive ? fdds::EXCLUSIVE_OWNERSHIP_QOS : fdds::SHARED_OWNERSHIP_QOS;
}

}  // namespace

namespace detail {

fdds::DataWriterQos fastdds_default_writer_qos(Topic t) {
  TopicQos q = default_qos(t);
  // Fast DDS hands the belief topic over on the missed deadline, so its writers keep the 1 s lease.
  if (t == Topic::kBelief) q.lease_ms = 1000;
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  apply_common(q, qos);
  qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = duration_of(q.lease_ms);
  if (q.lease_ms != kInfinite) qos.liveliness().announcement_period = duration_of(q.lease_ms / 2);
  qos.deadline().period = duration_of(q.deadline_ms);
  qos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  // A lost sample is repaired after the writer's next heartbeat: 100 ms, not the default 3 s
  // (fastdds.xml).
  qos.reliable_writer_qos().times.heartbeatPeriod = duration_of(100);
  return qos;
}

fdds::DataReaderQos fastdds_default_reader_qos(Topic t) {
  const TopicQos q = default_qos(t);
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  apply_common(q, qos);
  qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = duration_of(q.reader_lease_ms);
  qos.deadline().period = duration_of(q.reader_deadline_ms);
  return qos;
}

}  // namespace detail

namespace {

// ---- the transport

/// Receives for one topic on Fast DDS's listener thread; nothing may escape it.
class ReaderListener final : public fdds::DataReaderListener {
 public:
  using Drain = void (*)(fdds::DataReader*, Inboxes&);
  ReaderListener(Topic topic, Inboxes& inboxes, Drain drain)
      : topic_(topic), inboxes_(inboxes), drain_(drain) {}

  void on_data_available(fdds::DataReader* reader) override {
    try {
      drain_(reader, inboxes_);
    } catch (...) {
      // Out of memory while copying a sample: drop it; the step logic sees a missing input and
      // falls back.
    }
    inboxes_.delivered();
  }

  void on_liveliness_changed(fdds::DataReader* /*reader*/,
                             const fdds::LivelinessChangedStatus& status) override {
    try {
      inboxes_.set_alive_writers(topic_, status.alive_count);
    } catch (...) {
    }
  }

  void on_subscription_matched(fdds::DataReader* /*reader*/,
                               const fdds::SubscriptionMatchedStatus& status) override {
    try {
      inboxes_.set_matched_writers(topic_, status.current_count);
    } catch (...) {
    }
  }

 private:
  Topic topic_;
  Inboxes& inboxes_;
  Drain drain_;
};

// A sample's publication handle is its writer's GUID: the participant's prefix first.
template <typename Msg>
void drain(fdds::DataReader* reader, Inboxes& inboxes) {
  typename FastTypes<Msg>::Dds data;
  fdds::SampleInfo info;
  while (reader->take_next_sample(&data, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    ParticipantKey writer{};
    for (std::size_t i = 0; i < writer.size(); ++i) writer[i] = info.publication_handle.value[i];
    auto m = from_dds(data);
    if constexpr (Stamped<decltype(m)>) m.stamp = time_from_dds(data.stamp());
    inboxes.deliver(std::move(m), &writer);
  }
}

struct Endpoint {
  fdds::TypeSupport type;
  fdds::Topic* topic = nullptr;
  fdds::DataWriterQos writer_qos;
  fdds::DataWriter* writer = nullptr;  // nullptr after withdraw(), until the next publish
  fdds::DataReader* reader = nullptr;
  std::unique_ptr<ReaderListener> listener;
  ReaderListener::Drain drain = nullptr;
};

/// Deletes everything the participant created, then the participant (Fast DDS refuses otherwise).
struct ParticipantDeleter {
  void operator()(fdds::DomainParticipant* p) const {
    p->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
  }
};

/// Discovery by unicast only: the peers' well-known ports (participant ids 0..maxInitialPeersRange
/// of the transport, port 0 = all of them) and a unicast metatraffic locator, so no multicast group
/// is joined.
void use_unicast_peers(const std::vector<std::string>& peers, fdds::DomainParticipantQos& pqos) {
  namespace rtps = eprosima::fastrtps::rtps;
  auto& builtin = pqos.wire_protocol().builtin;
  builtin.initialPeersList.clear();
  for (const std::string& p : peers) {
    rtps::Locator_t peer;
    peer.kind = LOCATOR_KIND_UDPv4;
    rtps::IPLocator::setIPv4(peer, p);
    builtin.initialPeersList.push_back(peer);
  }
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  // any address, port 0: Fast DDS fills in the participant's well-known unicast port
  rtps::Locator_t any;
  any.kind = LOCATOR_KIND_UDPv4;
  builtin.metatrafficUnicastLocatorList.push_back(any);
}

// The builtin DDS Security plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC) on the mission's
// files; Fast DDS reads only file:// followed by an absolute path.
void use_security(const SecureParticipant& s, fdds::DomainParticipantQos& pqos) {
  auto& p = pqos.properties().properties();
  const auto file = [](const std::string& path) { return "file://" + path; };
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(s.identity_ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(s.identity_certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(s.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file(s.identity_ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(s.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(s.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

class FastDdsTransport final : public Transport {
 public:
  explicit FastDdsTransport(const TransportOptions& options)
      : options_(options), inboxes_(options.mission, 0, detail::secure_writers(options)) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos pqos = fdds::PARTICIPANT_QOS_DEFAULT;
    use_profiles_ = !options.qos_file.empty();
    if (use_profiles_) {
      // Loading the same file again (a second transport in this process) is accepted by Fast DDS.
      check(factory->load_XML_profiles_file(options.qos_file),
            "loading the QoS profiles " + options.qos_file);
      const std::string profile =
          options.loopback ? "beliefguard.participant.loopback" : "beliefguard.participant";
      check(factory->get_participant_qos_from_profile(profile, pqos),
            "participant profile \"" + profile + "\" in " + options.qos_file);
    } else if (options.loopback) {
      throw TransportError(
          "Fast DDS: loopback needs a qos_file with the beliefguard.participant.loopback profile");
    } else {
      // As fastdds.xml's transports: 4 MiB receive buffers, so a late joiner's history burst is not
      // dropped.
      pqos.transport().listen_socket_buffer_size = 4u << 20;
    }
    detail::check_peers(options.peers, options.loopback);
    if (!options.peers.empty()) use_unicast_peers(options.peers, pqos);
    pqos.name(options.participant_name);
    fdds::PublisherQos publisher_qos = fdds::PUBLISHER_QOS_DEFAULT;
    fdds::SubscriberQos subscriber_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
    if (options.security) {
      use_security(*options.security, pqos);
      publisher_qos.partition().push_back(options.security->partition().c_str());
      subscriber_qos.partition().push_back(detail::kAnyPartition);
    }
    participant_.reset(
        check_ptr(factory->create_participant(static_cast<fdds::DomainId_t>(options.domain), pqos),
                  options.security
                      ? "creating the secure participant (" + detail::security_files(options) + ")"
                      : std::string("creating the participant")));
    publisher_ = check_ptr(participant_->create_publisher(publisher_qos), "creating the publisher");
    subscriber_ =
        check_ptr(participant_->create_subscriber(subscriber_qos), "creating the subscriber");

    for_each_message([this]<typename Msg>() { add<Msg>(); });
  }

  ~FastDdsTransport() override {
    // Readers go before their listeners: no callback can then reach a destroyed listener or inbox.
    for (Endpoint& e : endpoints_)
      if (e.reader != nullptr) e.reader->set_listener(nullptr);
    participant_.reset();
  }

  FastDdsTransport(const FastDdsTransport&) = delete;
  FastDdsTransport& operator=(const FastDdsTransport&) = delete;

  void subscribe(Topic t) override {
    const std::lock_guard<std::mutex> lock(subscribe_mutex_);
    detail::check_may_read(options_, t);
    Endpoint& e = endpoints_[index_of(t)];
    if (e.reader != nullptr) return;
    fdds::DataReaderQos qos;
    if (use_profiles_) {
      const std::string profile = std::string(short_name(t)) + ".reader";
      check(subscriber_->get_datareader_qos_from_profile(profile, qos),
            "reader profile \"" + profile + "\" in " + options_.qos_file);
    } else {
      qos = detail::fastdds_default_reader_qos(t);
    }
    // XCDR1 is what both vendors' @final types agree on (docs/design.md §4); not a tunable, so not
    // in the profile.
    qos.type_consistency().representation.m_value = {fdds::XCDR_DATA_REPRESENTATION};
    e.listener = std::make_unique<ReaderListener>(t, inboxes_, e.drain);
    e.reader = check_ptr(
        subscriber_->create_datareader(e.topic, qos, e.listener.get(), fdds::StatusMask::all()),
        std::string("creating the reader of ") + topic_name(t));
  }

  void resubscribe(Topic t) override {
    // Deleting a reader waits for the receive thread's message processing, which may be this
    // thread's.
    if (deferred_.defer_resubscribe(t, inboxes_)) return;
    {
      const std::lock_guard<std::mutex> lock(subscribe_mutex_);
      Endpoint& e = endpoints_[index_of(t)];
      if (e.reader == nullptr) return;
      e.reader->set_listener(nullptr);
      check(subscriber_->delete_datareader(e.reader),
            std::string("deleting the reader of ") + topic_name(t));
      e.reader = nullptr;
      inboxes_.set_matched_writers(t, 0);
    }
    subscribe(t);
  }

  // Not deleted: Fast DDS readers move ownership on the owner's missed deadline (500 ms in the
  // profiles) once it stops publishing, and deleting the owner's writer once left a Fast DDS 2.9
  // reader on the deleted writer for good (1 run in ~14 under ASan). The caller stops publishing;
  // that is the hand-over.
  void withdraw(Topic t) override { static_cast<void>(t); }

  std::string vendor() const override { return kFastDdsName; }
  bool set_arrival_hook(std::function<void()> hook) override {
    inboxes_.set_arrival_hook(std::move(hook));
    return true;
  }

  void run_deferred() override {
    const detail::DeferredCalls::Due due = deferred_.take();
    for (const Topic t : kAllTopics)
      if (due.resubscribe[index_of(t)]) resubscribe(t);
  }

 protected:
  void write(MessageRef m) override {
    std::visit([this](const auto* msg) { write_sample(*msg); }, m);
  }
  Inboxes& inboxes() const override { return inboxes_; }

 private:
  template <typename Msg>
  void add() {
    constexpr Topic t = topic_of<Msg>;
    // A secure participant's permissions name only its role's topics: it creates no others.
    if (!detail::may_use(options_, t)) return;
    Endpoint& e = endpoints_[index_of(t)];
    e.type.reset(new typename FastTypes<Msg>::PubSub());
    // Announcing TypeObject/TypeInformation makes Cyclone 0.10 try type resolution and not match.
    e.type->auto_fill_type_information(false);
    e.type->auto_fill_type_object(false);
    check(e.type.register_type(participant_.get()), std::string("registering ") + type_name(t));
    e.topic = check_ptr(participant_->create_topic(dds_topic_name(t, options_.ros_namespace),
                                                   e.type.get_type_name(), fdds::TOPIC_QOS_DEFAULT),
                        std::string("creating the topic ") + topic_name(t));
    e.drain = &drain<Msg>;

    fdds::DataWriterQos qos;
    if (use_profiles_) {
      const std::string profile = std::string(short_name(t)) + ".writer";
      check(publisher_->get_datawriter_qos_from_profile(profile, qos),
            "writer profile \"" + profile + "\" in " + options_.qos_file);
    } else {
      qos = detail::fastdds_default_writer_qos(t);
    }
    qos.representation().m_value = {fdds::XCDR_DATA_REPRESENTATION};
    if (t == Topic::kBelief) qos.ownership_strength().value = options_.belief_strength;
    e.writer_qos = qos;
    if (detail::may_publish(options_, t)) create_writer(t);
  }

  void create_writer(Topic t) {
    Endpoint& e = endpoints_[index_of(t)];
    e.writer = check_ptr(publisher_->create_datawriter(e.topic, e.writer_qos),
                         std::string("creating the writer of ") + topic_name(t));
  }

  template <typename Msg>
  void write_sample(const Msg& m) {
    constexpr Topic t = topic_of<Msg>;
    typename FastTypes<Msg>::Dds d;
    to_dds(m, d);
    if constexpr (Stamped<Msg>) time_to_dds(stamp_to_write(m.stamp), d.stamp());
    if (endpoints_[index_of(t)].writer == nullptr) {
      detail::check_may_publish(options_, t);
      create_writer(t);
    }
    if (!endpoints_[index_of(t)].writer->write(&d))
      throw TransportError(std::string("Fast DDS: writing to ") + topic_name(t) + " failed");
  }

  TransportOptions options_;
  bool use_profiles_ = false;
  // before the participant: destroyed after it, when no callback can run any more
  mutable Inboxes inboxes_;
  std::array<Endpoint, kTopicCount> endpoints_;
  detail::DeferredCalls deferred_;
  std::unique_ptr<fdds::DomainParticipant, ParticipantDeleter> participant_;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::mutex subscribe_mutex_;
};

}  // namespace

std::unique_ptr<Transport> make_fastdds_transport(const TransportOptions& options) {
  return std::make_unique<FastDdsTransport>(options);
}

}  // namespace beliefguard::transport
