// The poll loop around a service node.
#include "node.hpp"

#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <exception>
#include <optional>
#include <string>
#include <thread>

#include "beliefguard/transport/ros_messages.hpp"

namespace beliefguard::services {
namespace {

// Samples a secure transport refused (their authenticated writer may not say them: a forgery, or a
// participant of the wrong role) are news: each new batch is logged as it is seen.
class RefusalReport {
 public:
  void check(const transport::Transport& t, const std::function<void(const NodeEvent&)>& sink) {
    for (const transport::Topic topic : transport::kAllTopics) {
      const std::uint64_t refused = t.counters(topic).refused;
      std::uint64_t& seen = seen_[transport::index_of(topic)];
      if (refused == seen) continue;
      if (sink)
        sink({EventLevel::kWarn, "refused " + std::to_string(refused - seen) + " sample(s) on " +
                                     transport::topic_name(topic) +
                                     " whose authenticated writer may not say them (" +
                                     std::to_string(refused) + " in all)"});
      seen = refused;
    }
  }

 private:
  std::array<std::uint64_t, transport::kTopicCount> seen_{};
};

// The node's health on ROS 2's /diagnostics, with the receipt counters of every topic that got a
// sample. A sample refused, malformed or of another mission since the last report makes it a WARN.
class DiagnosticsReport {
 public:
  DiagnosticsReport(std::string name, std::chrono::milliseconds period)
      : name_(std::move(name)), period_(period), host_(host_name()) {}

  void tick(const Node& node, transport::Transport& t, Clock::time_point now) {
    if (name_.empty() || (last_ && now - *last_ < period_)) return;
    last_ = now;
    publish(t, node.health());
  }

  /// The last word: why the loop ended.
  void finish(const Node& node, transport::Transport& t, int code, const std::string& why) {
    if (name_.empty()) return;
    Health health = node.health();
    if (code != 0) health.level = transport::ros::DiagnosticStatus::kError;
    health.message = why;
    health.values.emplace_back("exit code", std::to_string(code));
    try {
      publish(t, health);
    } catch (const transport::TransportError&) {
      // The loop's outcome stands whatever its last report does.
    }
  }

 private:
  void publish(transport::Transport& t, const Health& health) {
    transport::ros::DiagnosticStatus status;
    status.level = health.level;
    status.name = name_;
    status.message = health.message;
    status.hardware_id = host_;
    for (const auto& [key, value] : health.values) status.values.push_back({key, value});
    std::uint64_t troubled = 0;
    for (const transport::Topic topic : transport::kAllTopics) {
      const transport::ReceiveCounters c = t.counters(topic);
      if (c.accepted + c.malformed + c.foreign + c.refused == 0) continue;
      const std::string name = transport::short_name(topic);
      status.values.push_back({name + " accepted", std::to_string(c.accepted)});
      status.values.push_back({name + " malformed", std::to_string(c.malformed)});
      status.values.push_back({name + " foreign", std::to_string(c.foreign)});
      status.values.push_back({name + " refused", std::to_string(c.refused)});
      troubled += c.malformed + c.foreign + c.refused;
    }
    if (troubled > troubled_ && status.level == transport::ros::DiagnosticStatus::kOk) {
      status.level = transport::ros::DiagnosticStatus::kWarn;
      status.message += "; " + std::to_string(troubled - troubled_) +
                        " sample(s) dropped as malformed, foreign or refused since the last report";
    }
    troubled_ = troubled;
    transport::DiagnosticArrayMsg m;
    m.header.stamp = transport::ros::wall_clock_now();
    m.status.push_back(std::move(status));
    t.publish(m);
  }

  static std::string host_name() {
    std::array<char, 256> name{};
    if (gethostname(name.data(), name.size() - 1) != 0) return "";
    return name.data();
  }

