// DDS Security (OMG DDS-Security 1.1) as the transports use it: who each process of a mission is,
// what its role may publish and read, and which authenticated writer may say what. No vendor
// headers and no key handling: the keyring (services/runtime/keyring.hpp) makes the files and the
// table, the vendors load them (docs/security.md).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/transport/messages.hpp"
#include "beliefguard/transport/topics.hpp"

namespace beliefguard::transport {

/// What a process of a mission is. Its permissions, and what receivers accept from it, follow.
enum class Role : std::uint8_t {
  kWorld,     // the simulator (or the robots' drivers): sensing and the step clock
  kAgent,     // one robot node: its own observations and actuations
  kReplica,   // a belief replica: beliefs and their digests
  kPlanner,   // the nominal planner (or an outside one under its identity)
  kArbiter,   // the safety arbiter: the only source of commands
  kObserver,  // a read-only tool (`watch`): publishes nothing
};
const char* to_string(
    Role r);  // "world" | "agent" | "replica" | "planner" | "arbiter" | "observer"
std::optional<Role> role_from_string(const std::string& text);

/// One identity of a mission: its name is the process name (world, agent-<name>, belief-<k>,
/// planner, arbiter, watch), `index` the robot index of an agent or the replica id of a replica.
struct Identity {
  std::string name;
  Role role = Role::kObserver;
  std::uint32_t index = 0;
  bool operator==(const Identity&) const = default;
};

/// The topics a role publishes and reads. The permissions documents grant exactly these, and a
/// secure transport creates only these writers and readers.
std::vector<Topic> publishes(Role r);
std::vector<Topic> reads(Role r);

/// The first six bytes of a participant's GUID prefix. Under DDS Security both vendors make them
/// 0x80 | the first 47 bits of SHA-256(DER of the certificate's subject name) and check in the
/// handshake that a peer's GUID matches its certificate, so they name the authenticated identity of
/// every sample's writer.
using ParticipantKey = std::array<std::uint8_t, 6>;

/// What a vendor needs to open a secure participant: file paths (absolute) of the mission's
/// security material, this participant's publish partition, and every identity by its key.
struct SecureParticipant {
  std::string identity_ca;           // the mission CA's certificate (identity and permissions CA)
  std::string identity_certificate;  // this identity's certificate for this vendor
  std::string private_key;
  std::string governance;   // signed governance document (S/MIME)
  std::string permissions;  // this identity's signed permissions document
  Identity self;
  /// Every writer of this identity publishes in the partition named after it; readers read "*".
  std::string partition() const { return self.name; }
  std::map<ParticipantKey, Identity> identities;
};

/// Whether `writer`, authenticated, may say what `m` says: sensing and the clock only from the
/// world, an observation or actuation only from the agent it names, a belief only from the replica
/// it names, proposals from the planner, commands from the arbiter, a heartbeat only in its
/// writer's name. Status lines are judged by the status line reader's claim (may_write_status).
bool may_write(const Identity& writer, const SensingMsg& m);
bool may_write(const Identity& writer, const ObservationMsg& m);
bool may_write(const Identity& writer, const BeliefMsg& m);
bool may_write(const Identity& writer, const ProposalMsg& m);
bool may_write(const Identity& writer, const CommandMsg& m);
bool may_write(const Identity& writer, const ActuationMsg& m);
bool may_write(const Identity& writer, const StatusMsg& m);
bool may_write(const Identity& writer, const ClockMsg& m);
bool may_write(const Identity& writer, const HeartbeatMsg& m);
/// The map and the interventions only from the arbiter; diagnostics only in the writer's name.
bool may_write(const Identity& writer, const OccupancyGridMsg& m);
bool may_write(const Identity& writer, const MarkerArrayMsg& m);
bool may_write(const Identity& writer, const DiagnosticArrayMsg& m);

}  // namespace beliefguard::transport
