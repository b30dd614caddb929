// The narrow transport interface the services use (rclcpp's rmw idea): typed publish and take per
// topic, nothing vendor-specific. Implementations: in-memory (single-process tests), Fast DDS,
// Cyclone DDS — the latter two are the only code that includes vendor headers.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "beliefguard/transport/messages.hpp"

namespace beliefguard::transport {

/// ROS 2 naming: topic `rt/beliefguard/<name>`, type `beliefguard::msg::dds_::<Name>_`
/// (status: `rt/beliefguard/status` with type `std_msgs::msg::dds_::String_`).
enum class Topic {
  kSensing,
  kObservation,
  kBelief,
  kProposal,
  kCommand,
  kActuation,
  kStatus,
  kClock,
  kHeartbeat
};
const char* topic_name(Topic t);  // "rt/beliefguard/observation", …
const char* type_name(Topic t);   // "beliefguard::msg::dds_::Observation_", …

/// A vendor call failed: the vendor's return code, turned into an exception at the boundary.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What receipt makes of a sample (receipt() below): every implementation decides the same way.
enum class Receipt { kAccepted, kMalformed, kForeign };

/// Samples received per topic: accepted, or dropped because they failed validation (sizes,
/// finiteness, indices) or belong to another mission (TransportOptions::mission).
struct ReceiveCounters {
  std::uint64_t accepted = 0;
  std::uint64_t malformed = 0;
  std::uint64_t foreign = 0;

  /// Counts one verdict; true when the sample is to be delivered.
  bool count(Receipt r) {
    switch (r) {
      case Receipt::kAccepted:
        ++accepted;
        return true;
      case Receipt::kMalformed:
        ++malformed;
        return false;
      case Receipt::kForeign:
        ++foreign;
        return false;
    }
    return false;
  }
};

struct TransportOptions {
  std::uint32_t domain = 0;
  std::string participant_name;  // e.g. "agent-uav", "belief-0"
  // deploy/qos/fastdds.xml or deploy/qos/cyclonedds.xml ("" = built-in defaults)
  std::string qos_file;
  std::uint32_t belief_strength =
      0;  // exclusive-ownership strength of this process's belief writer
  // Pin discovery and data to 127.0.0.1 (the qos_file's loopback settings): tests, one host.
  bool loopback = false;
  // Unicast discovery (networks without multicast): the IPv4 addresses of every host. Non-empty: no
  // multicast at all (Cyclone <Peers> with AllowMulticast false; Fast DDS initial peers, unicast
  // metatraffic). Not with loopback.
  std::vector<std::string> peers;
  // This process's mission identity (the digest the messages' `mission` carries): a received sample
  // of a data topic (all but status, clock and heartbeat) of another mission is dropped and counted
  // as foreign. nullopt: samples of any mission are accepted.
  std::optional<std::uint64_t> mission;
};

class Transport {
 public:
  virtual ~Transport() = default;

  // Publishing: returns when the vendor accepted the sample; throws TransportError on failure.
  virtual void publish(const SensingMsg& m) = 0;
  virtual void publish(const ObservationMsg& m) = 0;
  virtual void publish(const BeliefMsg& m) = 0;
  virtual void publish(const ProposalMsg& m) = 0;
  virtual void publish(const CommandMsg& m) = 0;
  virtual void publish(const ActuationMsg& m) = 0;
  virtual void publish(const StatusMsg& m) = 0;
  virtual void publish(const ClockMsg& m) = 0;
  virtual void publish(const HeartbeatMsg& m) = 0;

  /// Subscribing is explicit so a process only matches the topics it reads.
  virtual void subscribe(Topic t) = 0;
  /// Gives up this process's writer of `t` until its next publish: with exclusive ownership (the
  /// belief topic) the readers move to the next-strongest writer, so a replica that fell behind
  /// does not hold the topic by its lease. Cyclone DDS deletes the writer (readers move at once);
  /// Fast DDS keeps it (readers move on its missed deadline once it is silent); no-op in memory.
  virtual void withdraw(Topic t) { static_cast<void>(t); }

  // Taking: every valid sample received since the last call, in arrival order (never blocks).
  virtual std::vector<SensingMsg> take_sensing() = 0;
  virtual std::vector<ObservationMsg> take_observations() = 0;
  virtual std::vector<BeliefMsg> take_beliefs() = 0;
  virtual std::vector<ProposalMsg> take_proposals() = 0;
  virtual std::vector<CommandMsg> take_commands() = 0;
  virtual std::vector<ActuationMsg> take_actuations() = 0;
  virtual std::vector<StatusMsg> take_status() = 0;
  virtual std::vector<ClockMsg> take_clock() = 0;
  virtual std::vector<HeartbeatMsg> take_heartbeats() = 0;

  /// Blocks until a sample of any subscribed topic arrives or `timeout` passes; true if one did.
  virtual bool wait(std::chrono::milliseconds timeout) = 0;

  virtual ReceiveCounters counters(Topic t) const = 0;
  /// Matched writers of subscribed topic `t` whose liveliness holds; a drop means a peer died (its
  /// lease ran out) or left. −1 when the transport does not track liveliness (in-memory).
  virtual std::int32_t alive_writers(Topic t) const {
    static_cast<void>(t);
    return -1;
  }
  /// "fastdds" | "cyclonedds" | "memory".
  virtual std::string vendor() const = 0;
};

/// Validation applied on receipt by every implementation; returns "" when valid, else why not.
std::string validate(const SensingMsg& m);
std::string validate(const ObservationMsg& m);
std::string validate(const BeliefMsg& m);
std::string validate(const ProposalMsg& m);
std::string validate(const CommandMsg& m);
std::string validate(const ActuationMsg& m);
std::string validate(const StatusMsg& m);
std::string validate(const ClockMsg& m);
std::string validate(const HeartbeatMsg& m);

/// The control plane: delivered whatever the mission, so the world can refuse another mission's
/// process and that process can hear it (services::MissionGate judges them).
template <typename Msg>
constexpr bool kControlPlane = std::is_same_v<Msg, ClockMsg> || std::is_same_v<Msg, HeartbeatMsg>;

/// Receipt as every implementation applies it, in one place: validate(m), then the mission filter
/// on the data topics (status has no mission; the control plane is judged by the node). Pure, so
/// a vendor's listener runs it before taking its inbox lock.
template <typename Msg>
Receipt receipt(const Msg& m, const std::optional<std::uint64_t>& mission) {
  if (!validate(m).empty()) return Receipt::kMalformed;
  if constexpr (requires { m.mission; } && !kControlPlane<Msg>) {
    if (mission.has_value() && m.mission != *mission) return Receipt::kForeign;
  }
  return Receipt::kAccepted;
}

/// What BeliefMsg::digest carries: value i's IEEE-754 bit pattern w_i goes into lane i mod 4,
/// lane = (lane ^ w_i)·0x9E3779B97F4A7C15 (lanes start at 0x243F6A8885A308D3, 0x13198A2E03707344,
/// 0xA4093822299F31D0, 0x082EFA98EC4E6C89); then z = n, z = (z ^ (lane >> 29) ^
/// lane)·0x9E3779B97F4A7C15 for each lane in order, and splitmix64's finaliser of z. Replicas agree
/// bit for bit or not at all.
std::uint64_t belief_digest(const std::vector<double>& values);

/// Creates the vendor's transport: "fastdds" | "cyclonedds" (throws TransportError for others or
/// when the vendor fails). Defined in the transport library that links both vendors.
std::unique_ptr<Transport> make_transport(const std::string& vendor,
                                          const TransportOptions& options);

}  // namespace beliefguard::transport
