// The launcher: posix_spawn one process per service into one process group, wait for the mission,
// collect the outcome from the arbiter's decision log, replay it for the picture, stop everybody.
#include "run_command.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "beliefguard/config/mission_loader.hpp"
#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/grid_mission_model.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/sim/mission_svg.hpp"
#include "commands.hpp"
#include "decision_log_check.hpp"
#include "fault_plan.hpp"
#include "json_text.hpp"
#include "placement.hpp"

extern char** environ;

namespace beliefguard::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::atomic<bool> g_interrupted{false};
constexpr auto kHostsDiscoveryHeadStart = 5s;  // --placement: the others' start before the world's
extern "C" void on_interrupt(int) { g_interrupted.store(true); }

// RSS over one incarnation's steps once the DDS histories have filled, for "memory does not grow".
struct MemoryGrowth {
  std::uint64_t from_step = 0, to_step = 0;                         // the judged span
  std::uint64_t rss_kb_filled = 0, rss_kb_mid = 0, rss_kb_end = 0;  // at its start, 50% and end
  double kb_per_1000_steps = 0;  // least-squares slope of RSS against steps over its second half
  std::size_t samples = 0;       // in the second half
};

struct Child {
  Child(std::string n, std::vector<std::string> a) : name(std::move(n)), argv(std::move(a)) {}
  std::string name;
  std::vector<std::string> argv;
  pid_t pid = -1;
  std::optional<int> exit;  // of the current incarnation: exit code, or 128 + signal
  bool deferred = false;    // started by a `start` fault, not at launch
  int starts = 0;
  int killed = 0;            // incarnations ended by a `kill` fault
  bool killed_last = false;  // the current incarnation was ended by a fault (not a failure)
  // A belief replica restarted by a fault: where its log stood at the restart, until it logs that
  // it caught up.
  std::optional<std::uintmax_t> catching_up_from;
  // Memory of the current incarnation, sampled from /proc as the mission runs: (decided step, RSS).
  std::vector<std::pair<std::uint64_t, std::uint64_t>> rss_kb;
  std::uint64_t peak_kb = 0;           // VmHWM, the largest over every incarnation
  std::optional<MemoryGrowth> growth;  // of the incarnation with the longest judged span
};

// "VmRSS:  1234 kB" → 1234, from /proc/PID/status (0 when the process is gone).
std::uint64_t proc_status_kb(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + ":", 0) != 0) continue;
    try {
      return std::stoull(line.substr(key.size() + 1));
    } catch (const std::exception&) {
      return 0;
    }
  }
  return 0;
}

constexpr std::uint64_t kHistoryFilled = 1200;

// Closes an incarnation's memory record. The judged span starts once the DDS histories (1000
// samples a topic, some writers sending more than one a step) have filled, kHistoryFilled steps
// into the incarnation, and ends at its last step; the growth is the slope of a least-squares line
// through the RSS samples of its second half (half the span: a ramp still filling reads as growth,
// a plateau as ~0). Samples taken after the last step was decided are dropped: they see the process
// shutting down. Kept for the incarnation with the longest judged span.
void close_memory_record(Child& c) {
  constexpr std::uint64_t kShortestJudged = 1000;  // below this a slope says little
  std::vector<std::pair<std::uint64_t, std::uint64_t>> r = std::exchange(c.rss_kb, {});
  while (r.size() >= 2 && r[r.size() - 2].first == r.back().first) r.pop_back();
  if (r.size() < 2) return;
  const std::uint64_t from = r.front().first + kHistoryFilled, to = r.back().first;
  if (to < from + kShortestJudged ||
      (c.growth && to - from <= c.growth->to_step - c.growth->from_step))
    return;
  const std::uint64_t mid = from + (to - from) / 2;
  const auto at = [&](std::uint64_t step) {
    for (const auto& [s, kb] : r)
      if (s >= step) return kb;
    return r.back().second;
  };
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [s, kb] : r) {
    if (s < mid) continue;
    const double x = static_cast<double>(s - mid), y = static_cast<double>(kb);
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double den = n * sxx - sx * sx;
  if (n < 5 || den <= 0) return;  // too few samples in the second half to fit a line
  c.growth = MemoryGrowth{from,
                          to,
                          at(from),
                          at(mid),
                          r.back().second,
                          1000.0 * (n * sxy - sx * sy) / den,
                          static_cast<std::size_t>(n)};
}

