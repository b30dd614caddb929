// What a service node tells its process about itself: events the main() turns into log lines, so
// the service logic stays free of logging and can be driven and inspected in a test.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace beliefguard::services {

enum class EventLevel { kInfo, kWarn, kError };

struct NodeEvent {
  EventLevel level = EventLevel::kInfo;
  std::string text;
};

/// A node appends events; its process takes them after every poll and logs them.
class EventQueue {
 public:
  void info(std::string text) { events_.push_back({EventLevel::kInfo, std::move(text)}); }
  void warn(std::string text) { events_.push_back({EventLevel::kWarn, std::move(text)}); }
  void error(std::string text) { events_.push_back({EventLevel::kError, std::move(text)}); }
  void push(NodeEvent event) { events_.push_back(std::move(event)); }
  std::vector<NodeEvent> take() { return std::exchange(events_, {}); }

 private:
  std::vector<NodeEvent> events_;
};

}  // namespace beliefguard::services
