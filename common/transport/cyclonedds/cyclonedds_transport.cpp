// Cyclone DDS 0.10 (C API) behind the Transport interface: idlc-generated types named like
// fastddsgen -typeros2's, configuration and per-topic QoS from the Cyclone profile file, XCDR1 on
// the wire, RAII over entity handles.
#include "cyclonedds/cyclonedds_transport.hpp"

#include <dds/dds.h>

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <type_traits>
#include <variant>

#include "beliefguard/transport/ros_names.hpp"
#include "cyclonedds_types/beliefguard/msg/Actuation.h"
#include "cyclonedds_types/beliefguard/msg/Belief.h"
#include "cyclonedds_types/beliefguard/msg/Clock.h"
#include "cyclonedds_types/beliefguard/msg/Command.h"
#include "cyclonedds_types/beliefguard/msg/Heartbeat.h"
#include "cyclonedds_types/beliefguard/msg/Observation.h"
#include "cyclonedds_types/beliefguard/msg/Proposal.h"
#include "cyclonedds_types/beliefguard/msg/Sensing.h"
#include "cyclonedds_types/diagnostic_msgs/msg/DiagnosticArray.h"
#include "cyclonedds_types/nav_msgs/msg/OccupancyGrid.h"
#include "cyclonedds_types/std_msgs/msg/String.h"
#include "cyclonedds_types/visualization_msgs/msg/MarkerArray.h"
#include "deferred_calls.hpp"
#include "qos_file.hpp"
#include "secure_options.hpp"

namespace beliefguard::transport {
namespace {

using detail::TopicQos;

dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) throw TransportError("Cyclone DDS: " + what + " failed: " + dds_strretcode(e));
  return e;
}

/// Owns one entity handle; deleting a participant deletes its children (and waits for their
/// listeners).
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t e) : e_(e) {}
  ~Entity() {
    if (e_ > 0) dds_delete(e_);
  }
  Entity(Entity&& o) noexcept : e_(o.e_) { o.e_ = 0; }
  Entity& operator=(Entity&& o) noexcept {
    std::swap(e_, o.e_);
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  dds_entity_t get() const { return e_; }

 private:
  dds_entity_t e_ = 0;
};

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

struct ListenerDeleter {
  void operator()(dds_listener_t* l) const { dds_delete_listener(l); }
};

/// Domains are per process in Cyclone: the first transport on a domain id creates it with the
/// profile's configuration, later ones share it, and the last one out deletes it.
class DomainLease {
 public:
  DomainLease(std::uint32_t domain, const std::string& config) : domain_(domain) {
    const std::lock_guard<std::mutex> lock(mutex());
    Shared& s = registry()[domain_];
    if (s.users == 0 && !config.empty())
      s.handle = check(dds_create_domain(domain_, config.c_str()),
                       "creating domain " + std::to_string(domain_));
    ++s.users;
  }
  ~DomainLease() {
    const std::lock_guard<std::mutex> lock(mutex());
    Shared& s = registry()[domain_];
    if (--s.users == 0) {
      if (s.handle > 0) dds_delete(s.handle);
      registry().erase(domain_);
    }
  }
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;

 private:
  struct Shared {
    dds_entity_t handle = 0;
    int users = 0;
  };
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static std::map<std::uint32_t, Shared>& registry() {
    static std::map<std::uint32_t, Shared> r;
    return r;
  }
  std::uint32_t domain_;
};

// ---- conversions: the C types borrow the C++ buffers for writing (no copy), and are copied out on
// taking ------

template <typename Seq, typename T>
Seq borrow(const std::vector<T>& v) {
  Seq s{};
  s._maximum = static_cast<std::uint32_t>(v.size());
  s._length = static_cast<std::uint32_t>(v.size());
  s._buffer = const_cast<T*>(v.data());  // dds_write only reads it
  s._release = false;
  return s;
}

template <typename T, typename Seq>
std::vector<T> copy_out(const Seq& s) {
  if (s._buffer == nullptr) return {};
  return std::vector<T>(s._buffer, s._buffer + s._length);
}

char* borrow(const std::string& s) { return const_cast<char*>(s.c_str()); }
std::string copy_out(const char* s) { return s == nullptr ? std::string() : std::string(s); }

template <typename C, typename Msg>
C readings_to_c(const Msg& m) {
  C c{};
  c.step = m.step;
  c.agent = m.agent;
  c.mission = m.mission;
  c.kind = static_cast<std::uint8_t>(m.kind);
  c.observation = m.observation;
  c.position_reading = m.position_reading;
  c.sample_cells = borrow<dds_sequence_uint32>(m.sample_cells);
  c.sample_positive = borrow<dds_sequence_uint8>(m.sample_positive);
  c.habitability_cells = borrow<dds_sequence_uint32>(m.habitability_cells);
  c.habitability_positive = borrow<dds_sequence_uint8>(m.habitability_positive);
  return c;
}

