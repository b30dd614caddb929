// The control plane every node shares: the mission gate over the status lines (status_line.hpp),
// the typed clock (the world opens steps and ends the mission) and the typed heartbeats.
#pragma once

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/transport/status_line.hpp"
#include "beliefguard/transport/transport.hpp"

namespace beliefguard::services {

/// Keeps a process to its own mission on the shared status and control topics. Status lines
/// stamped with another mission's identity are not admitted (a process started with other model or
/// spec files, or another mission's on this domain id); lines without a stamp are (tools, tests).
/// Clock and heartbeat samples are admitted when of this mission. The world refuses a process of
/// another mission by name on the clock; the gate of that process then latches refused() with both
/// identities.
class MissionGate {
 public:
  MissionGate(std::string process, std::uint64_t mission)
      : process_(std::move(process)), mission_(mission) {}
  bool admit(const transport::StatusLine& line) const {
    return !line.mission || *line.mission == mission_;
  }
  bool admit(const transport::ClockMsg& m);
  bool admit(const transport::HeartbeatMsg& m) const { return m.mission == mission_; }
  /// Why this process was refused ("" while it is not).
  const std::string& refused() const { return refused_; }
  /// The refusal once, the first time it is asked for after it happened (for the node's log).
  std::optional<std::string> news() {
    if (refused_.empty() || reported_) return std::nullopt;
    reported_ = true;
    return refused_;
  }
  std::uint64_t mission() const { return mission_; }
  const std::string& process() const { return process_; }

 private:
  std::string process_;
  std::uint64_t mission_;
  std::string refused_;
  bool reported_ = false;
};

/// What a node knows of the mission's clock.
struct ClockState {
  bool started = false;                    // the world has opened step 0 (or ended the mission)
  std::optional<std::uint32_t> open_step;  // the newest step opened
  std::vector<std::uint64_t> agent_incarnations;  // … and whom it was opened to, last said
  std::optional<std::uint32_t> end_steps;         // the mission is over after this many steps
  transport::ClockOutcome outcome = transport::ClockOutcome::kCompleted;  // once end_steps is set
};

/// Takes the clock samples, admits those of the gate's mission (a refusal of this process latches
/// the gate) and applies them to `state`; returns the steps this call saw opened, in arrival order.
std::vector<std::uint32_t> read_clock(transport::Transport& t,
                                      MissionGate& gate,
                                      ClockState& state);

/// A process's sign of life on the heartbeat topic: READY every `ready_period` until start() (the
/// world opened step 0: it knows everybody's readers exist before it publishes step 0, since DDS
/// discovery is asynchronous), once each topic it `needs` (the clock, and what its first step
/// reads) has a matched writer; then, for a process whose liveness others watch (`kWatched`: the
/// agents and the arbiter), ALIVE every `alive_period` for the whole run. The arbiter tells a dead
/// agent (silent longer than the liveliness lease) from a live one by it, a restarted process by
/// its new incarnation, and the agents one arbiter from two.
class Heartbeat {
 public:
  enum class Liveness { kUntilStart, kWatched };
  Heartbeat(std::string process,
            std::uint64_t mission,
            Liveness liveness,
            std::vector<transport::Topic> needs = {transport::Topic::kClock},
            std::chrono::milliseconds ready_period = std::chrono::milliseconds(200),
            std::chrono::milliseconds alive_period = std::chrono::milliseconds(250));
  /// Publishes when due. A needed topic still without a matched writer `kRematchAfter` after the
  /// first tick has its reader re-created (Transport::resubscribe): a secure match whose key
  /// exchange was lost at start-up (seen between Fast DDS 2.9 and Cyclone DDS 0.10) is made anew.
  void tick(transport::Transport& t, std::chrono::steady_clock::time_point now);
  static constexpr std::chrono::milliseconds kRematchAfter{2000};
  void start() { state_ = transport::HeartbeatState::kAlive; }
  std::uint64_t incarnation() const { return incarnation_; }

 private:
  std::string process_;
  std::uint64_t mission_;
  Liveness liveness_;
  std::vector<transport::Topic> needs_;
  std::chrono::milliseconds ready_period_, alive_period_;
  std::optional<std::chrono::steady_clock::time_point> waiting_since_;  // for a needed match
  transport::HeartbeatState state_ = transport::HeartbeatState::kReady;
  std::uint64_t incarnation_;  // random per process start, never 0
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

}  // namespace beliefguard::services
