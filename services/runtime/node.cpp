// The poll loop around a service node.
#include "node.hpp"

#include <string>
#include <thread>

namespace beliefguard::services {
namespace {
void drain(Node& node, const std::function<void(const NodeEvent&)>& sink) {
  for (const NodeEvent& e : node.events().take())
    if (sink) sink(e);
}
}  // namespace

int run_node(Node& node,
             transport::Transport& transport,
             const RunLoopOptions& options,
             const std::function<void(const NodeEvent&)>& sink,
             const std::atomic<bool>& stop) {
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
    if (!node.done() && now - node.last_progress() > options.idle_timeout) {
      if (sink)
        sink(
            {EventLevel::kError,
             "no progress for " + std::to_string(options.idle_timeout.count()) + " ms: giving up"});
      return 1;
    }
  }
  std::this_thread::sleep_for(options.linger);
  return node.exit_code();
}

}  // namespace beliefguard::services