template <typename Msg, typename C>
Msg readings_from_c(const C& c) {
  Msg m;
  m.step = c.step;
  m.agent = c.agent;
  m.mission = c.mission;
  // Any byte: validate() rejects a kind other than 0 and 1.
  m.kind = static_cast<ObservationKind>(c.kind);
  m.observation = c.observation;
  m.position_reading = c.position_reading;
  m.sample_cells = copy_out<std::uint32_t>(c.sample_cells);
  m.sample_positive = copy_out<std::uint8_t>(c.sample_positive);
  m.habitability_cells = copy_out<std::uint32_t>(c.habitability_cells);
  m.habitability_positive = copy_out<std::uint8_t>(c.habitability_positive);
  return m;
}

beliefguard_msg_dds__Sensing_ to_c(const SensingMsg& m) {
  return readings_to_c<beliefguard_msg_dds__Sensing_>(m);
}
beliefguard_msg_dds__Observation_ to_c(const ObservationMsg& m) {
  return readings_to_c<beliefguard_msg_dds__Observation_>(m);
}
SensingMsg from_c(const beliefguard_msg_dds__Sensing_& c) { return readings_from_c<SensingMsg>(c); }
ObservationMsg from_c(const beliefguard_msg_dds__Observation_& c) {
  return readings_from_c<ObservationMsg>(c);
}

beliefguard_msg_dds__Belief_ to_c(const BeliefMsg& m) {
  beliefguard_msg_dds__Belief_ c{};
  c.step = m.step;
  c.mission = m.mission;
  c.last_command = m.last_command;
  c.replica = m.replica;
  c.cells = m.cells;
  c.robots = m.robots;
  c.values = borrow<dds_sequence_double>(m.values);
  c.digest = m.digest;
  return c;
}
BeliefMsg from_c(const beliefguard_msg_dds__Belief_& c) {
  BeliefMsg m;
  m.step = c.step;
  m.mission = c.mission;
  m.last_command = c.last_command;
  m.replica = c.replica;
  m.cells = c.cells;
  m.robots = c.robots;
  m.values = copy_out<double>(c.values);
  m.digest = c.digest;
  return m;
}

beliefguard_msg_dds__Proposal_ to_c(const ProposalMsg& m) {
  beliefguard_msg_dds__Proposal_ c{};
  c.step = m.step;
  c.mission = m.mission;
  c.joint_action = m.joint_action;
  c.source = borrow(m.source);
  return c;
}
ProposalMsg from_c(const beliefguard_msg_dds__Proposal_& c) {
  ProposalMsg m;
  m.step = c.step;
  m.mission = c.mission;
  m.joint_action = c.joint_action;
  m.source = copy_out(c.source);
  return m;
}

beliefguard_msg_dds__Command_ to_c(const CommandMsg& m) {
  beliefguard_msg_dds__Command_ c{};
  c.step = m.step;
  c.mission = m.mission;
  c.joint_action = m.joint_action;
  c.local_actions = borrow<dds_sequence_uint32>(m.local_actions);
  c.proposed = m.proposed;
  c.h = m.h;
  c.margin = m.margin;
  c.filtered = m.filtered;
  c.feasible = m.feasible;
  c.fallback = m.fallback;
  c.reason = borrow(m.reason);
  return c;
}
CommandMsg from_c(const beliefguard_msg_dds__Command_& c) {
  CommandMsg m;
  m.step = c.step;
  m.mission = c.mission;
  m.joint_action = c.joint_action;
  m.local_actions = copy_out<std::uint32_t>(c.local_actions);
  m.proposed = c.proposed;
  m.h = c.h;
  m.margin = c.margin;
  m.filtered = c.filtered;
  m.feasible = c.feasible;
  m.fallback = c.fallback;
  m.reason = copy_out(c.reason);
  return m;
}

beliefguard_msg_dds__Actuation_ to_c(const ActuationMsg& m) {
  beliefguard_msg_dds__Actuation_ c{};
  c.step = m.step;
  c.mission = m.mission;
  c.agent = m.agent;
  c.action = m.action;
  c.incarnation = m.incarnation;
  return c;
}
ActuationMsg from_c(const beliefguard_msg_dds__Actuation_& c) {
  ActuationMsg m;
  m.step = c.step;
  m.mission = c.mission;
  m.agent = c.agent;
  m.action = c.action;
  m.incarnation = c.incarnation;
  return m;
}

std_msgs_msg_dds__String_ to_c(const StatusMsg& m) {
  std_msgs_msg_dds__String_ c{};
  c.data = borrow(m.data);
  return c;
}
StatusMsg from_c(const std_msgs_msg_dds__String_& c) { return StatusMsg{copy_out(c.data)}; }

beliefguard_msg_dds__Clock_ to_c(const ClockMsg& m) {
  beliefguard_msg_dds__Clock_ c{};
  c.mission = m.mission;
  c.event = static_cast<std::uint8_t>(m.event);
  c.step = m.step;
  c.outcome = static_cast<std::uint8_t>(m.outcome);
  c.process = borrow(m.process);
  c.theirs = m.theirs;
  c.agent_incarnations = borrow<dds_sequence_uint64>(m.agent_incarnations);
  return c;
}
ClockMsg from_c(const beliefguard_msg_dds__Clock_& c) {
  ClockMsg m;
  m.mission = c.mission;
  m.event = static_cast<ClockEvent>(c.event);
  m.step = c.step;
  m.outcome = static_cast<ClockOutcome>(c.outcome);
  m.process = copy_out(c.process);
  m.theirs = c.theirs;
  m.agent_incarnations = copy_out<std::uint64_t>(c.agent_incarnations);
  return m;
}

