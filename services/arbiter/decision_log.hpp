// Reading back the arbiter's decision log: a restarted arbiter resumes from what its predecessor
// logged (the log is written ahead of every command, so it holds every command ever published).
#pragma once

#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/transport/messages.hpp"
#include "decision_log_format.hpp"

namespace beliefguard::services {

/// One logged decision: the command exactly as it was published, and what the counters need.
struct LoggedDecision {
  transport::CommandMsg command;
  // the belief it was decided on (none for some fallbacks)
  std::optional<std::uint64_t> belief_digest;
  bool constraint_violation = false;
  std::optional<FallbackCause> cause;  // a fallback's: what the latch is restored from
};

/// What an earlier arbiter of the same mission logged.
struct DecisionLogState {
  std::string scenario;  // from the start line: the scenario or model file
  std::string mission;   // … and the mission identity (hex)
  std::uint64_t seed = 0;
  std::string algorithm;
  std::string lookahead;
  std::vector<LoggedDecision> decisions;        // steps 0, 1, … in order
  bool ended = false;                           // the end line is there: the mission is over
  std::size_t resumes = 0;                      // earlier resume lines
  std::uint64_t agents_lost = 0;                // agent_lost lines
  std::uint64_t agent_clashes = 0;              // agent_clash lines
  std::uint64_t belief_safety_violations = 0;   // as of the last decision line
  std::optional<std::uint32_t> judged_through;  // the beliefs that count covers
  std::vector<double> h_at_start;  // h_k(b^0), from step 0's line (empty if a fallback)
};

/// Parses a decision log (read_decision_log in decision_log_format.hpp) for a resume. Throws
/// DecisionLogError ("where:LINE: error: …") when a line is not one this project writes, steps
/// are not consecutive from 0, a joint action is out of range, a fallback has no cause, or there
/// is no start line first.
/// A final line without its newline must have been cut off by the crash: pass complete lines only
/// (complete_prefix).
DecisionLogState read_decision_log(std::istream& in,
                                   const std::string& where,
                                   std::size_t joint_actions);

/// Length of the longest prefix of `text` that ends with a newline (the lines written whole).
std::size_t complete_prefix(const std::string& text);

}  // namespace beliefguard::services
