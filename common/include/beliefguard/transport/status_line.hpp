// The status topic's lines, typed. On the wire a line is ROS std_msgs/String text of
// space-separated key=value pairs, readable with `ros2 topic echo` ("process=belief-0 event=belief
// digest=… mission=… replica=0 step=3"); in the code it is a StatusLine, written by
// write_status() and read by read_status() and nowhere else.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "beliefguard/transport/messages.hpp"

namespace beliefguard::transport {

/// event=belief: a replica formed b^step; its digest travels here as well as on the belief topic,
/// since exclusive ownership lets only the owner's belief samples through and the arbiter must see
/// every replica's digest.
struct BeliefDigest {
  std::uint32_t replica = 0;
  std::uint32_t step = 0;
  std::uint64_t digest = 0;
  bool operator==(const BeliefDigest&) const = default;
};

/// event=behind: a replica fell behind at `step` and catches up again from a snapshot.
struct ReplicaBehind {
  std::uint32_t replica = 0;
  std::uint32_t step = 0;
  bool operator==(const ReplicaBehind&) const = default;
};

/// event=caught-up: a replica adopted replica `from`'s snapshot b^snapshot and formed its first own
/// belief b^step.
struct ReplicaCaughtUp {
  std::uint32_t replica = 0;
  std::uint32_t from = 0;
  std::uint32_t snapshot = 0;
  std::uint32_t step = 0;
  std::uint64_t digest = 0;
  bool operator==(const ReplicaCaughtUp&) const = default;
};

/// Why a replica stopped forming beliefs (fail closed).
enum class ReplicaFailure { kImpossibleObservation };
const char* to_string(ReplicaFailure failure);

/// event=error: a replica stopped forming beliefs at `step`.
struct ReplicaFailed {
  std::uint32_t step = 0;
  ReplicaFailure reason = ReplicaFailure::kImpossibleObservation;
  bool operator==(const ReplicaFailed&) const = default;
};

/// event=done: the arbiter wrote the end of its decision log (the world's end handshake).
struct ArbiterDone {
  std::uint64_t decisions = 0;
  std::uint64_t interventions = 0;
  bool operator==(const ArbiterDone&) const = default;
};

using StatusEvent =
    std::variant<BeliefDigest, ReplicaBehind, ReplicaCaughtUp, ReplicaFailed, ArbiterDone>;

struct StatusLine {
  std::string process;                   // the process that says it (no spaces or '=')
  std::optional<std::uint64_t> mission;  // the mission identity; absent in a tool's or test's line
  StatusEvent event;
  bool operator==(const StatusLine&) const = default;
};

/// The line as status-topic text.
StatusMsg write_status(const StatusLine& line);

/// The line the text holds; nullopt when it is not one this code writes, with `why` (when given)
/// naming the token or field and its value.
std::optional<StatusLine> read_status(const StatusMsg& message, std::string* why = nullptr);

/// A digest, mission identity or incarnation as 16 lower-case hex digits, as logs and status print
/// it.
std::string hex_digest(std::uint64_t value);

}  // namespace beliefguard::transport