beliefguard_msg_dds__Heartbeat_ to_c(const HeartbeatMsg& m) {
  beliefguard_msg_dds__Heartbeat_ c{};
  c.mission = m.mission;
  c.process = borrow(m.process);
  c.state = static_cast<std::uint8_t>(m.state);
  c.incarnation = m.incarnation;
  return c;
}
HeartbeatMsg from_c(const beliefguard_msg_dds__Heartbeat_& c) {
  HeartbeatMsg m;
  m.mission = c.mission;
  m.process = copy_out(c.process);
  m.state = static_cast<HeartbeatState>(c.state);
  m.incarnation = c.incarnation;
  return m;
}

// ---- ROS 2's own types (ros_messages.hpp): nested too deep to borrow, and written once a step at
// most, so they are written from a C sample that owns its buffers (dds_alloc), freed by its
// descriptor after the write.

template <typename C>
class OwnedSample {
 public:
  explicit OwnedSample(const dds_topic_descriptor_t* descriptor) : descriptor_(descriptor) {}
  ~OwnedSample() { dds_sample_free(&c, descriptor_, DDS_FREE_CONTENTS); }
  OwnedSample(const OwnedSample&) = delete;
  OwnedSample& operator=(const OwnedSample&) = delete;
  C c{};

 private:
  const dds_topic_descriptor_t* descriptor_;
};

char* duplicate(const std::string& s) { return dds_string_dup(s.c_str()); }

/// A sequence of `n` value-initialised elements that the sample owns.
template <typename Seq>
Seq owned_sequence(std::size_t n) {
  using T = std::remove_pointer_t<decltype(Seq{}._buffer)>;
  Seq seq{};
  seq._maximum = static_cast<std::uint32_t>(n);
  seq._length = static_cast<std::uint32_t>(n);
  seq._release = true;
  if (n > 0) {
    seq._buffer = static_cast<T*>(dds_alloc(n * sizeof(T)));
    for (std::size_t i = 0; i < n; ++i) seq._buffer[i] = T{};
  }
  return seq;
}

template <typename Seq, typename T>
Seq owned_copy(const std::vector<T>& v) {
  Seq seq = owned_sequence<Seq>(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) seq._buffer[i] = v[i];
  return seq;
}

template <typename Seq>
auto elements(const Seq& seq) {
  return std::span(seq._buffer, seq._buffer == nullptr ? 0 : seq._length);
}

template <typename C>
void time_to_c(const auto& m, C& c) {
  c.sec = m.sec;
  c.nanosec = m.nanosec;
}
ros::Time time_from_c(const auto& c) { return {c.sec, c.nanosec}; }
void to_c(const ros::Header& m, std_msgs_msg_dds__Header_& c) {
  time_to_c(m.stamp, c.stamp);
  c.frame_id = duplicate(m.frame_id);
}
ros::Header from_c(const std_msgs_msg_dds__Header_& c) {
  return {time_from_c(c.stamp), copy_out(c.frame_id)};
}
template <typename C>
void xyz_to_c(const auto& m, C& c) {
  c.x = m.x;
  c.y = m.y;
  c.z = m.z;
}
template <typename Msg>
Msg xyz_from_c(const auto& c) {
  Msg m;
  m.x = c.x;
  m.y = c.y;
  m.z = c.z;
  return m;
}
void to_c(const ros::Pose& m, geometry_msgs_msg_dds__Pose_& c) {
  xyz_to_c(m.position, c.position);
  xyz_to_c(m.orientation, c.orientation);
  c.orientation.w = m.orientation.w;
}
ros::Pose from_c(const geometry_msgs_msg_dds__Pose_& c) {
  ros::Pose m;
  m.position = xyz_from_c<ros::Point>(c.position);
  m.orientation = xyz_from_c<ros::Quaternion>(c.orientation);
  m.orientation.w = c.orientation.w;
  return m;
}
std_msgs_msg_dds__ColorRGBA_ to_c(const ros::ColorRGBA& m) { return {m.r, m.g, m.b, m.a}; }
ros::ColorRGBA from_c(const std_msgs_msg_dds__ColorRGBA_& c) { return {c.r, c.g, c.b, c.a}; }

std::unique_ptr<OwnedSample<nav_msgs_msg_dds__OccupancyGrid_>> to_c(const OccupancyGridMsg& m) {
  auto owned = std::make_unique<OwnedSample<nav_msgs_msg_dds__OccupancyGrid_>>(
      &nav_msgs_msg_dds__OccupancyGrid__desc);
  nav_msgs_msg_dds__OccupancyGrid_& c = owned->c;
  to_c(m.header, c.header);
  time_to_c(m.info.map_load_time, c.info.map_load_time);
  c.info.resolution = m.info.resolution;
  c.info.width = m.info.width;
  c.info.height = m.info.height;
  to_c(m.info.origin, c.info.origin);
  c.data = owned_copy<dds_sequence_int8>(m.data);
  return owned;
}
OccupancyGridMsg from_c(const nav_msgs_msg_dds__OccupancyGrid_& c) {
  OccupancyGridMsg m;
  m.header = from_c(c.header);
  m.info.map_load_time = time_from_c(c.info.map_load_time);
  m.info.resolution = c.info.resolution;
  m.info.width = c.info.width;
  m.info.height = c.info.height;
  m.info.origin = from_c(c.info.origin);
  m.data = copy_out<std::int8_t>(c.data);
  return m;
}