  std::string name_;
  std::chrono::milliseconds period_;
  std::string host_;
  std::optional<Clock::time_point> last_;
  std::uint64_t troubled_ = 0;
};

// Lets one thread at a time into the node: the loop's own thread (on its period, or woken) or a
// vendor's delivery thread (the arrival hook), whichever has news. A delivery thread that finds the
// node busy leaves a request behind, and the thread inside polls once more before it leaves, so no
// news waits for the next period; it must not block: a node's own publish can deliver to its own
// reader on the same thread. The own thread waits for the thread inside to leave and then polls
// itself, since only it may make the calls a delivery thread defers (Transport::run_deferred).
class PollGate {
 public:
  /// On a delivery thread.
  template <typename Poll>
  void run(Poll&& poll) {
    requested_.store(true);
    for (;;) {
      bool idle = false;
      if (!busy_.compare_exchange_strong(idle, true)) return;
      poll_while_requested(poll);
      if (closed_.load() || !requested_.load()) return;
    }
  }

  /// On the loop's own thread: polls at least once, itself.
  template <typename Poll>
  void run_own(Poll&& poll) {
    enter();
    if (closed_.load()) {
      leave();
      return;
    }
    requested_.store(true);
    poll_while_requested(poll);
  }

  /// Waits for the thread inside to leave and lets no one in again.
  void close() {
    enter();
    closed_.store(true);
  }

 private:
  template <typename Poll>
  void poll_while_requested(Poll& poll) {
    while (requested_.exchange(false) && !closed_.load()) poll();
    leave();
  }

  void enter() {
    for (bool idle = false; !busy_.compare_exchange_strong(idle, true); idle = false)
      busy_.wait(true);
  }

  void leave() {
    busy_.store(false);
    busy_.notify_all();
  }

  std::atomic<bool> busy_{false};
  std::atomic<bool> requested_{false};
  std::atomic<bool> closed_{false};
};

}  // namespace

int run_node(Node& node,
             transport::Transport& transport,
             const RunLoopOptions& options,
             const std::function<void(const NodeEvent&)>& sink,
             const std::atomic<bool>& stop) {
  RefusalReport refusals;
  DiagnosticsReport diagnostics(options.diagnostics_name, options.diagnostics_period);
  PollGate gate;
  enum class Ending { kNone, kDone, kIdle, kFailed };
  std::atomic<Ending> ending{Ending::kNone};
  std::exception_ptr failure;  // written inside the gate, read after close()
  // `own_thread`: what a delivery thread deferred is made here, on the loop's thread only (made on
  // a delivery thread it would only be deferred again).
  auto poll = [&](bool own_thread) {
    if (ending.load() != Ending::kNone) return;
    try {
      if (own_thread) transport.run_deferred();
      const Clock::time_point now = Clock::now();
      node.poll(now);
      for (const NodeEvent& e : node.events().take())
        if (sink) sink(e);
      refusals.check(transport, sink);
      diagnostics.tick(node, transport, now);
      if (node.done())
        ending = Ending::kDone;
      else if (now - node.last_progress() > options.idle_timeout)
        ending = Ending::kIdle;
    } catch (...) {
      failure = std::current_exception();
      ending = Ending::kFailed;
    }
    // Answered on a delivery thread: the loop's thread must see the end now, not a period later.
    if (ending.load() != Ending::kNone) transport.wake();
  };
  const bool in_callback = options.answer_in_callback &&
                           transport.set_arrival_hook([&] { gate.run([&] { poll(false); }); });
  const auto poll_here = [&] { poll(true); };
  gate.run_own(poll_here);
  bool stopped = false;
  while (ending.load() == Ending::kNone) {
    if (stop.load()) {
      stopped = true;
      break;
    }
    (void)transport.wait(options.poll_period);
    gate.run_own(poll_here);
  }
  gate.close();
  if (in_callback) (void)transport.set_arrival_hook({});
  if (failure) {
    diagnostics.finish(node, transport, 1, "failed");
    std::rethrow_exception(failure);
  }
  if (stopped) {
    const std::string why = "stopped by a signal before the mission ended";
    if (sink) sink({EventLevel::kWarn, why});
    diagnostics.finish(node, transport, 130, why);
    return 130;
  }
  if (ending.load() == Ending::kIdle) {
    const std::string why =
        "no progress for " + std::to_string(options.idle_timeout.count()) + " ms: giving up";
    if (sink) sink({EventLevel::kError, why});
    diagnostics.finish(node, transport, 1, why);
    return 1;
  }
  const int code = node.exit_code();
  diagnostics.finish(node, transport, code, code == 0 ? "finished" : "gave up");
  std::this_thread::sleep_for(options.linger);
  refusals.check(transport, sink);
  return code;
}

}  // namespace beliefguard::services