std::string memory_json(const std::optional<MemoryGrowth>& g) {
  if (!g) return "null";
  char slope[32];
  std::snprintf(slope, sizeof slope, "%.2f", g->kb_per_1000_steps);
  return "{\"from_step\":" + std::to_string(g->from_step) +
         ",\"to_step\":" + std::to_string(g->to_step) +
         ",\"rss_kb_filled\":" + std::to_string(g->rss_kb_filled) +
         ",\"rss_kb_mid\":" + std::to_string(g->rss_kb_mid) +
         ",\"rss_kb_end\":" + std::to_string(g->rss_kb_end) +
         ",\"growth_kb_per_1000_steps\":" + slope + ",\"samples\":" + std::to_string(g->samples) +
         "}";
}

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

int spawn(Child& c, const fs::path& log, pid_t& group) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  // A restarted process appends to its log: the crash and the recovery read as one story.
  const int mode = c.starts == 0 ? O_TRUNC : O_APPEND;
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | mode, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // One process group for every child: one killpg stops them all, Ctrl-C or not.
  posix_spawnattr_setpgroup(&attr, group);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK);
  std::vector<char*> args;
  for (std::string& a : c.argv) args.push_back(a.data());
  args.push_back(nullptr);
  const int rc = posix_spawn(&c.pid, args[0], &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc == 0) {
    if (group == 0) group = c.pid;
    close_memory_record(c);
    ++c.starts;
    c.exit.reset();
    c.killed_last = false;
  }
  return rc;
}

// The pids of the current incarnations, so a user (or a test) can find and signal them.
void write_pids(const fs::path& file, const std::vector<Child>& children, pid_t group) {
  std::ofstream out(file, std::ios::trunc);
  out << "group " << group << '\n';
  for (const Child& c : children)
    if (c.pid > 0 && !c.exit) out << c.name << ' ' << c.pid << '\n';
}