void to_c(const ros::Marker& m, visualization_msgs_msg_dds__Marker_& c) {
  to_c(m.header, c.header);
  c.ns = duplicate(m.ns);
  c.id = m.id;
  c.type = m.type;
  c.action = m.action;
  to_c(m.pose, c.pose);
  xyz_to_c(m.scale, c.scale);
  c.color = to_c(m.color);
  time_to_c(m.lifetime, c.lifetime);
  c.frame_locked = m.frame_locked;
  c.points = owned_sequence<dds_sequence_geometry_msgs_msg_dds__Point_>(m.points.size());
  for (std::size_t i = 0; i < m.points.size(); ++i) xyz_to_c(m.points[i], c.points._buffer[i]);
  c.colors = owned_sequence<dds_sequence_std_msgs_msg_dds__ColorRGBA_>(m.colors.size());
  for (std::size_t i = 0; i < m.colors.size(); ++i) c.colors._buffer[i] = to_c(m.colors[i]);
  c.texture_resource = duplicate(m.texture_resource);
  to_c(m.texture.header, c.texture.header);
  c.texture.format = duplicate(m.texture.format);
  c.texture.data = owned_copy<dds_sequence_uint8>(m.texture.data);
  c.uv_coordinates = owned_sequence<dds_sequence_visualization_msgs_msg_dds__UVCoordinate_>(
      m.uv_coordinates.size());
  for (std::size_t i = 0; i < m.uv_coordinates.size(); ++i)
    c.uv_coordinates._buffer[i] = {m.uv_coordinates[i].u, m.uv_coordinates[i].v};
  c.text = duplicate(m.text);
  c.mesh_resource = duplicate(m.mesh_resource);
  c.mesh_file.filename = duplicate(m.mesh_file.filename);
  c.mesh_file.data = owned_copy<dds_sequence_uint8>(m.mesh_file.data);
  c.mesh_use_embedded_materials = m.mesh_use_embedded_materials;
}
ros::Marker from_c(const visualization_msgs_msg_dds__Marker_& c) {
  ros::Marker m;
  m.header = from_c(c.header);
  m.ns = copy_out(c.ns);
  m.id = c.id;
  m.type = c.type;
  m.action = c.action;
  m.pose = from_c(c.pose);
  m.scale = xyz_from_c<ros::Vector3>(c.scale);
  m.color = from_c(c.color);
  m.lifetime = {c.lifetime.sec, c.lifetime.nanosec};
  m.frame_locked = c.frame_locked;
  for (const auto& p : elements(c.points)) m.points.push_back(xyz_from_c<ros::Point>(p));
  for (const auto& color : elements(c.colors)) m.colors.push_back(from_c(color));
  m.texture_resource = copy_out(c.texture_resource);
  m.texture.header = from_c(c.texture.header);
  m.texture.format = copy_out(c.texture.format);
  m.texture.data = copy_out<std::uint8_t>(c.texture.data);
  for (const auto& uv : elements(c.uv_coordinates)) m.uv_coordinates.push_back({uv.u, uv.v});
  m.text = copy_out(c.text);
  m.mesh_resource = copy_out(c.mesh_resource);
  m.mesh_file.filename = copy_out(c.mesh_file.filename);
  m.mesh_file.data = copy_out<std::uint8_t>(c.mesh_file.data);
  m.mesh_use_embedded_materials = c.mesh_use_embedded_materials;
  return m;
}
std::unique_ptr<OwnedSample<visualization_msgs_msg_dds__MarkerArray_>> to_c(
    const MarkerArrayMsg& m) {
  auto owned = std::make_unique<OwnedSample<visualization_msgs_msg_dds__MarkerArray_>>(
      &visualization_msgs_msg_dds__MarkerArray__desc);
  owned->c.markers =
      owned_sequence<dds_sequence_visualization_msgs_msg_dds__Marker_>(m.markers.size());
  for (std::size_t i = 0; i < m.markers.size(); ++i)
    to_c(m.markers[i], owned->c.markers._buffer[i]);
  return owned;
}
MarkerArrayMsg from_c(const visualization_msgs_msg_dds__MarkerArray_& c) {
  MarkerArrayMsg m;
  for (const auto& marker : elements(c.markers)) m.markers.push_back(from_c(marker));
  return m;
}

