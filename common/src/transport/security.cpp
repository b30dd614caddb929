// The roles' topics and the sender rules of a secure mission.
#include "beliefguard/transport/security.hpp"

#include <variant>

#include "beliefguard/transport/ros_names.hpp"
#include "beliefguard/transport/status_line.hpp"

namespace beliefguard::transport {

const char* to_string(Role r) {
  switch (r) {
    case Role::kWorld:
      return "world";
    case Role::kAgent:
      return "agent";
    case Role::kReplica:
      return "replica";
    case Role::kPlanner:
      return "planner";
    case Role::kArbiter:
      return "arbiter";
    case Role::kObserver:
      return "observer";
  }
  return "?";
}

std::optional<Role> role_from_string(const std::string& text) {
  for (const Role r : {Role::kWorld, Role::kAgent, Role::kReplica, Role::kPlanner, Role::kArbiter,
                       Role::kObserver})
    if (text == to_string(r)) return r;
  return std::nullopt;
}

// Every process publishes heartbeats (the world counts who is ready, the arbiter which agents
// live, the agents how many arbiters speak) and its diagnostics. Status lines come from the
// replicas and the arbiter; the map and the interventions from the arbiter.
std::vector<Topic> publishes(Role r) {
  switch (r) {
    case Role::kWorld:
      return {Topic::kSensing, Topic::kClock, Topic::kHeartbeat, Topic::kDiagnostics};
    case Role::kAgent:
      return {Topic::kObservation, Topic::kActuation, Topic::kHeartbeat, Topic::kDiagnostics};
    case Role::kReplica:
      return {Topic::kBelief, Topic::kStatus, Topic::kHeartbeat, Topic::kDiagnostics};
    case Role::kPlanner:
      return {Topic::kProposal, Topic::kHeartbeat, Topic::kDiagnostics};
    case Role::kArbiter:
      return {Topic::kCommand, Topic::kStatus,        Topic::kHeartbeat,
              Topic::kMap,     Topic::kInterventions, Topic::kDiagnostics};
    case Role::kObserver:
      return {};
  }
  return {};
}

std::vector<Topic> reads(Role r) {
  switch (r) {
    case Role::kWorld:
      return {Topic::kActuation, Topic::kStatus, Topic::kHeartbeat};
    case Role::kAgent:
      return {Topic::kSensing, Topic::kBelief, Topic::kCommand, Topic::kClock, Topic::kHeartbeat};
    case Role::kReplica:
      return {Topic::kObservation, Topic::kBelief, Topic::kCommand, Topic::kStatus, Topic::kClock};
    case Role::kPlanner:
      return {Topic::kBelief, Topic::kCommand, Topic::kClock};
    case Role::kArbiter:
      return {Topic::kObservation, Topic::kBelief, Topic::kProposal,
              Topic::kStatus,      Topic::kClock,  Topic::kHeartbeat};
    case Role::kObserver:
      // A listener for the operator: everything but the raw sensing.
      return {Topic::kObservation, Topic::kBelief,        Topic::kProposal,   Topic::kCommand,
              Topic::kActuation,   Topic::kStatus,        Topic::kClock,      Topic::kHeartbeat,
              Topic::kMap,         Topic::kInterventions, Topic::kDiagnostics};
  }
  return {};
}

namespace {
bool is_agent(const Identity& w, std::uint32_t agent) {
  return w.role == Role::kAgent && w.index == agent;
}
}  // namespace

bool may_write(const Identity& writer, const SensingMsg& /*m*/) {
  return writer.role == Role::kWorld;
}
bool may_write(const Identity& writer, const ObservationMsg& m) {
  return is_agent(writer, m.agent);
}
bool may_write(const Identity& writer, const BeliefMsg& m) {
  return writer.role == Role::kReplica && writer.index == m.replica;
}
bool may_write(const Identity& writer, const ProposalMsg& /*m*/) {
  return writer.role == Role::kPlanner;
}
bool may_write(const Identity& writer, const CommandMsg& /*m*/) {
  return writer.role == Role::kArbiter;
}
bool may_write(const Identity& writer, const ActuationMsg& m) { return is_agent(writer, m.agent); }
bool may_write(const Identity& writer, const ClockMsg& /*m*/) {
  return writer.role == Role::kWorld;
}
bool may_write(const Identity& writer, const HeartbeatMsg& m) {
  return writer.role != Role::kObserver && m.process == writer.name;
}
bool may_write(const Identity& writer, const OccupancyGridMsg& /*m*/) {
  return writer.role == Role::kArbiter;
}
bool may_write(const Identity& writer, const MarkerArrayMsg& /*m*/) {
  return writer.role == Role::kArbiter;
}
bool may_write(const Identity& writer, const DiagnosticArrayMsg& m) {
  if (writer.role == Role::kObserver) return false;
  for (const ros::DiagnosticStatus& s : m.status)
    if (!names_process(s.name, writer.name)) return false;
  return true;
}

// A status line in its writer's name, and of its writer's role: a replica's events name that
// replica, the end of the decision log is the arbiter's.
bool may_write(const Identity& writer, const StatusMsg& m) {
  const std::optional<StatusLine> line = read_status(m);
  if (!line || line->process != writer.name) return false;
  return std::visit(
      [&](const auto& e) {
        using Event = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<Event, ArbiterDone>) {
          return writer.role == Role::kArbiter;
        } else if constexpr (std::is_same_v<Event, ReplicaFailed>) {
          return writer.role == Role::kReplica;
        } else {
          return writer.role == Role::kReplica && e.replica == writer.index;
        }
      },
      line->event);
}

}  // namespace beliefguard::transport
