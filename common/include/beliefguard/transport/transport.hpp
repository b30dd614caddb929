// The narrow transport interface the services use (rclcpp's rmw idea): typed publish and take per
// topic, nothing vendor-specific. Implementations: in-memory (single-process tests), Fast DDS,
// Cyclone DDS — the latter two are the only code that includes vendor headers. Every topic is
// declared once, in topics.hpp; an implementation writes any message of that table and delivers
// what it receives into its Inboxes.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "beliefguard/transport/inboxes.hpp"
#include "beliefguard/transport/messages.hpp"
#include "beliefguard/transport/receipt.hpp"
#include "beliefguard/transport/security.hpp"
#include "beliefguard/transport/topics.hpp"

namespace beliefguard::transport {

/// A vendor call failed: the vendor's return code, turned into an exception at the boundary.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TransportOptions {
  std::uint32_t domain = 0;
  std::string participant_name;  // e.g. "agent-uav", "belief-0"
  // deploy/qos/fastdds.xml or deploy/qos/cyclonedds.xml ("" = built-in defaults)
  std::string qos_file;
  // exclusive-ownership strength of this process's belief writer
  std::uint32_t belief_strength = 0;
  // Pin discovery and data to 127.0.0.1 (the qos_file's loopback settings): tests, one host.
  bool loopback = false;
  // Unicast discovery (networks without multicast): the IPv4 addresses of every host. Non-empty: no
  // multicast at all (Cyclone <Peers> with AllowMulticast false; Fast DDS initial peers, unicast
  // metatraffic). Not with loopback.
  std::vector<std::string> peers;
  // This process's mission identity (the digest the messages' `mission` carries): a received sample
  // of a topic kTopics filters by mission, of another mission, is dropped and counted as foreign.
  // nullopt: samples of any mission are accepted.
  std::optional<std::uint64_t> mission;
  // DDS Security (security.hpp): authentication, access control and encryption with this identity's
  // files; only the role's topics are created, every writer publishes in the identity's partition,
  // and a received sample is delivered only when its authenticated writer may say it. nullopt: a
  // plain participant.
  std::optional<SecureParticipant> security;
  // The ROS 2 namespace of every topic (ros_names.hpp, normalized): rt/NS/beliefguard/<name>, so
  // missions under different namespaces share a domain. "" = rt/beliefguard/<name>.
  std::string ros_namespace;
};

class Transport {
 public:
  virtual ~Transport() = default;

  /// Publishing: returns when the vendor accepted the sample; throws TransportError on failure.
  template <typename Msg>
  void publish(const Msg& m) {
    write(MessageRef(&m));
  }

  /// Subscribing is explicit so a process only matches the topics it reads.
  virtual void subscribe(Topic t) = 0;
  /// Gives up this process's writer of `t` until its next publish: with exclusive ownership (the
  /// belief topic) the readers move to the next-strongest writer, so a replica that fell behind
  /// does not hold the topic by its lease. Cyclone DDS deletes the writer (readers move at once);
  /// Fast DDS keeps it (readers move on its missed deadline once it is silent); no-op in memory.
  /// Called in an arrival hook, it is deferred to run_deferred() (a publish first cancels it).
  virtual void withdraw(Topic t) { static_cast<void>(t); }
  /// Re-creates this process's reader of subscribed topic `t` (what it already received stays in
  /// its inbox): a new reader is matched anew, with a new key exchange under DDS Security. No-op in
  /// memory. Called in an arrival hook, it is deferred to run_deferred().
  virtual void resubscribe(Topic t) { static_cast<void>(t); }
  /// Makes what an arrival hook could not do at once: its withdraw() and resubscribe() calls
  /// (deleting a vendor's reader or writer from inside its delivery thread can wait for that very
  /// thread: a reader's running listener, a writer's unacknowledged samples), and, on Cyclone DDS,
  /// its publishes on the topic whose listener it ran in (the local reader's listener would wait
  /// for itself). Call it from the receiver's own thread, never concurrently with the hook.
  virtual void run_deferred() {}

  /// Taking: every valid sample of Msg's topic received since the last call, in arrival order
  /// (never blocks).
  template <typename Msg>
  std::vector<Msg> take() {
    return inboxes().template take<Msg>();
  }

  /// Blocks until a sample of any subscribed topic arrives or `timeout` passes; true if one did.
  bool wait(std::chrono::milliseconds timeout) { return inboxes().wait(timeout); }

  /// Has the vendor's delivery thread call `hook` after each batch of received samples, in place
  /// of waking wait() (liveliness and match changes still wake it). The hook may take and publish.
  /// False when this transport cannot (the in-memory bus delivers under its own lock): wait() is
  /// then the only way. An empty function removes the hook.
  // By value: the vendors' overrides keep it. NOLINTNEXTLINE(performance-unnecessary-value-param)
  virtual bool set_arrival_hook(std::function<void()> /*hook*/) { return false; }
  /// Wakes wait() as an arrival would (a receiver that answered in its hook and must tell the
  /// thread in wait()).
  void wake() { inboxes().wake(); }

  ReceiveCounters counters(Topic t) const { return inboxes().counters(t); }
  /// Matched writers of subscribed topic `t` whose liveliness holds; a drop means a peer died (its
  /// lease ran out) or left. −1 when the transport does not track liveliness (in-memory).
  std::int32_t alive_writers(Topic t) const { return inboxes().alive_writers(t); }
  /// Writers of subscribed topic `t` matched with this process's reader, whatever their liveliness
  /// QoS (a secure match waits for the handshake and the key exchange). −1 when the transport does
  /// not track matches (in-memory).
  std::int32_t matched_writers(Topic t) const { return inboxes().matched_writers(t); }
  /// The registered vendor name (vendors.hpp), or "memory".
  virtual std::string vendor() const = 0;

 protected:
  /// Sends one sample of any topic of the table.
  virtual void write(MessageRef m) = 0;
  /// Where this transport delivers what it receives (synchronised inside, so const callers such as
  /// counters() may reach it).
  virtual Inboxes& inboxes() const = 0;
  /// For a transport over another (a test's fault-injecting wrapper): the inner one's inboxes.
  static Inboxes& inboxes_of(Transport& t) { return t.inboxes(); }
};

/// Creates the vendor's transport by its registered name (vendors.hpp); throws TransportError for
/// others or when the vendor fails. Defined in the transport library that links the vendors.
std::unique_ptr<Transport> make_transport(const std::string& vendor,
                                          const TransportOptions& options);

}  // namespace beliefguard::transport
