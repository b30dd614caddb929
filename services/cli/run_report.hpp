// What `beliefguard run` tells the user once every process has stopped: the mission's outcome from
// the arbiter's decision log, each process's record, the faults, as one JSON line or as text.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/sim/mission.hpp"
#include "fault_plan.hpp"
#include "memory_growth.hpp"

namespace beliefguard::cli {

/// The arbiter's end line: it carries the world's outcome and the arbiter's own counters.
struct MissionEnd {
  std::string outcome = "none";  // "none": the log holds no end line
  std::uint64_t steps = 0;
  std::uint64_t interventions = 0;
  std::uint64_t constraint_violations = 0;
  std::uint64_t belief_safety_violations = 0;
};

/// A decision log read once the mission is over.
struct DecisionLogRead {
  MissionEnd end;                       // the last end line's (MissionEnd{} when it has none)
  std::vector<sim::LoggedStep> logged;  // every command line, in the log's order
  std::vector<std::string> errors;      // "FILE:LINE: error: …" for each line skipped
};
/// A missing file reads as an empty log; a line that does not parse is skipped and named in
/// `errors` (the rest of the log still counts).
DecisionLogRead read_decision_log(const std::filesystem::path& decision_log);

struct FiredFault {
  std::string spec;
  std::optional<std::uint64_t> step;  // the highest decided step when it fired
  std::int64_t ms = 0;                // since launch
  std::string note;                   // why it could not be carried out ("" = carried out)
};

struct ProcessRecord {
  std::string name;
  std::optional<int> exit;  // of the last incarnation: exit code, or 128 + signal
  int starts = 0;
  int killed = 0;            // incarnations ended by a `kill` fault
  bool deferred = false;     // started by a `start` fault, not at launch
  bool killed_last = false;  // the last incarnation was ended by a fault (not a failure)
  std::uint64_t peak_rss_kb = 0;
  std::optional<services::MemoryGrowth> memory;  // of the incarnation with the longest judged span
};

struct KillCount {
  std::uint64_t kills = 0;     // kill faults carried out
  std::uint64_t survived = 0;  // of those, the ones the mission went on after
};

/// A kill is survived when the mission decided further steps after the process came back — or,
/// when the mission ended before its restart was due, when it went on to its end after the kill.
/// `fired[i]` is `plan[i]` as it was carried out.
KillCount count_kills(const std::vector<FaultSpec>& plan,
                      const std::vector<FiredFault>& fired,
                      std::optional<std::uint64_t> decided_at_stop,
                      const std::string& outcome);

struct RunReport {
  // The run asked for.
  std::string mission_name;
  std::string dds;
  std::uint32_t domain = 0;
  std::uint64_t seed = 0;
  std::uint32_t replicas = 0;
  bool soak = false;
  bool picture = false;  // mission.svg was drawn (a grid scenario)
  std::string out_dir;
  std::uint64_t memory_judged_after_steps = 0;  // of each incarnation, before its span starts
  // What happened.
  MissionEnd end;
  bool bounded_stop = false;  // the time bound stopped every process (a soak)
  std::vector<ProcessRecord> processes;
  std::vector<FiredFault> faults;
  std::vector<std::string> not_fired;  // the plan's faults after them: their trigger never came
  std::uint64_t steps_decided = 0;     // steps the decision log holds (the steps without an end)
  std::uint64_t executed_steps = 0;
  std::uint64_t unchecked_commands = 0;
  KillCount kills;
};

/// One line of JSON (ends in '\n'), the shape `--json` promises.
std::string run_report_json(const RunReport& report);
/// The human summary; the memory table for a soak.
std::string run_report_text(const RunReport& report);

}  // namespace beliefguard::cli
