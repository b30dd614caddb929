// `beliefguard check-log`: audits a mission's decision log (and, when given, what the robots
// executed) for the promises the service makes — every step decided once, every command checked
// or a fallback with its reason, replicas agreeing bit for bit. The launcher runs the same audit.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace beliefguard::cli {

struct DecisionLogAudit {
  std::uint64_t lines = 0;
  std::uint64_t decisions = 0;  // decision lines (a re-logged step counts once)
  std::uint64_t fallbacks = 0;
  std::uint64_t relogged = 0;  // a step logged again with the same command (a restarted arbiter)
  std::uint64_t executed_steps = 0;  // lines of the executed log, when one was given
  std::uint64_t unchecked = 0;       // executed joint actions the log does not show checked
  std::optional<std::uint64_t> last_step;
  std::optional<std::string> outcome;  // the end line's
  /// Every problem found, each naming the line (or step) and the values: empty = the log keeps
  /// every promise.
  std::vector<std::string> problems;
};

/// The file is not a decision log at all: it is empty, or its first line is not the start line the
/// arbiter writes before anything else (check-log's exit code 2, unreadable input).
class NotADecisionLog : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Audits `decision_log` (JSON lines as the arbiter writes them); `executed_log` ("" = none) has
/// "STEP JOINT_ACTION" lines as `beliefguard-world --executed-log` writes them. Throws
/// NotADecisionLog for a file that is not one, std::runtime_error when a file cannot be read.
DecisionLogAudit audit_decision_log(const std::string& decision_log,
                                    const std::string& executed_log);

struct CheckLogOptions {
  std::string path;      // a decisions.jsonl, or a `beliefguard run --out` folder
  std::string executed;  // default: executed.txt beside the log, when it exists
  bool json = false;
};
/// 0 the log keeps every promise, 1 problems found (listed), 2 unreadable input.
int run_check_log(const CheckLogOptions& options, std::ostream& out, std::ostream& err);

}  // namespace beliefguard::cli