std::unique_ptr<OwnedSample<diagnostic_msgs_msg_dds__DiagnosticArray_>> to_c(
    const DiagnosticArrayMsg& m) {
  auto owned = std::make_unique<OwnedSample<diagnostic_msgs_msg_dds__DiagnosticArray_>>(
      &diagnostic_msgs_msg_dds__DiagnosticArray__desc);
  diagnostic_msgs_msg_dds__DiagnosticArray_& c = owned->c;
  to_c(m.header, c.header);
  c.status =
      owned_sequence<dds_sequence_diagnostic_msgs_msg_dds__DiagnosticStatus_>(m.status.size());
  for (std::size_t i = 0; i < m.status.size(); ++i) {
    const ros::DiagnosticStatus& s = m.status[i];
    diagnostic_msgs_msg_dds__DiagnosticStatus_& cs = c.status._buffer[i];
    cs.level = s.level;
    cs.name = duplicate(s.name);
    cs.message = duplicate(s.message);
    cs.hardware_id = duplicate(s.hardware_id);
    cs.values = owned_sequence<dds_sequence_diagnostic_msgs_msg_dds__KeyValue_>(s.values.size());
    for (std::size_t k = 0; k < s.values.size(); ++k)
      cs.values._buffer[k] = {duplicate(s.values[k].key), duplicate(s.values[k].value)};
  }
  return owned;
}
DiagnosticArrayMsg from_c(const diagnostic_msgs_msg_dds__DiagnosticArray_& c) {
  DiagnosticArrayMsg m;
  m.header = from_c(c.header);
  for (const auto& cs : elements(c.status)) {
    ros::DiagnosticStatus s;
    s.level = cs.level;
    s.name = copy_out(cs.name);
    s.message = copy_out(cs.message);
    s.hardware_id = copy_out(cs.hardware_id);
    for (const auto& kv : elements(cs.values))
      s.values.push_back({copy_out(kv.key), copy_out(kv.value)});
    m.status.push_back(std::move(s));
  }
  return m;
}

// ---- the vendor types of each topic of the table (topics.hpp): the generated C type and its
// descriptor

template <typename Msg>
struct CycloneTypes;
template <>
struct CycloneTypes<SensingMsg> {
  using C = beliefguard_msg_dds__Sensing_;
  static const dds_topic_descriptor_t* descriptor() { return &beliefguard_msg_dds__Sensing__desc; }
};
template <>
struct CycloneTypes<ObservationMsg> {
  using C = beliefguard_msg_dds__Observation_;
  static const dds_topic_descriptor_t* descriptor() {
    return &beliefguard_msg_dds__Observation__desc;
  }
};
template <>
struct CycloneTypes<BeliefMsg> {
  using C = beliefguard_msg_dds__Belief_;
  static const dds_topic_descriptor_t* descriptor() { return &beliefguard_msg_dds__Belief__desc; }
};
template <>
struct CycloneTypes<ProposalMsg> {
  using C = beliefguard_msg_dds__Proposal_;
  static const dds_topic_descriptor_t* descriptor() { return &beliefguard_msg_dds__Proposal__desc; }
};
template <>
struct CycloneTypes<CommandMsg> {
  using C = beliefguard_msg_dds__Command_;
  static const dds_topic_descriptor_t* descriptor() { return &beliefguard_msg_dds__Command__desc; }
};
template <>
struct CycloneTypes<ActuationMsg> {
  using C = beliefguard_msg_dds__Actuation_;
  static const dds_topic_descriptor_t* descriptor() {
    return &beliefguard_msg_dds__Actuation__desc;
  }
};
template <>
struct CycloneTypes<StatusMsg> {
  using C = std_msgs_msg_dds__String_;
  static const dds_topic_descriptor_t* descriptor() { return &std_msgs_msg_dds__String__desc; }
};
template <>
struct CycloneTypes<ClockMsg> {
  using C = beliefguard_msg_dds__Clock_;
  static const dds_topic_descriptor_t* descriptor() { return &beliefguard_msg_dds__Clock__desc; }
};
template <>
struct CycloneTypes<HeartbeatMsg> {
  using C = beliefguard_msg_dds__Heartbeat_;
  static const dds_topic_descriptor_t* descriptor() {
    return &beliefguard_msg_dds__Heartbeat__desc;
  }
};
template <>
struct CycloneTypes<OccupancyGridMsg> {
  using C = nav_msgs_msg_dds__OccupancyGrid_;
  static const dds_topic_descriptor_t* descriptor() {
    return &nav_msgs_msg_dds__OccupancyGrid__desc;
  }
};
template <>
struct CycloneTypes<MarkerArrayMsg> {
  using C = visualization_msgs_msg_dds__MarkerArray_;
  static const dds_topic_descriptor_t* descriptor() {
    return &visualization_msgs_msg_dds__MarkerArray__desc;
  }
};
template <>
struct CycloneTypes<DiagnosticArrayMsg> {
  using C = diagnostic_msgs_msg_dds__DiagnosticArray_;
  static const dds_topic_descriptor_t* descriptor() {
    return &diagnostic_msgs_msg_dds__DiagnosticArray__desc;
  }
};

// ---- QoS

dds_duration_t duration_of(std::int64_t ms) {
  return ms == detail::kInfinite ? DDS_INFINITY : DDS_MSECS(ms);
}

