// Fault specs: ACTION:PROCESS@step=N | ACTION:PROCESS@after=MS.
#include "fault_plan.hpp"

#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>

#include "beliefguard/transport/process_names.hpp"

namespace beliefguard::cli {
namespace {

std::uint64_t parse_count(const std::string& spec, const std::string& digits) {
  if (digits.empty() || digits.size() > 12 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    throw std::invalid_argument("--fault " + spec + ": '" + digits +
                                "' is not a non-negative integer");
  return std::stoull(digits);
}

}  // namespace

FaultSpec parse_fault(const std::string& text) {
  const std::string usage =
      " (expected ACTION:PROCESS@step=N or ACTION:PROCESS@after=MS, ACTION kill|restart|start)";
  const auto colon = text.find(':');
  const auto at = text.find('@');
  if (colon == std::string::npos || at == std::string::npos || at < colon)
    throw std::invalid_argument("--fault " + text + ": not a fault spec" + usage);
  FaultSpec f;
  f.text = text;
  const std::string action = text.substr(0, colon);
  if (action == "kill") {
    f.action = FaultSpec::Action::kKill;
  } else if (action == "restart") {
    f.action = FaultSpec::Action::kRestart;
  } else if (action == "start") {
    f.action = FaultSpec::Action::kStart;
  } else {
    throw std::invalid_argument("--fault " + text + ": unknown action '" + action + "'" + usage);
  }
  f.process = text.substr(colon + 1, at - colon - 1);
  if (f.process.empty())
    throw std::invalid_argument("--fault " + text + ": no process named" + usage);
  const std::string trigger = text.substr(at + 1);
  const auto eq = trigger.find('=');
  const std::string kind = trigger.substr(0, eq);
  if (eq == std::string::npos || (kind != "step" && kind != "after"))
    throw std::invalid_argument("--fault " + text + ": unknown trigger '" + trigger + "'" + usage);
  f.trigger = kind == "step" ? FaultSpec::Trigger::kStep : FaultSpec::Trigger::kAfterMs;
  f.value = parse_count(text, trigger.substr(eq + 1));
  return f;
}

std::string check_fault_plan(const std::vector<FaultSpec>& plan,
                             const std::vector<std::string>& processes) {
  const std::set<std::string> known(processes.begin(), processes.end());
  std::set<std::string> down;     // killed and not restarted yet
  std::set<std::string> started;  // named by a start fault
  for (const FaultSpec& f : plan) {
    if (!known.count(f.process)) {
      std::string names;
      for (const std::string& p : processes) names += (names.empty() ? "" : ", ") + p;
      return "--fault " + f.text + ": no process '" + f.process +
             "' in this run (processes: " + names + ")";
    }
    switch (f.action) {
      case FaultSpec::Action::kKill:
        if (down.count(f.process))
          return "--fault " + f.text + ": " + f.process + " is already killed";
        down.insert(f.process);
        break;
      case FaultSpec::Action::kRestart:
        if (!down.count(f.process))
          return "--fault " + f.text + ": restart without an earlier kill of " + f.process;
        down.erase(f.process);
        break;
      case FaultSpec::Action::kStart:
        if (started.count(f.process) || down.count(f.process))
          return "--fault " + f.text + ": start must be the first fault naming " + f.process;
        for (const FaultSpec& g : plan) {
          if (&g == &f) break;
          if (g.process == f.process)
            return "--fault " + f.text + ": start must be the first fault naming " + f.process;
        }
        started.insert(f.process);
        break;
    }
  }
  return "";
}

std::vector<FaultSpec> random_fault_plan(std::uint64_t seed,
                                         std::uint32_t count,
                                         const std::vector<std::string>& targets,
                                         std::uint64_t first_step,
                                         std::uint64_t last_step) {
  std::vector<FaultSpec> plan;
  if (targets.empty() || count == 0 || last_step < first_step) return plan;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, targets.size() - 1);
  std::uniform_int_distribution<std::uint64_t> pause(300, 1500);
  const std::uint64_t span = last_step - first_step;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::string& who = targets[pick(rng)];
    const std::uint64_t step =
        first_step + span * i / std::max<std::uint32_t>(1, count - 1 + (count == 1));
    plan.push_back(parse_fault("kill:" + who + "@step=" + std::to_string(step)));
    plan.push_back(parse_fault("restart:" + who + "@after=" + std::to_string(pause(rng))));
  }
  return plan;
}

FaultSchedule::FaultSchedule(std::vector<FaultSpec> plan, Clock::time_point launched)
    : plan_(std::move(plan)), last_fired_(launched) {}

std::vector<std::uint64_t> step_holds(const std::vector<FaultSpec>& plan) {
  std::vector<std::uint64_t> holds;
  for (const FaultSpec& f : plan)
    if (f.trigger == FaultSpec::Trigger::kStep) holds.push_back(f.value);
  std::sort(holds.begin(), holds.end());
  holds.erase(std::unique(holds.begin(), holds.end()), holds.end());
  return holds;
}

bool is_belief_replica(const std::string& process) {
  return transport::is_replica_process(process);
}

std::string FaultSchedule::held_for(const std::vector<std::string>& catching_up) const {
  if (finished()) return "";
  const FaultSpec& f = plan_[next_];
  if (f.action != FaultSpec::Action::kKill || !is_belief_replica(f.process)) return "";
  for (const std::string& other : catching_up)
    if (other != f.process) return other;
  return "";
}

std::optional<FaultSpec> FaultSchedule::due(Clock::time_point now,
                                            std::optional<std::uint64_t> decided_step,
                                            const std::vector<std::string>& catching_up) const {
  if (finished() || !held_for(catching_up).empty()) return std::nullopt;
  const FaultSpec& f = plan_[next_];
  if (f.trigger == FaultSpec::Trigger::kStep) {
    if (decided_step && *decided_step >= f.value) return f;
    return std::nullopt;
  }
  if (now - last_fired_ >= std::chrono::milliseconds(f.value)) return f;
  return std::nullopt;
}

void FaultSchedule::fired(Clock::time_point now) {
  if (finished()) return;
  ++next_;
  last_fired_ = now;
}

}  // namespace beliefguard::cli
