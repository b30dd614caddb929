// `beliefguard run --fault SPEC`: faults injected into a real multi-process mission, in the order
// given. Parsing and the "is it due" rule live here, apart from the process handling, so both are
// testable without spawning anything.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace beliefguard::cli {

/// One fault: ACTION:PROCESS@TRIGGER, e.g. `kill:belief-0@step=20`, `restart:belief-0@after=1500`,
/// `start:belief-2@step=10`.
///   kill     SIGKILL the process (kill -9): no goodbye, no flush beyond what it already wrote;
///   restart  start a killed process again with the same command line (its log is appended to);
///   start    a process not started at launch (the world does not wait for it), started when due.
///   step=N   due once the arbiter's decision log holds a decision for step N or later;
///   after=MS due MS milliseconds after the previous fault fired (after launch for the first).
struct FaultSpec {
  enum class Action { kKill, kRestart, kStart };
  enum class Trigger { kStep, kAfterMs };
  Action action = Action::kKill;
  std::string process;
  Trigger trigger = Trigger::kStep;
  std::uint64_t value = 0;
  std::string text;  // as the user wrote it
};

/// Parses one spec; throws std::invalid_argument naming the spec and what is wrong with it.
FaultSpec parse_fault(const std::string& text);

/// Checks the specs against the processes of the run: every name exists, a restart follows a kill
/// of the same process, a start names a process that is started nowhere else. Returns "" or why
/// not.
std::string check_fault_plan(const std::vector<FaultSpec>& plan,
                             const std::vector<std::string>& processes);

/// A soak's faults, drawn from `seed`: `count` kill/restart pairs of processes drawn from
/// `targets`, the kills spread evenly over steps [first_step, last_step], each restart 300–1500 ms
/// after its kill. Only one process is down at a time, and each restarted process has the span
/// between two kills to recover before the next one.
std::vector<FaultSpec> random_fault_plan(std::uint64_t seed,
                                         std::uint32_t count,
                                         const std::vector<std::string>& targets,
                                         std::uint64_t first_step,
                                         std::uint64_t last_step);

/// The steps a step-triggered fault of `plan` names, sorted, each once: the world holds the
/// mission after each (beliefguard-world --hold-after) until the launcher has fired what is due.
std::vector<std::uint64_t> step_holds(const std::vector<FaultSpec>& plan);

/// True for the belief replicas ("belief-K").
bool is_belief_replica(const std::string& process);

/// Faults fire one after another: fault i is due when fault i−1 has fired and its own trigger
/// holds.
class FaultSchedule {
 public:
  using Clock = std::chrono::steady_clock;
  FaultSchedule(std::vector<FaultSpec> plan, Clock::time_point launched);

  /// The next fault if it is due now, given the highest decided step (nullopt: none decided yet)
  /// and the belief replicas still catching up after a restart or late start (see held_for).
  std::optional<FaultSpec> due(Clock::time_point now,
                               std::optional<std::uint64_t> decided_step,
                               const std::vector<std::string>& catching_up = {}) const;
  /// Replicas survive one replica's death at a time: the next fault, if it kills a belief replica,
  /// is held while another replica is still catching up (it would kill the last one with a current
  /// belief). Returns the replica it waits for, or "".
  std::string held_for(const std::vector<std::string>& catching_up) const;
  /// Marks the next fault fired at `now` (after the caller carried it out).
  void fired(Clock::time_point now);
  std::size_t fired_count() const { return next_; }
  const std::vector<FaultSpec>& plan() const { return plan_; }
  bool finished() const { return next_ >= plan_.size(); }

 private:
  std::vector<FaultSpec> plan_;
  std::size_t next_ = 0;
  Clock::time_point last_fired_;
};

}  // namespace beliefguard::cli