// Follows the decision log as the arbiter appends to it: the highest decided step so far.
class DecisionLogTail {
 public:
  explicit DecisionLogTail(fs::path path) : path_(std::move(path)) {}
  std::optional<std::uint64_t> poll() {
    std::ifstream in(path_, std::ios::binary);
    if (!in) return highest_;
    in.seekg(static_cast<std::streamoff>(offset_));
    std::string chunk((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    pending_ += chunk;
    offset_ += chunk.size();
    for (std::size_t nl; (nl = pending_.find('\n')) != std::string::npos;) {
      const std::string line = pending_.substr(0, nl);
      pending_.erase(0, nl + 1);
      if (!services::json_field(line, "command")) continue;
      const auto step = services::json_field(line, "step");
      if (!step) continue;
      try {
        const std::uint64_t t = std::stoull(*step);
        highest_ = highest_ ? std::max(*highest_, t) : t;
      } catch (const std::exception&) {
      }
    }
    return highest_;
  }

 private:
  fs::path path_;
  std::size_t offset_ = 0;
  std::string pending_;
  std::optional<std::uint64_t> highest_;
};

// A replica restarted by a fault has caught up once its log, since the restart, says so.
bool caught_up_since(const fs::path& log, std::uintmax_t offset) {
  std::ifstream in(log, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  for (std::string line; std::getline(in, line);)
    if (line.find("] info: caught up: ") != std::string::npos) return true;
  return false;
}

struct FiredFault {
  std::string spec;
  std::optional<std::uint64_t> step;  // the highest decided step when it fired
  std::int64_t ms = 0;                // since launch
  std::string note;                   // why it could not be carried out ("" = carried out)
};

void reap(std::vector<Child>& children) {
  for (Child& c : children) {
    if (c.pid <= 0 || c.exit) continue;
    int status = 0;
    const pid_t r = waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) c.exit = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
}

bool all_exited(const std::vector<Child>& children) {
  for (const Child& c : children)
    if (c.pid > 0 && !c.exit) return false;
  return true;
}

void stop_all(std::vector<Child>& children, pid_t group) {
  if (group <= 0) return;
  reap(children);
  if (all_exited(children)) return;
  killpg(group, SIGTERM);
  const auto deadline = Clock::now() + 3s;
  while (!all_exited(children) && Clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    reap(children);
  }
  if (!all_exited(children)) {
    killpg(group, SIGKILL);
    for (Child& c : children) {
      if (c.pid <= 0 || c.exit) continue;
      int status = 0;
      waitpid(c.pid, &status, 0);
      c.exit = 128 + SIGKILL;
    }
  }
}

std::vector<std::string> read_lines(const fs::path& p) {
  std::vector<std::string> lines;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

std::uint64_t field_uint(const std::string& line, const std::string& key) {
  const auto v = services::json_field(line, key);
  if (!v) return 0;
  try {
    return std::stoull(*v);
  } catch (const std::exception&) {
    return 0;
  }
}

}  // namespace

int run_run(const RunOptions& o, std::ostream& out, std::ostream& err) {
  const fs::path scenario_path =
      o.scenario.empty() ? default_source_path(o.soak ? "deploy/scenarios/soak-12x12.yaml"
                                                      : "deploy/scenarios/subt-12x12.yaml")
                         : fs::absolute(o.scenario);
  // Every process loads the same files; loading them here first refuses bad ones before anything
  // starts.
  MissionFiles files;
  if (o.model.empty())
    files.scenario = scenario_path.string();
  else {
    files.model = fs::absolute(o.model).string();
    if (!o.spec.empty()) files.spec = fs::absolute(o.spec).string();
    if (o.steps > 0) files.steps = o.steps;
  }
  if (!o.algorithm.empty()) files.algorithm = algorithm_from_string(o.algorithm);
  std::unique_ptr<sim::MissionModel> mission;
  std::optional<GridScenario> scenario;  // the grid's, for the picture
  try {
    mission = load_mission(files);
    if (!files.scenario.empty()) scenario = load_scenario(files.scenario);
  } catch (const std::exception& e) {
    err << e.what() << '\n';
    return kExitBadInput;
  }
  const std::string mission_name =
      scenario ? scenario->name : fs::path(files.model).stem().string();
  if (o.world_external && scenario) {
    err << "beliefguard run: --world external: the grid's world is the case study's simulator; a "
           "world of your own robots needs a --model mission\n";
    return kExitBadInput;
  }
  if (o.world_external && !o.external_agents) {
    err << "beliefguard run: --world external: the robots sense and act themselves, so they are "
           "the "
           "agents: add --external-agents (idl/beliefguard/AGENT.md)\n";
    return kExitBadInput;
  }
  if (o.dds != "fastdds" && o.dds != "cyclonedds" && o.dds != "mixed") {
    err << "beliefguard run: --dds " << o.dds << ": expected fastdds, cyclonedds or mixed\n";
    return kExitBadInput;
  }
  const fs::path out_dir = fs::absolute(o.out_dir);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    err << "beliefguard run: --out " << o.out_dir << ": " << ec.message() << '\n';
    return kExitBadInput;
  }
  const fs::path qos_dir =
      o.qos_dir.empty() ? default_source_path("deploy/qos") : fs::absolute(o.qos_dir);
  const fs::path bin = self_dir();
  const fs::path decision_log = out_dir / "decisions.jsonl";
  fs::remove(decision_log, ec);  // the arbiter appends: one mission per log
  const fs::path executed_log = out_dir / "executed.txt";
  fs::remove(executed_log, ec);

  // mixed: every agent ↔ service hop crosses vendors (agents Fast DDS, world and services Cyclone
  // DDS).
  const std::string agents_vendor = o.dds == "mixed" ? "fastdds" : o.dds;
  const std::string services_vendor = o.dds == "mixed" ? "cyclonedds" : o.dds;
  auto common = [&](const std::string& exe, const std::string& vendor) {
    std::vector<std::string> a{(bin / exe).string(),
                               "--seed",
                               std::to_string(o.seed),
                               "--dds",
                               vendor,
                               "--domain",
                               std::to_string(o.domain),
                               "--step-timeout-ms",
                               std::to_string(o.step_timeout_ms)};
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
    const fs::path qos = qos_dir / (vendor + ".xml");
    if (fs::exists(qos)) {
      a.push_back("--qos");
      a.push_back(qos.string());
    }
    return a;
  };
  std::vector<Child> children;
  {
    Child w{"world", common("beliefguard-world", services_vendor)};
    w.argv.insert(w.argv.end(), {"--replicas", std::to_string(o.replicas), "--executed-log",
                                 executed_log.string()});
    if (o.world_external) w.argv.push_back("--external");
    children.push_back(w);
  }
  for (const std::string& name : mission->agent_names()) {
    if (o.external_agents) break;  // the world still waits for their ready heartbeats
    Child a{"agent-" + name, common("beliefguard-agent", agents_vendor)};
    a.argv.insert(a.argv.end(), {"--agent", name});
    children.push_back(a);
  }
  for (std::uint32_t k = 0; k < o.replicas; ++k) {
    Child b{"belief-" + std::to_string(k), common("beliefguard-belief", services_vendor)};
    b.argv.insert(b.argv.end(), {"--replica", std::to_string(k)});
    children.push_back(b);
  }
  children.emplace_back("planner", common("beliefguard-planner", services_vendor));
  {
    Child a{"arbiter", common("beliefguard-arbiter", services_vendor)};
    a.argv.insert(a.argv.end(), {"--algorithm", to_string(mission->algorithm()), "--decision-log",
                                 decision_log.string()});
    children.push_back(a);
  }

  // Faults: checked against the processes before anything starts (a typo must not cost a mission).
  std::vector<FaultSpec> plan;
  {
    std::vector<std::string> names;
    for (const Child& c : children) names.push_back(c.name);
    try {
      for (const std::string& text : o.faults) plan.push_back(parse_fault(text));
      if (o.random_faults > 0) {
        // Any process but the world (the ground truth) may die; the kills spread over the steps.
        std::vector<std::string> targets;
        for (const Child& c : children)
          if (c.name != "world") targets.push_back(c.name);
        const std::uint64_t last = mission->step_limit() > 20 ? mission->step_limit() * 9 / 10 : 10;
        for (FaultSpec& f : random_fault_plan(o.fault_seed, o.random_faults, targets, 10, last))
          plan.push_back(std::move(f));
      }
    } catch (const std::exception& e) {
      err << "beliefguard run: " << e.what() << '\n';
      return kExitBadInput;
    }
    if (const std::string why = check_fault_plan(plan, names); !why.empty()) {
      err << "beliefguard run: " << why << '\n';
      return kExitBadInput;
    }
    for (const FaultSpec& f : plan) {
      if (f.action != FaultSpec::Action::kStart) continue;
      for (Child& c : children) {
        if (c.name != f.process) continue;
        if (c.name == "world") {
          err << "beliefguard run: --fault " << f.text
              << ": the world opens the mission, it cannot start late\n";
          return kExitBadInput;
        }
        c.deferred = true;
        children[0].argv.insert(children[0].argv.end(), {"--skip-ready", c.name});
      }
    }
  }

  if (!o.placement.empty()) {
    try {
      const Placement placement = read_placement(o.placement);
      for (Child& c : children) place(placement, c.name, c.argv);
    } catch (const std::exception& e) {
      err << "beliefguard run: --placement: " << e.what() << '\n';
      return kExitBadInput;
    }
  }

  g_interrupted.store(false);
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  pid_t group = 0;
  bool spawn_failed = false;
  const fs::path pids_file = out_dir / "pids.txt";
  // Across hosts, endpoint discovery between every pair of processes takes longer than on loopback,
  // and the world starts the mission once it has seen every process's status, not every pair
  // matched: there the others start first and discover each other before the world (children[0])
  // joins.
  std::vector<std::size_t> order(children.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = o.placement.empty() ? i : (i + 1) % order.size();
  for (std::size_t i : order) {
    Child& c = children[i];
    if (c.deferred) continue;
    if (i == 0 && !o.placement.empty())
      for (auto until = Clock::now() + kHostsDiscoveryHeadStart;
           Clock::now() < until && !g_interrupted.load();)
        std::this_thread::sleep_for(50ms);
    if (const int rc = spawn(c, out_dir / (c.name + ".log"), group); rc != 0) {
      err << "beliefguard run: cannot start " << c.argv[0] << ": " << std::strerror(rc) << '\n';
      spawn_failed = true;
      break;
    }
  }
  write_pids(pids_file, children, group);
  const auto launched = Clock::now();
  const auto deadline = launched + std::chrono::seconds(o.timeout_s);
  const bool has_bound = o.stop_after_s > 0;
  const auto bound = launched + std::chrono::seconds(o.stop_after_s);
  bool bounded_stop = false;
  auto last_sample = launched;
  FaultSchedule schedule(plan, launched);
  DecisionLogTail tail(decision_log);
  std::vector<FiredFault> fired;
  std::optional<std::size_t> held_fault;  // the fault whose hold was reported
  std::optional<Clock::time_point> world_exited;
  bool timed_out = false;
  while (!spawn_failed && !all_exited(children)) {
    if (g_interrupted.load()) break;
    if (Clock::now() > deadline) {
      timed_out = true;
      break;
    }
    if (has_bound && Clock::now() > bound) {
      bounded_stop = true;
      break;
    }
    const std::optional<std::uint64_t> decided = tail.poll();
    if (Clock::now() - last_sample >= 100ms) {  // an unpaced soak runs ~1000 steps a second
      last_sample = Clock::now();
      for (Child& c : children) {
        if (c.pid <= 0 || c.exit) continue;
        const std::uint64_t rss = proc_status_kb(c.pid, "VmRSS");
        if (rss == 0) continue;
        c.rss_kb.emplace_back(decided.value_or(0), rss);
        c.peak_kb = std::max(c.peak_kb, proc_status_kb(c.pid, "VmHWM"));
      }
    }
    // Replicas restarted (or started late) by a fault are catching up until their log says they
    // caught up.
    std::vector<std::string> catching_up;
    for (Child& x : children) {
      if (x.catching_up_from && !x.exit &&
          caught_up_since(out_dir / (x.name + ".log"), *x.catching_up_from))
        x.catching_up_from.reset();
      if (x.catching_up_from && !x.exit) catching_up.push_back(x.name);
    }
    if (const std::string waits_for = schedule.held_for(catching_up);
        !waits_for.empty() && held_fault != schedule.fired_count()) {
      held_fault = schedule.fired_count();
      err << "beliefguard run: fault " << schedule.plan()[schedule.fired_count()].text
          << " held until " << waits_for << " has caught up\n";
    }
    // A soak's plan may outlast its mission: nothing more is injected once the mission is over (a
    // replica restarted then has nothing to catch up with and would stop with exit code 1).
    const bool mission_over =
        children[0].exit.has_value() || (decided && *decided + 1 >= mission->step_limit());
    while (!(o.soak && mission_over)) {
      const std::optional<FaultSpec> f = schedule.due(Clock::now(), decided, catching_up);
      if (!f) break;
      Child* c = nullptr;
      for (Child& x : children)
        if (x.name == f->process) c = &x;
      FiredFault record{
          f->text, decided,
          std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - launched).count(),
          ""};
      reap(children);
      if (f->action == FaultSpec::Action::kKill) {
        if (c->pid <= 0 || c->exit) {
          record.note = c->name + " had already exited";
        } else {
          c->peak_kb = std::max(c->peak_kb, proc_status_kb(c->pid, "VmHWM"));
          ::kill(c->pid, SIGKILL);
          int status = 0;
          waitpid(c->pid, &status, 0);
          c->exit = 128 + SIGKILL;
          c->killed_last = true;
          ++c->killed;
          close_memory_record(*c);
        }
      } else {
        std::error_code size_ec;
        const std::uintmax_t log_size = fs::file_size(out_dir / (c->name + ".log"), size_ec);
        if (const int rc = spawn(*c, out_dir / (c->name + ".log"), group); rc != 0)
          record.note = "cannot start " + c->argv[0] + ": " + std::strerror(rc);
        else if (is_belief_replica(c->name))
          c->catching_up_from = size_ec ? 0 : log_size;
      }
      err << "beliefguard run: fault " << f->text
          << (record.note.empty() ? "" : " not carried out: " + record.note) << " (" << record.ms
          << " ms after launch"
          << (decided ? ", last decided step " + std::to_string(*decided) : std::string()) << ")\n";
      fired.push_back(std::move(record));
      schedule.fired(Clock::now());
      write_pids(pids_file, children, group);
    }
    // Once the world has gone, the others must follow soon (they only finish the last step).
    if (children[0].exit) {
      if (!world_exited) world_exited = Clock::now();
      if (Clock::now() - *world_exited > std::chrono::milliseconds(o.step_timeout_ms) * 2 + 5s)
        break;
    }
    std::this_thread::sleep_for(50ms);
    reap(children);
  }
  const std::optional<std::uint64_t> decided_at_stop = tail.poll();
  stop_all(children, group);
  for (Child& c : children) close_memory_record(c);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);

  // The outcome: the arbiter's end line (it carries the world's outcome and its own counters).
  const std::vector<std::string> lines = read_lines(decision_log);
  std::string outcome = "none";
  std::uint64_t steps = 0, interventions = 0, violations = 0, belief_violations = 0;
  std::vector<sim::LoggedStep> logged;
  for (const std::string& line : lines) {
    if (services::json_field(line, "event") == "end") {
      outcome = services::json_field(line, "outcome").value_or("none");
      steps = field_uint(line, "steps");
      interventions = field_uint(line, "interventions");
      violations = field_uint(line, "constraint_violations");
      belief_violations = field_uint(line, "belief_safety_violations");
    } else if (services::json_field(line, "command")) {
      sim::LoggedStep step;
      step.commanded = field_uint(line, "command");
      if (const auto p = services::json_field(line, "proposed"); p && *p != "null")
        step.proposed = field_uint(line, "proposed");
      logged.push_back(step);
    }
  }
  if (scenario && (!logged.empty() || outcome != "none")) {
    // The picture is the mission the log holds, lived again by the one mission engine: for a run
    // that commanded what the policy decides it is byte for byte `simulate --svg` of the same seed.
    const sim::Policy policy = sim::policy_for(mission->algorithm());
    try {
      const grid::GridModel& model = dynamic_cast<const sim::GridMissionModel&>(*mission).grid();
      const sim::MissionResult picture =
          sim::replay_mission(model, scenario->mission, policy, o.seed, logged);
      sim::MissionSvgOptions svg;
      svg.title = sim::mission_title(scenario->name, policy, o.seed, scenario->mission.lookahead);
      std::ofstream(out_dir / "mission.svg", std::ios::binary)
          << sim::mission_svg(model, picture, svg);
    } catch (const std::exception& e) {
      err << "beliefguard run: the decision log does not replay: " << e.what() << '\n';
    }
  }

  // Every joint action the world executed must be in the decision log for its step, with its
  // check or as a fallback with its reason; every step decided once; replicas agreeing.
  DecisionLogAudit audit;
  if (fs::exists(decision_log)) {
    try {
      audit = audit_decision_log(decision_log.string(),
                                 fs::exists(executed_log) ? executed_log.string() : "");
    } catch (const std::exception& e) {
      audit.problems.push_back(e.what());
    }
  }
  for (const std::string& p : audit.problems) err << "beliefguard run: decision log: " << p << '\n';
  const std::uint64_t executed_steps = audit.executed_steps, unchecked = audit.unchecked;

  // A time-bounded run (soak) stops every process on purpose: that is not a failure.
  bool failed = spawn_failed || timed_out || g_interrupted.load() ||
                (outcome == "none" && !bounded_stop) || !audit.problems.empty();
  // A process ended by a kill fault and not restarted is the fault's doing, not a failure.
  for (const Child& c : children) {
    if (c.deferred && c.starts == 0) continue;
    const bool stopped_by_bound =
        bounded_stop && c.exit && (*c.exit == 130 || *c.exit == 128 + SIGTERM);
    failed = failed || (!c.killed_last && !stopped_by_bound && (!c.exit || *c.exit != 0));
  }
  for (const FiredFault& f : fired) failed = failed || !f.note.empty();
  for (std::size_t i = schedule.fired_count(); i < plan.size(); ++i) {
    if (o.soak)
      break;  // a soak's plan outlasting the run is expected; the report says how many fired
    failed = true;
    err << "beliefguard run: fault " << plan[i].text << " never fired (the mission ended first)\n";
  }
  // A kill is survived when the mission decided further steps after the process came back — or,
  // when the mission ended before its restart was due, when it went on to its end after the kill.
  std::uint64_t kills = 0, survived = 0;
  for (std::size_t i = 0; i < fired.size(); ++i) {
    if (plan[i].action != FaultSpec::Action::kKill || !fired[i].note.empty()) continue;
    ++kills;
    bool restarted = false;
    for (std::size_t j = i + 1; j < fired.size(); ++j) {
      if (plan[j].process != plan[i].process || plan[j].action != FaultSpec::Action::kRestart)
        continue;
      restarted = true;
      if (fired[j].note.empty() && decided_at_stop &&
          (!fired[j].step || *decided_at_stop > *fired[j].step))
        ++survived;
      break;
    }
    if (!restarted && outcome != "none" && decided_at_stop && fired[i].step &&
        *decided_at_stop > *fired[i].step)
      ++survived;
  }
  if (timed_out)
    err << "beliefguard run: the mission did not finish within " << o.timeout_s << " s: stopped\n";
  if (bounded_stop)
    err << "beliefguard run: time bound of " << o.stop_after_s
        << " s reached: every process stopped\n";
  if (g_interrupted.load()) err << "beliefguard run: interrupted: every process stopped\n";
  for (const Child& c : children)
    if (c.exit && *c.exit != 0 && !c.killed_last)
      err << "beliefguard run: " << c.name << " exited with " << *c.exit
          << " (log: " << (out_dir / (c.name + ".log")).string() << ")\n";

  if (o.json) {
    out << "{\"outcome\":"
        << services::json_quote(bounded_stop && outcome == "none" ? "stopped" : outcome)
        << ",\"steps\":" << (bounded_stop && outcome == "none" ? executed_steps : steps)
        << ",\"interventions\":" << interventions << ",\"constraint_violations\":" << violations
        << ",\"belief_safety_violations\":" << belief_violations << ",\"processes\":[";
    for (std::size_t i = 0; i < children.size(); ++i)
      out << (i ? "," : "") << "{\"name\":" << services::json_quote(children[i].name)
          << ",\"exit\":"
          << (children[i].exit ? std::to_string(*children[i].exit) : std::string("null"))
          << ",\"starts\":" << children[i].starts << ",\"killed\":" << children[i].killed
          << ",\"peak_rss_kb\":" << children[i].peak_kb
          << ",\"memory\":" << memory_json(children[i].growth) << "}";
    out << "],\"faults\":[";
    for (std::size_t i = 0; i < fired.size(); ++i)
      out << (i ? "," : "") << "{\"spec\":" << services::json_quote(fired[i].spec)
          << ",\"step\":" << (fired[i].step ? std::to_string(*fired[i].step) : std::string("null"))
          << ",\"ms\":" << fired[i].ms
          << ",\"carried_out\":" << (fired[i].note.empty() ? "true" : "false") << "}";
    out << "],\"executed_steps\":" << executed_steps << ",\"unchecked_commands\":" << unchecked
        << ",\"kills\":" << kills << ",\"kills_survived\":" << survived << "}\n";
  } else {
    out << mission_name << " over " << o.dds << " (domain " << o.domain << ", seed " << o.seed
        << ", " << o.replicas << (o.replicas == 1 ? " replica" : " replicas") << "): " << outcome
        << " after " << steps << " steps, " << interventions << " interventions, " << violations
        << " constraint violations, " << belief_violations << " belief-safety violations\n";
    for (const Child& c : children) {
      out << "  " << c.name << ": exit " << (c.exit ? std::to_string(*c.exit) : std::string("?"));
      if (c.starts > 1 || c.killed > 0 || c.deferred)
        out << " (started " << c.starts << "×, killed " << c.killed << "× by faults)";
      out << '\n';
    }
    if (o.soak || !fired.empty())
      out << "steps executed " << executed_steps << ", kills " << kills << " (survived " << survived
          << "), commands executed without a check " << unchecked << '\n';
    if (o.soak) {
      out << "memory (RSS, kB) over each process's longest incarnation, from " << kHistoryFilled
          << " steps into it (the DDS histories filled) to its end: process | peak | steps judged "
             "| RSS at their "
             "start | 50% | end | growth in kB per 1000 steps (fit over the second half)\n";
      for (const Child& c : children) {
        out << "  " << c.name << " | " << c.peak_kb << " | ";
        if (!c.growth) {
          out << "no incarnation long enough to judge\n";
          continue;
        }
        const MemoryGrowth& g = *c.growth;
        char slope[32];
        std::snprintf(slope, sizeof slope, "%+.1f", g.kb_per_1000_steps);
        out << g.from_step << "–" << g.to_step << " | " << g.rss_kb_filled << " | " << g.rss_kb_mid
            << " | " << g.rss_kb_end << " | " << slope << '\n';
      }
    }
    for (const FiredFault& f : fired)
      out << "  fault " << f.spec << ": "
          << (f.note.empty() ? "carried out" : "not carried out: " + f.note) << " at " << f.ms
          << " ms" << (f.step ? ", after step " + std::to_string(*f.step) : std::string()) << '\n';
    out << "logs, decisions.jsonl" << (scenario ? " and mission.svg" : "") << " in "
        << out_dir.string() << '\n';
  }
  return failed ? kExitFailure : kExitOk;
}

}  // namespace beliefguard::cli
