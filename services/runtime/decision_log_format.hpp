// The arbiter's write-ahead decision log (decisions.jsonl): one typed record per kind of line, one
// writer and one reader. The arbiter, its resume, check-log and the launcher's report all use
// these.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "beliefguard/synthesis/fallback_policy.hpp"

namespace beliefguard::services {

/// A fallback's cause (FallbackCause, fallback_policy.hpp) in the log: "late", "lost",
/// "inconsistent", "belief_mismatch", "agent_clash", "arbiter_clash".
std::string_view to_string(FallbackCause cause);
std::optional<FallbackCause> fallback_cause_from_string(std::string_view text);

/// {"event":"start",…}: the first line, what the mission is.
struct LogStart {
  std::string scenario;  // the scenario or model file
  std::string mission;   // the mission identity (16 hex digits)
  std::string model;     // "grid" | "flat" ("" when absent)
  std::uint64_t seed = 0;
  std::string algorithm;
  std::string lookahead;
  std::optional<std::uint32_t> fallback;  // the declared fallback joint action (null: none)
  std::optional<std::uint64_t> step_timeout_ms;
  std::vector<std::string> robots;
  bool operator==(const LogStart&) const = default;
};

/// One line per step, written before its command is published: a checked decision or a fallback.
/// Fields a hand-written or older line may leave out read as the defaults here; a field that is
/// there must have its type.
struct LogDecision {
  std::uint32_t step = 0;
  std::optional<std::uint32_t> proposed;  // null: no proposal arrived (a fallback)
  std::optional<std::string> source;      // the proposal's source
  std::uint32_t command = 0;              // the commanded joint action
  std::vector<std::string> moves;         // each agent's local action, by name
  bool fallback = false;
  bool filtered = false;
  std::optional<bool> feasible;        // null for a fallback
  std::string reason;                  // free text
  std::optional<FallbackCause> cause;  // a fallback's (absent in logs older than the field)
  // A checked decision's report (written when fallback is false):
  std::optional<bool> proposal_admissible;
  std::optional<bool> constraint_violation;
  std::vector<double> h;  // h_k(b^t) per constraint; a non-finite value is written null, read NaN
  std::optional<double> h_min;   // null when not finite
  std::optional<double> margin;  // of the commanded action; null when it has none
  std::optional<std::uint32_t> belief_replica;
  // Both kinds:
  std::optional<std::uint64_t> belief_digest;             // the belief decided on
  std::map<std::uint32_t, std::uint64_t> digests;         // replica → digest heard for the step
  std::optional<std::uint64_t> belief_safety_violations;  // the count so far …
  std::optional<std::uint32_t> judged_through;  // … and the beliefs it covers (written with it)
  bool operator==(const LogDecision&) const = default;
};

/// {"event":"resume",…}: a restarted arbiter continues the mission.
struct LogResume {
  std::uint32_t next_step = 0;
  std::uint64_t decisions = 0;
  std::uint64_t resumes = 0;  // this one included
  bool operator==(const LogResume&) const = default;
};

/// {"event":"agent_lost",…}. The measurements read 0 when absent.
struct LogAgentLost {
  std::string agent;
  std::uint32_t step = 0;
  std::int64_t silent_ms = 0;
  std::int64_t stalled_ms = 0;
  std::int32_t alive_writers = 0;
  std::int32_t alive_writers_peak = 0;
  bool operator==(const LogAgentLost&) const = default;
};

/// {"event":"agent_back",…}.
struct LogAgentBack {
  std::string agent;
  std::uint32_t step = 0;
  std::string evidence;
  std::string incarnation;
  bool operator==(const LogAgentBack&) const = default;
};

/// {"event":"agent_clash",…}: two live processes claim `agent`.
struct LogAgentClash {
  std::string agent;
  std::uint32_t step = 0;
  std::vector<std::string> incarnations;
  bool operator==(const LogAgentClash&) const = default;
};

/// {"event":"arbiter_clash",…}: another live arbiter was heard.
struct LogArbiterClash {
  std::uint32_t step = 0;
  std::vector<std::string> incarnations;
  std::string self;  // this arbiter's incarnation
  bool operator==(const LogArbiterClash&) const = default;
};

/// {"event":"end",…}: the world's outcome and the arbiter's counters. Counters read 0 when absent.
struct LogEnd {
  std::string outcome;
  std::uint64_t steps = 0;
  std::uint64_t decisions = 0;
  std::uint64_t interventions = 0;
  std::uint64_t constraint_violations = 0;
  std::uint64_t belief_safety_violations = 0;
  std::uint64_t fallbacks = 0;
  std::uint64_t dropped_proposals = 0;
  std::uint64_t agents_lost = 0;
  std::uint64_t agent_clashes = 0;
  bool operator==(const LogEnd&) const = default;
};

using DecisionLogRecord = std::variant<LogStart,
                                       LogDecision,
                                       LogResume,
                                       LogAgentLost,
                                       LogAgentBack,
                                       LogAgentClash,
                                       LogArbiterClash,
                                       LogEnd>;

/// A line that is not one this project writes. what() is "PLACE: error: DETAIL".
class DecisionLogError : public std::invalid_argument {
 public:
  DecisionLogError(std::string place, std::string detail);
  const std::string& place() const { return place_; }    // "FILE:LINE"
  const std::string& detail() const { return detail_; }  // names the field and its value

 private:
  std::string place_;
  std::string detail_;
};

/// The line for `record`, without its newline. Doubles keep 17 significant digits (they
/// round-trip bit for bit), strings are escaped as the rest of the CLI's JSON.
std::string to_json_line(const DecisionLogRecord& record);

/// Parses one line; `place` ("FILE:LINE") goes into the error. Unknown event kinds are errors:
/// every line kind is written here, so an unknown one is a log this project did not write.
/// Unknown fields are ignored.
DecisionLogRecord parse_decision_log_line(const std::string& text, const std::string& place);

/// Writes whole lines, each flushed before write() returns (the log is write-ahead).
class DecisionLogWriter {
 public:
  explicit DecisionLogWriter(std::ostream* out) : out_(out) {}  // null: writes nothing
  /// False when the stream could not take the line.
  bool write(const DecisionLogRecord& record);
  bool enabled() const { return out_ != nullptr; }

 private:
  std::ostream* out_;
};

/// One parsed line and its number (1-based; empty lines are skipped).
struct DecisionLogEntry {
  std::size_t line = 0;
  DecisionLogRecord record;
};

/// The longest line a reader takes: the arbiter's are a few hundred bytes (one h per constraint).
inline constexpr std::size_t kMaxLogLineBytes = std::size_t{1} << 20;

/// Hands each line to `take` as it is parsed (a long log is never held whole); throws
/// DecisionLogError at the first line that does not parse, is longer than kMaxLogLineBytes, holds
/// a NUL byte, or cannot be read.
void for_each_decision_log_line(std::istream& in,
                                const std::string& where,
                                const std::function<void(const DecisionLogEntry&)>& take);
/// Every line of the log; throws DecisionLogError at the first line that does not parse (`where`
/// names the source in the error).
std::vector<DecisionLogEntry> read_decision_log(std::istream& in, const std::string& where);
/// As above, from a file; a file that cannot be opened is a DecisionLogError too.
std::vector<DecisionLogEntry> read_decision_log(const std::filesystem::path& path);

}  // namespace beliefguard::services
