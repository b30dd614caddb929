// The status topic's text (ROS std_msgs/String): space-separated key=value pairs, readable with
// `ros2 topic echo`, e.g. "process=world event=end outcome=success steps=14".
#pragma once

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/transport/transport.hpp"

namespace beliefguard::services {

/// Parsed status text: key → value. Values cannot hold spaces or '='.
using StatusFields = std::map<std::string, std::string>;

std::string format_status(const StatusFields& fields);
/// nullopt when a token is not key=value.
std::optional<StatusFields> parse_status(const std::string& text);
/// The field as an unsigned integer, nullopt when absent or not a number.
std::optional<std::uint64_t> status_uint(const StatusFields& fields, const std::string& key);
std::string status_text(const StatusFields& fields, const std::string& key);

/// What the world announces: a step opened, or the mission's end.
struct WorldStatus {
  bool end = false;
  std::uint32_t step = 0;  // the step opened, or the number of steps at the end
  std::string outcome;     // end only: success | failure | timeout | aborted
};
/// nullopt unless `fields` is a well-formed world status.
std::optional<WorldStatus> world_status(const StatusFields& fields);

/// A status line of `mission`: the fields with "mission=<hex identity>" added.
transport::StatusMsg mission_status(std::uint64_t mission, StatusFields fields);

/// Keeps a process to its own mission on the shared status topic. Lines stamped with another
/// mission's identity are not admitted (a process started with other model or spec files, or
/// another mission's on this domain id); lines without a stamp are (tools, tests). The world
/// refuses a process of another mission by name; the gate of that process then latches refused()
/// with both identities.
class MissionGate {
 public:
  MissionGate(std::string process, std::uint64_t mission)
      : process_(std::move(process)), mission_(mission) {}
  bool admit(const StatusFields& fields);
  /// Why this process was refused ("" while it is not).
  const std::string& refused() const { return refused_; }
  /// The refusal once, the first time it is asked for after it happened (for the node's log).
  std::optional<std::string> news() {
    if (refused_.empty() || reported_) return std::nullopt;
    reported_ = true;
    return refused_;
  }
  std::uint64_t mission() const { return mission_; }

 private:
  std::string process_;
  std::uint64_t mission_;
  std::string refused_;
  bool reported_ = false;
};

/// "I am up" sent every `period` until the process sees the world start the mission, so the world
/// knows everybody's readers exist before it publishes step 0 (DDS discovery is asynchronous).
class ReadyBeacon {
 public:
  explicit ReadyBeacon(std::string process,
                       std::uint64_t mission,
                       std::chrono::milliseconds period = std::chrono::milliseconds(200))
      : process_(std::move(process)), mission_(mission), period_(period) {}
  void tick(transport::Transport& t, std::chrono::steady_clock::time_point now);
  void stop() { stopped_ = true; }

 private:
  std::string process_;
  std::uint64_t mission_;
  std::chrono::milliseconds period_;
  std::optional<std::chrono::steady_clock::time_point> last_;
  bool stopped_ = false;
};

/// A process's sign of life for the whole run ("process=agent-uav event=alive incarnation=…"),
/// every `period`: the arbiter tells a dead agent (silent longer than the liveliness lease) from a
/// live one by it, and a restarted process by its new incarnation.
class Heartbeat {
 public:
  Heartbeat(std::string process,
            std::uint64_t mission,
            std::chrono::milliseconds period = std::chrono::milliseconds(250));
  void tick(transport::Transport& t, std::chrono::steady_clock::time_point now);
  const std::string& incarnation() const { return incarnation_; }

 private:
  std::string process_;
  std::uint64_t mission_;
  std::chrono::milliseconds period_;
  std::string incarnation_;  // random per process start, hex
  std::optional<std::chrono::steady_clock::time_point> last_;
};

/// Tells a restarted process from two live processes that claim one name (a robot started twice, or
/// another mission's agent on this domain). A restarted process's incarnation is first heard after
/// the old one fell silent; two live ones are heard interleaved. `clashing` names the incarnations
/// heard in the last `lease` once two of them have both been heard over at least `overlap`.
class IncarnationWatch {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;
  IncarnationWatch(std::chrono::milliseconds lease, std::chrono::milliseconds overlap)
      : lease_(lease), overlap_(overlap) {}
  void heard(const std::string& name, const std::string& incarnation, TimePoint now);
  /// Empty while at most one incarnation of `name` is live; else every live one, sorted.
  std::vector<std::string> clashing(const std::string& name, TimePoint now) const;

 private:
  struct Span {
    TimePoint first, last;
  };
  std::chrono::milliseconds lease_, overlap_;
  std::map<std::string, std::map<std::string, Span>> heard_;  // name → incarnation → when heard
};

/// The process a status text names ("" when it names none or is not key=value text).
std::string status_process(const std::string& text);

}  // namespace beliefguard::services