Qos make_qos(const TopicQos& q, bool writer, std::uint32_t strength) {
  Qos qos(dds_create_qos());
  dds_qset_reliability(
      qos.get(), q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_SECS(10));
  dds_qset_durability(qos.get(),
                      q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos.get(), q.keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST, q.depth);
  // Cyclone keeps for late joiners what durability_service's history says (default: the last
  // sample only), not the writer history: the profile's late_joiner_depth, else its whole history
  // (as Fast DDS does). Acknowledged samples beyond it are freed.
  if (writer && q.transient_local) {
    const bool all = q.keep_all && q.late_joiner_depth == 0;
    dds_qset_durability_service(qos.get(), 0, all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
                                q.late_joiner_depth > 0 ? q.late_joiner_depth : q.depth,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  dds_qset_ownership(qos.get(), q.exclusive ? DDS_OWNERSHIP_EXCLUSIVE : DDS_OWNERSHIP_SHARED);
  if (writer && q.exclusive)
    dds_qset_ownership_strength(qos.get(), static_cast<std::int32_t>(strength));
  dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC,
                      duration_of(writer ? q.lease_ms : q.reader_lease_ms));
  dds_qset_deadline(qos.get(), duration_of(writer ? q.deadline_ms : q.reader_deadline_ms));
  // XCDR1 is what both vendors' @final types agree on (docs/design.md §4); not a tunable, so not in
  // the profile.
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos.get(), 1, &xcdr1);
  return qos;
}

// ---- the transport

struct ReaderContext;
using Drain = void (*)(dds_entity_t, ReaderContext&);

struct ReaderContext {
  Topic topic;
  Inboxes* inboxes;
  Drain drain;
  // A secure participant's readers: each matched writer's participant key, by publication handle
  // (dds_get_matched_publication_data once per writer, not per sample). Only the reader's own
  // listener thread touches it.
  bool attribute = false;
  std::map<dds_instance_handle_t, ParticipantKey> writers;
};

// The key of the participant whose writer `handle` matched `reader`; nullptr when Cyclone no longer
// knows the writer (its sample is then refused).
const ParticipantKey* writer_key(dds_entity_t reader,
                                 dds_instance_handle_t handle,
                                 ReaderContext& ctx) {
  if (const auto it = ctx.writers.find(handle); it != ctx.writers.end()) return &it->second;
  dds_builtintopic_endpoint_t* w = dds_get_matched_publication_data(reader, handle);
  if (w == nullptr) return nullptr;
  ParticipantKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = w->participant_key.v[i];
  dds_builtintopic_free_endpoint(w);
  return &ctx.writers.emplace(handle, key).first->second;
}

template <typename Msg>
void drain(dds_entity_t reader, ReaderContext& ctx) {
  Inboxes& inboxes = *ctx.inboxes;
  using C = typename CycloneTypes<Msg>::C;
  constexpr int kBatch = 32;
  for (;;) {
    std::array<void*, kBatch> samples{};  // samples[0] == nullptr: Cyclone lends its own buffers
    std::array<dds_sample_info_t, kBatch> infos{};
    const dds_return_t n = dds_take(reader, samples.data(), infos.data(), kBatch, kBatch);
    if (n <= 0) return;
    try {
      for (dds_return_t i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (!infos[k].valid_data) continue;
        const ParticipantKey* writer =
            ctx.attribute ? writer_key(reader, infos[k].publication_handle, ctx) : nullptr;
        const C& c = *static_cast<const C*>(samples[k]);
        Msg m = from_c(c);
        if constexpr (Stamped<Msg>) m.stamp = time_from_c(c.stamp);
        inboxes.deliver(std::move(m), writer);
      }
    } catch (...) {
      dds_return_loan(reader, samples.data(), n);
      throw;
    }
    dds_return_loan(reader, samples.data(), n);
  }
}

extern "C" void on_data_available(dds_entity_t reader, void* arg) {
  auto* ctx = static_cast<ReaderContext*>(arg);
  // Cyclone runs one listener of a reader at a time and delivers a local writer's samples on the
  // writing thread: a publish on this topic from the hook below would wait for this very listener.
  const detail::DeferredCalls::Listening listening(ctx->topic);
  try {
    ctx->drain(reader, *ctx);
  } catch (...) {
    // Out of memory while copying a sample: drop it; the step logic sees a missing input and falls
    // back.
  }
  ctx->inboxes->delivered();
}

extern "C" void on_liveliness_changed(dds_entity_t /*reader*/,
                                      const dds_liveliness_changed_status_t status,
                                      void* arg) {
  auto* ctx = static_cast<ReaderContext*>(arg);
  try {
    ctx->inboxes->set_alive_writers(ctx->topic, static_cast<std::int32_t>(status.alive_count));
  } catch (...) {
  }
}

extern "C" void on_subscription_matched(dds_entity_t /*reader*/,
                                        const dds_subscription_matched_status_t status,
                                        void* arg) {
  auto* ctx = static_cast<ReaderContext*>(arg);
  try {
    ctx->inboxes->set_matched_writers(ctx->topic, static_cast<std::int32_t>(status.current_count));
  } catch (...) {
  }
}

