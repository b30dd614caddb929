// The shape every service shares: a node reacts to what its transport received (poll), says when
// it is finished, and reports events. run_node is the loop around it, the same in a process and in
// a test thread.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "beliefguard/transport/transport.hpp"
#include "node_events.hpp"

namespace beliefguard::services {

using Clock = std::chrono::steady_clock;

/// How a node is, for its diagnostics (diagnostic_msgs/DiagnosticStatus): the level (OK, WARN or
/// ERROR, as transport::ros::DiagnosticStatus numbers them), a one-line message and its counters.
struct Health {
  std::uint8_t level = 0;
  std::string message = "running";
  std::vector<std::pair<std::string, std::string>> values;
};

class Node {
 public:
  virtual ~Node() = default;
  /// Takes every received sample, acts on it, publishes; never blocks. Exceptions are the node's
  /// own bugs or a failing transport: the loop turns them into a failed exit (fail closed).
  virtual void poll(Clock::time_point now) = 0;
  virtual bool done() const = 0;
  /// 0 when the node finished its job, non-zero when it gave up.
  virtual int exit_code() const { return 0; }
  /// How it is now (the loop adds what its transport received and refused).
  virtual Health health() const { return {}; }
  /// When the node last made progress (the idle timeout counts from here).
  Clock::time_point last_progress() const { return last_progress_; }
  EventQueue& events() { return events_; }

 protected:
  void progressed(Clock::time_point now) { last_progress_ = now; }
  EventQueue events_;
  Clock::time_point last_progress_ = Clock::now();
};

struct RunLoopOptions {
  std::chrono::milliseconds poll_period{20};
  std::chrono::milliseconds idle_timeout{60000};
  std::chrono::milliseconds linger{0};  // after done(), before returning
  // Poll on the vendor's delivery thread as soon as a batch of samples arrives (when the transport
  // can: Transport::set_arrival_hook), so a step's answer leaves without waking this thread. Off:
  // only this thread polls, woken by wait().
  bool answer_in_callback = true;
  // The diagnostics the loop publishes every `diagnostics_period` and once at the end, with this
  // status name (diagnostic_name(): "NS/beliefguard/<process>"); "" publishes none.
  std::string diagnostics_name;
  std::chrono::milliseconds diagnostics_period{1000};
};

/// Polls `node` until it is done, `stop` is set, or it is idle too long: one poll at a time, on
/// this thread or (answer_in_callback) on the delivery thread that brought a sample; publishes its
/// diagnostics (RunLoopOptions::diagnostics_name). Returns the exit code: the node's when done, 1
/// when idle too long, 130 when stopped; rethrows what a poll threw.
int run_node(Node& node,
             transport::Transport& transport,
             const RunLoopOptions& options,
             const std::function<void(const NodeEvent&)>& sink,
             const std::atomic<bool>& stop);

}  // namespace beliefguard::services
