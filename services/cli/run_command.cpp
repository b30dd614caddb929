// The launcher: one process per service, supervised to the mission's end (supervisor.hpp), the
// outcome from the arbiter's decision log, replayed for the picture, reported (run_report.hpp).
#include "run_command.hpp"

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "beliefguard/config/mission_loader.hpp"
#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/grid_mission_model.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/sim/mission_svg.hpp"
#include "beliefguard/transport/process_names.hpp"
#include "commands.hpp"
#include "decision_log_check.hpp"
#include "fault_plan.hpp"
#include "keyring.hpp"
#include "option_checks.hpp"
#include "placement.hpp"
#include "run_report.hpp"
#include "supervisor.hpp"

namespace beliefguard::cli {
namespace {

namespace fs = std::filesystem;

fs::path self_dir() {
  if (const char* env = std::getenv("BELIEFGUARD_BIN_DIR"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

fs::path default_source_path(const std::string& relative) {
  if (fs::exists(relative)) return fs::absolute(relative);
  return fs::path(BELIEFGUARD_SOURCE_DIR) / relative;
}

struct LoadedMission {
  MissionFiles files;
  std::unique_ptr<sim::MissionModel> mission;
  std::optional<GridScenario> scenario;  // the grid's, for the picture
  std::string name;
};

// Every process loads the same files; loading them here first refuses bad ones before anything
// starts.
std::optional<LoadedMission> load_run_mission(const RunOptions& o, std::ostream& err) {
  LoadedMission m;
  if (o.model.empty()) {
    const std::string shipped =
        o.soak ? "deploy/scenarios/soak-12x12.yaml" : "deploy/scenarios/subt-12x12.yaml";
    m.files.scenario =
        (o.scenario.empty() ? default_source_path(shipped) : fs::absolute(o.scenario)).string();
  } else {
    m.files.model = fs::absolute(o.model).string();
    if (!o.spec.empty()) m.files.spec = fs::absolute(o.spec).string();
    if (o.steps > 0) m.files.steps = o.steps;
  }
  if (!o.algorithm.empty()) m.files.algorithm = algorithm_from_string(o.algorithm);
  m.files.search = search_from_string(o.search);
  try {
    m.mission = load_mission(m.files);
    if (!m.files.scenario.empty()) m.scenario = load_scenario(m.files.scenario);
  } catch (const std::exception& e) {
    err << e.what() << '\n';
    return std::nullopt;
  }
  m.name = m.scenario ? m.scenario->name : fs::path(m.files.model).stem().string();
  return m;
}

// What the files alone cannot tell: the options' combinations.
bool valid_options(const RunOptions& o, const LoadedMission& m, std::ostream& err) {
  if (!services::find_deployment(o.dds)) {
    err << "beliefguard run: --dds " << o.dds << ": expected "
        << services::one_of(services::deployment_names()) << "\n";
    return false;
  }
  if (const auto d = services::find_deployment(o.dds);
      !o.secure.empty() && d->agents != d->services) {
    err << "beliefguard run: --secure with --dds " << o.dds << ": secure handshakes between "
        << d->agents << " and " << d->services
        << " participants fail now and then on the Debian 12 versions (in 2 of 5 secure missions "
           "measured here a pair of processes never matched and the mission stalled); run a "
           "secure mission on one vendor (docs/security.md)\n";
    return false;
  }
  if (o.world_external && m.scenario) {
    err << "beliefguard run: --world external: the grid's world is the case study's simulator; a "
           "world of your own robots needs a --model mission\n";
    return false;
  }
  if (o.world_external && !o.external_agents) {
    err << "beliefguard run: --world external: the robots sense and act themselves, so they are "
           "the "
           "agents: add --external-agents (idl/beliefguard/AGENT.md)\n";
    return false;
  }
  return true;
}

struct RunPaths {
  fs::path out_dir, qos_dir, bin, decision_log, executed_log;
};

std::optional<RunPaths> prepare_out_dir(const RunOptions& o, std::ostream& err) {
  RunPaths p;
  p.out_dir = fs::absolute(o.out_dir);
  std::error_code ec;
  fs::create_directories(p.out_dir, ec);
  if (ec) {
    err << "beliefguard run: --out " << o.out_dir << ": " << ec.message() << '\n';
    return std::nullopt;
  }
  // Every process writes its log here: a folder that takes no file is refused before any starts.
  if (const std::string why = services::why_not_writable_dir(p.out_dir.string()); !why.empty()) {
    err << "beliefguard run: --out " << why << '\n';
    return std::nullopt;
  }
  p.qos_dir = o.qos_dir.empty() ? default_source_path("deploy/qos") : fs::absolute(o.qos_dir);
  p.bin = self_dir();
  p.decision_log = p.out_dir / "decisions.jsonl";
  fs::remove(p.decision_log, ec);  // the arbiter appends: one mission per log
  p.executed_log = p.out_dir / "executed.txt";
  fs::remove(p.executed_log, ec);
  fs::remove(p.out_dir / "mission.svg", ec);  // the summary names it only when this run drew it
  return p;
}

// The flags every process of the mission shares.
std::vector<std::string> common_argv(const RunOptions& o,
                                     const MissionFiles& files,
                                     const RunPaths& paths,
                                     const std::string& exe,
                                     const std::string& vendor) {
  std::vector<std::string> a{(paths.bin / exe).string(),
                             "--seed",
                             std::to_string(o.seed),
                             "--dds",
                             vendor,
                             "--domain",
                             std::to_string(o.domain),
                             "--step-timeout-ms",
                             std::to_string(o.step_timeout_ms),
                             "--search",
                             o.search,
                             "--answer-in",
                             o.answer_in};
  if (files.model.empty()) {
    a.insert(a.end(), {"--scenario", files.scenario});
  } else {
    a.insert(a.end(), {"--model", files.model, "--spec", files.spec, "--steps",
                       std::to_string(*files.steps)});
  }
  // On one host everything is pinned to 127.0.0.1; across hosts the vendors discover by multicast
  // or peers.
  if (o.placement.empty() && o.peers.empty()) a.push_back("--loopback");
  if (!o.peers.empty()) a.insert(a.end(), {"--peers", o.peers});
  if (!o.secure.empty()) a.insert(a.end(), {"--secure", fs::absolute(o.secure).string()});
  if (!o.ros_namespace.empty()) a.insert(a.end(), {"--namespace", o.ros_namespace});
  const fs::path qos = paths.qos_dir / (vendor + ".xml");
  if (fs::exists(qos)) {
    a.push_back("--qos");
    a.push_back(qos.string());
  }
  return a;
}

// The deployment's vendor for the robots' processes and for the rest (transport/vendors.hpp).
std::string agents_vendor(const RunOptions& o) { return services::find_deployment(o.dds)->agents; }
std::string services_vendor(const RunOptions& o) {
  return services::find_deployment(o.dds)->services;
}

ProcessSpec world_process(const RunOptions& o, const LoadedMission& m, const RunPaths& paths) {
  ProcessSpec w{"world", common_argv(o, m.files, paths, "beliefguard-world", services_vendor(o))};
  const std::uint32_t start_timeout_ms =
      o.start_timeout_ms.value_or(o.secure.empty() ? 30000 : 120000);
  w.argv.insert(w.argv.end(), {"--replicas", std::to_string(o.replicas), "--executed-log",
                               paths.executed_log.string(), "--start-timeout-ms",
                               std::to_string(start_timeout_ms)});
  if (o.world_external) w.argv.push_back("--external");
  return w;
}

// The world first: it opens the mission.
std::vector<ProcessSpec> mission_processes(const RunOptions& o,
                                           const LoadedMission& m,
                                           const RunPaths& paths) {
  const auto spec = [&](std::string name, const std::string& exe, const std::string& vendor) {
    return ProcessSpec{std::move(name), common_argv(o, m.files, paths, exe, vendor)};
  };
  std::vector<ProcessSpec> processes{world_process(o, m, paths)};
  for (const std::string& name : m.mission->agent_names()) {
    if (o.external_agents) break;  // the world still waits for their ready heartbeats
    processes.push_back(
        spec(transport::agent_process(name), "beliefguard-agent", agents_vendor(o)));
    processes.back().argv.insert(processes.back().argv.end(), {"--agent", name});
  }
  for (std::uint32_t k = 0; k < o.replicas; ++k) {
    processes.push_back(
        spec(transport::replica_process(k), "beliefguard-belief", services_vendor(o)));
    processes.back().argv.insert(processes.back().argv.end(), {"--replica", std::to_string(k)});
  }
  processes.push_back(spec("planner", "beliefguard-planner", services_vendor(o)));
  if (o.external_planner)
    processes.back().argv.insert(processes.back().argv.end(), {"--source", "external"});
  processes.push_back(spec("arbiter", "beliefguard-arbiter", services_vendor(o)));
  processes.back().argv.insert(processes.back().argv.end(),
                               {"--algorithm", to_string(m.mission->algorithm()), "--decision-log",
                                paths.decision_log.string()});
  return processes;
}

// A secure mission's keyring must hold every process's identity and certificate for its vendor:
// checked before anything starts, with the keyring's own words.
bool check_keyring(const RunOptions& o,
                   const std::vector<ProcessSpec>& processes,
                   std::ostream& err) {
  if (o.secure.empty()) return true;
  try {
    for (const ProcessSpec& p : processes) {
      const auto dds = std::find(p.argv.begin(), p.argv.end(), "--dds");
      if (dds != p.argv.end() && dds + 1 != p.argv.end())
        (void)services::secure_participant(o.secure, p.name, *(dds + 1), o.domain, o.ros_namespace);
    }
  } catch (const std::exception& e) {
    err << "beliefguard run: --secure " << o.secure << ": " << e.what() << '\n';
    return false;
  }
  return true;
}

// --fault specs in order, then a soak's random ones: any process but the world (the ground truth)
// may die, the kills spread over the steps. Throws std::invalid_argument on a bad spec.
std::vector<FaultSpec> fault_plan(const RunOptions& o,
                                  std::uint64_t step_limit,
                                  const std::vector<ProcessSpec>& processes) {
  std::vector<FaultSpec> plan;
  for (const std::string& text : o.faults) plan.push_back(parse_fault(text));
  if (o.random_faults > 0) {
    std::vector<std::string> targets;
    for (const ProcessSpec& p : processes)
      if (p.name != "world") targets.push_back(p.name);
    const std::uint64_t last = step_limit > 20 ? step_limit * 9 / 10 : 10;
    for (FaultSpec& f : random_fault_plan(o.fault_seed, o.random_faults, targets, 10, last))
      plan.push_back(std::move(f));
  }
  return plan;
}

// Faults are checked against the processes before anything starts (a typo must not cost a
// mission); a process a fault starts is left out at launch, and the world does not wait for it.
std::optional<std::vector<FaultSpec>> plan_faults(const RunOptions& o,
                                                  std::uint64_t step_limit,
                                                  std::vector<ProcessSpec>& processes,
                                                  std::ostream& err) {
  std::vector<FaultSpec> plan;
  std::vector<std::string> names;
  names.reserve(processes.size());
  for (const ProcessSpec& p : processes) names.push_back(p.name);
  try {
    plan = fault_plan(o, step_limit, processes);
  } catch (const std::exception& e) {
    err << "beliefguard run: " << e.what() << '\n';
    return std::nullopt;
  }
  if (const std::string why = check_fault_plan(plan, names); !why.empty()) {
    err << "beliefguard run: " << why << '\n';
    return std::nullopt;
  }
  for (const FaultSpec& f : plan) {
    if (f.trigger != FaultSpec::Trigger::kStep || f.value < step_limit) continue;
    err << "beliefguard run: --fault " << f.text << ": the mission decides steps 0.."
        << step_limit - 1 << " at most (its step limit is " << step_limit << "): step " << f.value
        << " never comes\n";
    return std::nullopt;
  }
  // The world holds the mission after each step a fault names, until the launcher fired it.
  for (const std::uint64_t step : step_holds(plan))
    processes[0].argv.insert(processes[0].argv.end(), {"--hold-after", std::to_string(step)});
  for (const FaultSpec& f : plan) {
    if (f.action != FaultSpec::Action::kStart) continue;
    for (ProcessSpec& p : processes) {
      if (p.name != f.process) continue;
      if (p.name == "world") {
        err << "beliefguard run: --fault " << f.text
            << ": the world opens the mission, it cannot start late\n";
        return std::nullopt;
      }
      p.deferred = true;
      processes[0].argv.insert(processes[0].argv.end(), {"--skip-ready", p.name});
    }
  }
  return plan;
}

bool place_processes(const RunOptions& o, std::vector<ProcessSpec>& processes, std::ostream& err) {
  if (o.placement.empty()) return true;
  try {
    const Placement placement = read_placement(o.placement);
    for (ProcessSpec& p : processes) place(placement, p.name, p.argv);
  } catch (const std::exception& e) {
    err << "beliefguard run: --placement: " << e.what() << '\n';
    return false;
  }
  return true;
}

// The picture is the mission the log holds, lived again by the one mission engine: for a run
// that commanded what the policy decides it is byte for byte `simulate --svg` of the same seed.
void draw_mission(const RunOptions& o,
                  const LoadedMission& m,
                  const DecisionLogRead& log,
                  const fs::path& out_dir,
                  std::ostream& err) {
  if (!m.scenario || (log.logged.empty() && log.end.outcome == "none")) return;
  const sim::Policy policy = sim::policy_for(m.mission->algorithm());
  try {
    const grid::GridModel& model = dynamic_cast<const sim::GridMissionModel&>(*m.mission).grid();
    const sim::MissionResult picture =
        sim::replay_mission(model, m.scenario->mission, policy, o.seed, log.logged);
    sim::MissionSvgOptions svg;
    svg.title = sim::mission_title(m.scenario->name, policy, o.seed, m.scenario->mission.lookahead);
    std::ofstream(out_dir / "mission.svg", std::ios::binary)
        << sim::mission_svg(model, picture, svg);
  } catch (const std::exception& e) {
    err << "beliefguard run: the decision log does not replay: " << e.what() << '\n';
  }
}

// Every joint action the world executed must be in the decision log for its step, with its
// check or as a fallback with its reason; every step decided once; replicas agreeing.
DecisionLogAudit audit_run(const RunPaths& paths, std::ostream& err) {
  DecisionLogAudit audit;
  if (fs::exists(paths.decision_log)) {
    try {
      audit = audit_decision_log(paths.decision_log.string(),
                                 fs::exists(paths.executed_log) ? paths.executed_log.string() : "");
    } catch (const std::exception& e) {
      audit.problems.push_back(e.what());
    }
  }
  for (const std::string& p : audit.problems) err << "beliefguard run: decision log: " << p << '\n';
  return audit;
}

// Exit code 1: anything but every process exiting 0 at the mission's end, with every fault fired.
bool run_failed(const RunOptions& o,
                const SupervisedRun& run,
                const MissionEnd& end,
                const DecisionLogAudit& audit,
                const std::vector<FaultSpec>& plan,
                std::ostream& err) {
  // A time-bounded run (soak) stops every process on purpose: that is not a failure.
  bool failed = run.spawn_failed || run.timed_out || run.interrupted ||
                (end.outcome == "none" && !run.bounded_stop) || !audit.problems.empty();
  // A process ended by a kill fault and not restarted is the fault's doing, not a failure.
  for (const ProcessRecord& p : run.processes) {
    if (p.deferred && p.starts == 0) continue;
    const bool stopped_by_bound =
        run.bounded_stop && p.exit && (*p.exit == 130 || *p.exit == 128 + SIGTERM);
    failed = failed || (!p.killed_last && !stopped_by_bound && (!p.exit || *p.exit != 0));
  }
  for (const FiredFault& f : run.fired) failed = failed || !f.note.empty();
  // A fault whose trigger the mission's own end came before is not carried out, and says so; it
  // fails nothing (a soak's plan outlasting the run is expected too).
  for (std::size_t i = run.fired.size(); i < plan.size() && !o.soak; ++i) {
    if (end.outcome != "none") {
      err << "beliefguard run: fault " << plan[i].text << " not fired: the mission ended ("
          << end.outcome << " after " << end.steps << " steps) before its trigger\n";
      continue;
    }
    failed = true;
    err << "beliefguard run: fault " << plan[i].text
        << " never fired: the mission stopped without an outcome before its trigger\n";
  }
  return failed;
}

void explain_stop(const RunOptions& o,
                  const SupervisedRun& run,
                  const fs::path& out_dir,
                  std::ostream& err) {
  if (run.timed_out)
    err << "beliefguard run: the mission did not finish within " << o.timeout_s << " s: stopped\n";
  if (run.bounded_stop)
    err << "beliefguard run: time bound of " << o.stop_after_s
        << " s reached: every process stopped\n";
  if (run.interrupted) err << "beliefguard run: interrupted: every process stopped\n";
  if (run.world_killed)
    err << "beliefguard run: the world was killed by a fault"
        << (run.decided_at_stop ? " after step " + std::to_string(*run.decided_at_stop)
                                : std::string(" before any step was decided"))
        << ": nothing more can be decided, every process stopped\n";
  for (const ProcessRecord& p : run.processes)
    if (p.exit && *p.exit != 0 && !p.killed_last)
      err << "beliefguard run: " << p.name << " exited with " << *p.exit
          << " (log: " << (out_dir / (p.name + ".log")).string() << ")\n";
}

RunReport make_report(const RunOptions& o,
                      const LoadedMission& m,
                      const RunPaths& paths,
                      SupervisedRun run,
                      const MissionEnd& end,
                      const DecisionLogAudit& audit,
                      const std::vector<FaultSpec>& plan) {
  RunReport r;
  r.mission_name = m.name;
  r.dds = o.dds;
  r.domain = o.domain;
  r.seed = o.seed;
  r.replicas = o.replicas;
  r.soak = o.soak;
  r.picture = fs::exists(paths.out_dir / "mission.svg");
  r.out_dir = paths.out_dir.string();
  r.memory_judged_after_steps = kHistoryFilledSteps;
  r.end = end;
  r.bounded_stop = run.bounded_stop;
  r.kills = count_kills(plan, run.fired, run.decided_at_stop, end.outcome);
  r.processes = std::move(run.processes);
  r.faults = std::move(run.fired);
  for (std::size_t i = r.faults.size(); i < plan.size(); ++i) r.not_fired.push_back(plan[i].text);
  r.steps_decided = run.decided_at_stop ? *run.decided_at_stop + 1 : 0;
  r.executed_steps = audit.executed_steps;
  r.unchecked_commands = audit.unchecked;
  return r;
}

SupervisorOptions supervisor_options(const RunOptions& o,
                                     const sim::MissionModel& mission,
                                     const RunPaths& paths) {
  SupervisorOptions s;
  s.out_dir = paths.out_dir;
  s.decision_log = paths.decision_log;
  s.step_limit = mission.step_limit();
  s.timeout = std::chrono::seconds(o.timeout_s);
  s.stop_after = std::chrono::seconds(o.stop_after_s);
  s.step_timeout = std::chrono::milliseconds(o.step_timeout_ms);
  s.soak = o.soak;
  s.hosts = !o.placement.empty();
  return s;
}

}  // namespace

int run_run(const RunOptions& o, std::ostream& out, std::ostream& err) {
  const std::optional<LoadedMission> mission = load_run_mission(o, err);
  if (!mission || !valid_options(o, *mission, err)) return kExitBadInput;
  const std::optional<RunPaths> paths = prepare_out_dir(o, err);
  if (!paths) return kExitBadInput;
  std::vector<ProcessSpec> processes = mission_processes(o, *mission, *paths);
  if (!check_keyring(o, processes, err)) return kExitBadInput;
  const std::optional<std::vector<FaultSpec>> plan =
      plan_faults(o, mission->mission->step_limit(), processes, err);
  if (!plan || !place_processes(o, processes, err)) return kExitBadInput;

  SupervisorOptions supervision = supervisor_options(o, *mission->mission, *paths);
  supervision.holds = step_holds(*plan);
  SupervisedRun run = supervise(supervision, processes, *plan, err);

  const DecisionLogRead log = read_decision_log(paths->decision_log);
  for (const std::string& e : log.errors) err << "beliefguard run: " << e << '\n';
  draw_mission(o, *mission, log, paths->out_dir, err);
  const DecisionLogAudit audit = audit_run(*paths, err);
  const bool failed = run_failed(o, run, log.end, audit, *plan, err);
  explain_stop(o, run, paths->out_dir, err);
  const RunReport report = make_report(o, *mission, *paths, std::move(run), log.end, audit, *plan);
  out << (o.json ? run_report_json(report) : run_report_text(report));
  return failed ? kExitFailure : kExitOk;
}

}  // namespace beliefguard::cli
