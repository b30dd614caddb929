// The poll loop around a service node.
#include "node.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <thread>

namespace beliefguard::services {
namespace {
void drain(Node& node, const std::function<void(const NodeEvent&)>& sink) {
  for (const NodeEvent& e : node.events().take())
    if (sink) sink(e);
}
}  // namespace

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

}  // namespace

int run_node(Node& node,
             transport::Transport& transport,
             const RunLoopOptions& options,
             const std::function<void(const NodeEvent&)>& sink,
             const std::atomic<bool>& stop) {
  RefusalReport refusals;
  node.poll(Clock::now());
  drain(node, sink);
  while (!node.done()) {
    if (stop.load()) {
      if (sink) sink({EventLevel::kWarn, "stopped by a signal before the mission ended"});
      return 130;
    }
    (void)transport.wait(options.poll_period);
    const Clock::time_point now = Clock::now();
    node.poll(now);
    drain(node, sink);
    refusals.check(transport, sink);
    if (!node.done() && now - node.last_progress() > options.idle_timeout) {
      if (sink)
        sink(
            {EventLevel::kError,
             "no progress for " + std::to_string(options.idle_timeout.count()) + " ms: giving up"});
      return 1;
    }
  }
  std::this_thread::sleep_for(options.linger);
  refusals.check(transport, sink);
  return node.exit_code();
}

}  // namespace beliefguard::services
