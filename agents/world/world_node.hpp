// The world simulator: the mission's ground truth (the model's MissionTruth, the same as simulate's
// and shield's), so a seed gives the same mission in one process and across processes. It stands in
// for the robots' physics (ROS/Gazebo in the field).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/transport/transport.hpp"
#include "node.hpp"
#include "status.hpp"

namespace beliefguard::agents {

struct WorldOptions {
  std::uint64_t seed = 1;
  /// The robots keep the truth and sense themselves (`--world external`): the world keeps the clock
  /// only, opening step t + 1 once every agent's actuation of step t arrived, and ends the mission
  /// at the model's step limit.
  bool external = false;
  /// Processes whose ready heartbeat the world waits for before step 0 ("agent-uav", "belief-0",
  /// …).
  std::set<std::string> expect;
  std::chrono::milliseconds start_timeout{30000};
  /// After the last ready heartbeat, wait this long before step 0: it proves the heartbeat topic
  /// matched, the other topics' endpoints may still be matching (DDS discovery is per endpoint).
  std::chrono::milliseconds settle{0};
  /// No complete set of actuations for this long: the mission is aborted (a robot process died).
  std::chrono::milliseconds idle_timeout{60000};
  /// Sensing is volatile: the open step's sensing goes out again this often until the step
  /// completes, so an agent that restarted mid-step gets it and the mission resumes.
  std::chrono::milliseconds resend_period{1000};
  /// Called with (step, joint action) as each step's command is executed, before the next sensing
  /// goes out: the node keeps no per-step history (its memory must not grow with the steps), so
  /// whoever needs the executed list streams it (the process to --executed-log, tests to a vector).
  std::function<void(std::uint32_t step, std::size_t joint_action)> on_executed;
  /// After the end the world stays up to this long, sending its end status and the final sensing
  /// again every resend_period, until the arbiter announces it is done: a reader that missed the
  /// end (behind under load, or the sample unacknowledged when a writer went away) still finishes.
  /// 0: the world is done at the end (in one process nothing is lost).
  std::chrono::milliseconds end_handshake{0};
  /// Asked before each step t ≥ 1 is opened (after step t − 1 was executed): false holds the
  /// mission there, asked again at each poll, until it answers true. The launcher holds the world
  /// after the step a `--fault …@step=N` names, so the fault lands at that step, not at whichever
  /// step the mission (~1 ms a step) reached by the time the launcher looked. Unset: never held.
  std::function<bool(std::uint32_t step)> may_open;
};

struct ActuationCounters {
  std::uint64_t accepted = 0;
  std::uint64_t duplicate = 0;     // a second actuation of a robot for the open step
  std::uint64_t out_of_order = 0;  // for a step other than the open one
  std::uint64_t malformed = 0;     // agent index or local action out of range
  // from an agent incarnation the step was not opened to (a restarted robot's old process)
  std::uint64_t superseded = 0;
};

class WorldNode final : public services::Node {
 public:
  /// Subscribes to actuations and status. `model` must outlive the node.
  WorldNode(const sim::MissionModel& model, WorldOptions options, transport::Transport& transport);

  void poll(services::Clock::time_point now) override;
  bool done() const override;
  int exit_code() const override { return outcome_ == "aborted" ? 1 : 0; }

  const std::string& outcome() const { return outcome_; }  // "" while running
  std::uint32_t steps() const { return step_; }
  const ActuationCounters& counters() const { return counters_; }
  /// How often the open step's sensing was sent again (resend_period elapsed before it completed).
  std::uint64_t resends() const { return resends_; }

 private:
  void start(services::Clock::time_point now);
  void publish_step();  // the open step's sensing (or, with none, its status) again
  void publish_step_status();
  void refuse(const std::string& process, std::uint64_t theirs);
  void heard_agent(const transport::HeartbeatMsg& h);
  void apply(std::size_t joint_action, services::Clock::time_point now);
  void open_step();  // step_: its clock and its sensing
  void end(const std::string& outcome);
  void publish_end();

  const sim::MissionModel& model_;
  WorldOptions options_;
  transport::Transport& transport_;
  std::unique_ptr<sim::MissionTruth> truth_;
  std::string mine_;                                         // this mission's identity, hex
  services::MissionGate gate_;                               // the status lines of this mission
  std::set<std::pair<std::string, std::uint64_t>> refused_;  // (process, its mission): logged once
  std::set<std::string> ready_;
  // Per agent: the incarnation steps are opened to (0: none heard), and those it replaced, which
  // are never taken again (a dead process's last heartbeat can arrive after its successor's).
  std::vector<std::uint64_t> incarnations_;
  std::vector<std::set<std::uint64_t>> replaced_;
  bool started_ = false;
  bool held_ = false;  // step_ is due to open, may_open said not yet
  bool ended_ = false;
  services::Clock::time_point ended_at_{};
  bool arbiter_done_ = false;  // the arbiter announced the end of its work
  // the arbiter is done, or end_handshake passed without word from it
  bool handshake_over_ = false;
  std::string outcome_;
  std::uint32_t step_ = 0;                           // the open step
  std::vector<std::optional<std::size_t>> actions_;  // local actions received for the open step
  ActuationCounters counters_;
  std::uint64_t resends_ = 0;
  services::Clock::time_point sensing_sent_{};
  services::Clock::time_point created_;
  std::optional<services::Clock::time_point> all_ready_;
};

}  // namespace beliefguard::agents