struct Endpoint {
  const dds_topic_descriptor_t* descriptor = nullptr;
  dds_entity_t topic = 0;
  dds_entity_t writer = 0;  // 0 after withdraw(), until the next publish
  dds_entity_t reader = 0;
  ReaderContext context{};
};

// The builtin DDS Security plugins on the mission's files (Cyclone takes file:///abs too).
void use_security(const SecureParticipant& s, dds_qos_t* qos) {
#ifdef BELIEFGUARD_CYCLONE_SECURITY_DIR
  const std::string lib = BELIEFGUARD_CYCLONE_SECURITY_DIR "/";
#else
  throw TransportError(
      "Cyclone DDS: this build found no DDS Security plugins (libdds_security_auth.so): cannot "
      "open a secure participant");
#endif
  const auto set = [&](const char* name, const std::string& value) {
    dds_qset_prop(qos, name, value.c_str());
  };
  const auto file = [](const std::string& path) { return "file://" + path; };
  set("dds.sec.auth.library.path", lib + "libdds_security_auth.so");
  set("dds.sec.auth.library.init", "init_authentication");
  set("dds.sec.auth.library.finalize", "finalize_authentication");
  set("dds.sec.crypto.library.path", lib + "libdds_security_crypto.so");
  set("dds.sec.crypto.library.init", "init_crypto");
  set("dds.sec.crypto.library.finalize", "finalize_crypto");
  set("dds.sec.access.library.path", lib + "libdds_security_ac.so");
  set("dds.sec.access.library.init", "init_access_control");
  set("dds.sec.access.library.finalize", "finalize_access_control");
  set("dds.sec.auth.identity_ca", file(s.identity_ca));
  set("dds.sec.auth.identity_certificate", file(s.identity_certificate));
  set("dds.sec.auth.private_key", file(s.private_key));
  set("dds.sec.access.permissions_ca", file(s.identity_ca));
  set("dds.sec.access.governance", file(s.governance));
  set("dds.sec.access.permissions", file(s.permissions));
}

// A secure participant's writers publish in the identity's partition, its readers read any.
Qos partition_qos(const char* partition) {
  Qos q(dds_create_qos());
  dds_qset_partition1(q.get(), partition);
  return q;
}

class CycloneDdsTransport final : public Transport {
 public:
  explicit CycloneDdsTransport(const TransportOptions& options)
      : options_(options), inboxes_(options.mission, 0, detail::secure_writers(options)) {
    detail::check_peers(options.peers, options.loopback);
    detail::CycloneProfile profile;
    if (!options.qos_file.empty()) {
      profile = detail::read_cyclone_profile(options.qos_file, options.loopback);
    } else if (options.loopback) {
      throw TransportError(
          "Cyclone DDS: loopback needs a qos_file with a <BeliefguardLoopback> section");
    } else {
      for (const TopicInfo& row : kTopics)
        profile.topics[index_of(row.topic)] = detail::default_qos(row.topic);
    }
    topics_ = profile.topics;
    profile.config = detail::with_cyclone_peers(std::move(profile.config), options.peers);
    domain_ = std::make_unique<DomainLease>(options.domain, profile.config);

    Qos pqos(dds_create_qos());
    dds_qset_entity_name(pqos.get(), options.participant_name.c_str());
    if (options.security) use_security(*options.security, pqos.get());
    participant_ = Entity(check(dds_create_participant(options.domain, pqos.get(), nullptr),
                                options.security ? "creating the secure participant (" +
                                                       detail::security_files(options) + ")"
                                                 : std::string("creating the participant")));
    if (options.security) {
      publisher_ = Entity(check(
          dds_create_publisher(participant_.get(),
                               partition_qos(options.security->partition().c_str()).get(), nullptr),
          "creating the publisher"));
      subscriber_ =
          Entity(check(dds_create_subscriber(participant_.get(),
                                             partition_qos(detail::kAnyPartition).get(), nullptr),
                       "creating the subscriber"));
    }

    for_each_message([this]<typename Msg>() { add<Msg>(); });
  }

  ~CycloneDdsTransport() override {
    // Deleting the participant (or a secure one's subscriber) deletes its readers, waiting for
    // running listeners, before the inboxes go.
    subscriber_ = Entity();
    publisher_ = Entity();
    participant_ = Entity();
    domain_.reset();
  }

  CycloneDdsTransport(const CycloneDdsTransport&) = delete;
  CycloneDdsTransport& operator=(const CycloneDdsTransport&) = delete;

  void subscribe(Topic t) override {
    const std::lock_guard<std::mutex> lock(subscribe_mutex_);
    detail::check_may_read(options_, t);
    Endpoint& e = endpoints_[index_of(t)];
    if (e.reader != 0) return;
    std::unique_ptr<dds_listener_t, ListenerDeleter> listener(dds_create_listener(&e.context));
    dds_lset_data_available(listener.get(), &on_data_available);
    dds_lset_liveliness_changed(listener.get(), &on_liveliness_changed);
    dds_lset_subscription_matched(listener.get(), &on_subscription_matched);
    const Qos qos = make_qos(topics_[index_of(t)], false, 0);
    e.reader = check(dds_create_reader(reader_parent(), e.topic, qos.get(), listener.get()),
                     std::string("creating the reader of ") + topic_name(t));
  }

