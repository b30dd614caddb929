// The launcher's wait loop: starts the mission's processes, follows the decision log, injects the
// --fault plan when due and stops everybody when the mission is over, timed out or interrupted.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "fault_plan.hpp"
#include "run_report.hpp"

namespace beliefguard::cli {

/// DDS histories hold 1000 samples a topic, some writers sending more than one a step: memory is
/// judged from this many steps into an incarnation.
inline constexpr std::uint64_t kHistoryFilledSteps = 1200;

/// One process of the mission, as started. The first is the world: it opens the mission.
struct ProcessSpec {
  std::string name;
  std::vector<std::string> argv;
  bool deferred = false;  // started by a `start` fault, not at launch
};

struct SupervisorOptions {
  std::filesystem::path out_dir;       // NAME.log of each process and pids.txt
  std::filesystem::path decision_log;  // the arbiter's, followed as it grows
  std::uint64_t step_limit = 0;        // the mission's
  std::chrono::seconds timeout{600};   // the whole mission, start-up included
  std::chrono::seconds stop_after{0};  // a time bound that is not a failure (0: none)
  std::chrono::milliseconds step_timeout{5000};
  bool soak = false;   // no fault is injected once the mission is over
  bool hosts = false;  // --placement: the others discover each other before the world starts
  /// The steps after which the world holds the mission (its --hold-after, sorted, unique): each
  /// is released with a SIGUSR1 once every step fault due by then has fired.
  std::vector<std::uint64_t> holds;
};

struct SupervisedRun {
  bool spawn_failed = false;
  bool timed_out = false;
  bool bounded_stop = false;
  bool interrupted = false;       // SIGINT or SIGTERM to the launcher
  bool world_killed = false;      // a fault killed the world for good: the rest were stopped
  std::vector<FiredFault> fired;  // fired[i] is plan[i] as carried out
  std::optional<std::uint64_t> decided_at_stop;
  std::vector<ProcessRecord> processes;  // in the order given
};

/// Runs `processes` to the end under `plan` (checked by check_fault_plan). SIGINT and SIGTERM stop
/// every process instead of the launcher alone. Progress and faults are reported on `err`.
SupervisedRun supervise(const SupervisorOptions& options,
                        const std::vector<ProcessSpec>& processes,
                        const std::vector<FaultSpec>& plan,
                        std::ostream& err);

}  // namespace beliefguard::cli
