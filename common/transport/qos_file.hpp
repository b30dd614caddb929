// Vendor-neutral QoS per topic and the reader of the Cyclone DDS profile file
// (deploy/qos/cyclonedds.xml): Cyclone 0.10 has no QoS profiles, so the file carries a
// <BeliefguardQos> section that is removed before Cyclone parses it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "beliefguard/transport/topics.hpp"

namespace beliefguard::transport::detail {

constexpr std::int64_t kInfinite = -1;

struct TopicQos {
  bool reliable = true;
  bool transient_local = false;
  bool keep_all = false;
  std::int32_t depth = 1000;
  /// Transient-local: how many of the newest samples a writer keeps for late joiners (0 = depth).
  /// Cyclone DDS only (durability_service); Fast DDS hands a late joiner its whole writer history.
  std::int32_t late_joiner_depth = 0;
  bool exclusive = false;
  std::int64_t lease_ms = kInfinite;  // offered by writers (AUTOMATIC liveliness)
  // requested by readers: finite ones do not match ROS 2 writers
  std::int64_t reader_lease_ms = kInfinite;
  std::int64_t deadline_ms = kInfinite;         // offered by writers
  std::int64_t reader_deadline_ms = kInfinite;  // requested by readers
};

/// What the deploy profiles say, for a transport started without a qos_file.
TopicQos default_qos(Topic t);

struct CycloneProfile {
  // the Cyclone configuration XML (with the loopback domain merged in when asked)
  std::string config;
  std::array<TopicQos, kTopicCount> topics{};
};

/// Reads the file; throws TransportError naming the file and the offending element or attribute.
CycloneProfile read_cyclone_profile(const std::string& path, bool loopback);

/// TransportOptions::peers must be dotted IPv4 addresses and exclude loopback; throws
/// TransportError naming the value.
void check_peers(const std::vector<std::string>& peers, bool loopback);

/// Appends to a Cyclone configuration (or makes one, from "") a <Domain> that discovers by unicast
/// on `peers` only: a later <Domain> overrides the earlier ones setting by setting.
std::string with_cyclone_peers(std::string config, const std::vector<std::string>& peers);

}  // namespace beliefguard::transport::detail