  void resubscribe(Topic t) override {
    if (deferred_.defer_resubscribe(t, inboxes_)) return;
    {
      const std::lock_guard<std::mutex> lock(subscribe_mutex_);
      Endpoint& e = endpoints_[index_of(t)];
      if (e.reader == 0) return;
      // dds_delete waits for a running listener of the reader.
      check(dds_delete(e.reader), std::string("deleting the reader of ") + topic_name(t));
      e.reader = 0;
      e.context.writers.clear();
      inboxes_.set_matched_writers(t, 0);
    }
    subscribe(t);
  }

  void withdraw(Topic t) override {
    // A writer's deletion waits for its unacknowledged samples, whose acknowledgements this very
    // thread may be the one to receive.
    if (deferred_.defer_withdraw(t, inboxes_)) return;
    Endpoint& e = endpoints_[index_of(t)];
    if (e.writer == 0) return;
    check(dds_delete(e.writer), std::string("deleting the writer of ") + topic_name(t));
    e.writer = 0;
  }

  std::string vendor() const override { return kCycloneDdsName; }
  bool set_arrival_hook(std::function<void()> hook) override {
    inboxes_.set_arrival_hook(std::move(hook));
    return true;
  }

  void run_deferred() override {
    detail::DeferredCalls::Due due = deferred_.take();
    for (const OwnedMessage& m : due.writes)
      std::visit([this](const auto& msg) { write(MessageRef(&msg)); }, m);
    for (const Topic t : kAllTopics) {
      if (due.withdraw[index_of(t)]) withdraw(t);
      if (due.resubscribe[index_of(t)]) resubscribe(t);
    }
  }

 protected:
  void write(MessageRef m) override {
    std::visit(
        [this, m](const auto* msg) {
          constexpr Topic t = topic_of<std::decay_t<decltype(*msg)>>;
          if (deferred_.defer_write(t, m, inboxes_)) return;
          auto c = to_c(*msg);
          if constexpr (Stamped<std::decay_t<decltype(*msg)>>)
            time_to_c(stamp_to_write(msg->stamp), c.stamp);
          write_sample(t, c);
        },
        m);
  }
  Inboxes& inboxes() const override { return inboxes_; }

 private:
  template <typename Msg>
  void add() {
    constexpr Topic t = topic_of<Msg>;
    // A secure participant's permissions name only its role's topics: it creates no others (Cyclone
    // refuses a topic no rule names).
    if (!detail::may_use(options_, t)) return;
    const dds_topic_descriptor_t* descriptor = CycloneTypes<Msg>::descriptor();
    Endpoint& e = endpoints_[index_of(t)];
    e.descriptor = descriptor;
    e.context = ReaderContext{t, &inboxes_, &drain<Msg>, options_.security.has_value(), {}};
    e.topic =
        check(dds_create_topic(participant_.get(), descriptor,
                               dds_topic_name(t, options_.ros_namespace).c_str(), nullptr, nullptr),
              std::string("creating the topic ") + topic_name(t));
    if (detail::may_publish(options_, t)) create_writer(t);
  }

  dds_entity_t writer_parent() const {
    return publisher_.get() != 0 ? publisher_.get() : participant_.get();
  }
  dds_entity_t reader_parent() const {
    return subscriber_.get() != 0 ? subscriber_.get() : participant_.get();
  }

  void create_writer(Topic t) {
    Endpoint& e = endpoints_[index_of(t)];
    const Qos qos = make_qos(topics_[index_of(t)], true, options_.belief_strength);
    e.writer = check(dds_create_writer(writer_parent(), e.topic, qos.get(), nullptr),
                     std::string("creating the writer of ") + topic_name(t));
  }

  template <typename C>
  void write_sample(Topic t, const std::unique_ptr<OwnedSample<C>>& owned) {
    write_sample(t, owned->c);
  }

  template <typename C>
  void write_sample(Topic t, const C& sample) {
    if (endpoints_[index_of(t)].writer == 0) {
      detail::check_may_publish(options_, t);
      create_writer(t);
    }
    const dds_return_t rc = dds_write(endpoints_[index_of(t)].writer, &sample);
    if (rc != DDS_RETCODE_OK)
      throw TransportError(std::string("Cyclone DDS: writing to ") + topic_name(t) +
                           " failed: " + dds_strretcode(rc));
  }

  TransportOptions options_;
  std::array<TopicQos, kTopicCount> topics_{};
  mutable Inboxes inboxes_;  // declared before the participant: outlives every listener callback
  std::array<Endpoint, kTopicCount> endpoints_{};
  std::unique_ptr<DomainLease> domain_;
  Entity participant_;
  Entity publisher_, subscriber_;  // a secure participant's, with their partitions
  std::mutex subscribe_mutex_;
  detail::DeferredCalls deferred_;
};

}  // namespace

std::unique_ptr<Transport> make_cyclonedds_transport(const TransportOptions& options) {
  return std::make_unique<CycloneDdsTransport>(options);
}

}  // namespace beliefguard::transport
