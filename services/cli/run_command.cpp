// The launcher: posix_spawn one process per service into one process group, wait for the mission,
// collect the outcome from the arbiter's decision log, replay it for the picture, stop everybody.
#include "run_command.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <atomic>
#include <cstring>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission_svg.hpp"
#include "commands.hpp"
#include "fault_plan.hpp"
#include "json_text.hpp"
#include "world_node.hpp"

extern char** environ;

namespace beliefguard::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted.store(true); }

struct Child {
  Child(std::string n, std::vector<std::string> a) : name(std::move(n)), argv(std::move(a)) {}
  std::string name;
  std::vector<std::string> argv;
  pid_t pid = -1;
  std::optional<int> exit;  // of the current incarnation: exit code, or 128 + signal
  bool deferred = false;    // started by a `start` fault, not at launch
  int starts = 0;
  int killed = 0;           // incarnations ended by a `kill` fault
  bool killed_last = false; // the current incarnation was ended by a fault (not a failure)
};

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

// Replays the logged commands through the model from the seed (the world's streams), which gives
// the picture's trajectory and beliefs — and checks that the log is enough to replay the mission.
sim::MissionResult replay(const grid::GridModel& model,
                          std::uint64_t seed,
                          const std::vector<std::pair<std::size_t, std::size_t>>& proposed_taken) {
  sim::MissionResult r;
  r.world = grid::generate_world(model.params(), seed);
  std::mt19937_64 motion(agents::derive_stream_seed(seed, 1));
  std::mt19937_64 sensing(agents::derive_stream_seed(seed, 2));
  std::vector<grid::Cell> positions;
  for (const grid::RobotSpec& s : model.params().robots) positions.push_back(s.start);
  r.trajectory.push_back(positions);
  auto min_h = [&](const grid::GridBelief& b) {
    double m = 1e300;
    for (std::size_t k : model.params().carriers()) m = std::min(m, model.h(b, k));
    return m;
  };
  std::optional<grid::GridBelief> b = model.update(model.initial_belief(), 0, model.sense(positions, r.world, sensing));
  if (!b) return r;
  r.h_trace.push_back(min_h(*b));
  r.min_h = r.h_trace.back();
  for (std::size_t t = 0; t < proposed_taken.size(); ++t) {
    sim::StepRecord rec;
    rec.step = t;
    rec.positions = positions;
    rec.proposed = proposed_taken[t].first;
    rec.taken = proposed_taken[t].second;
    rec.intervened = rec.taken != rec.proposed;
    for (std::size_t k : model.params().carriers()) rec.h.push_back(model.h(*b, k));
    rec.h_min = min_h(*b);
    positions = model.move(positions, rec.taken, motion);
    auto next = model.update(*b, rec.taken, model.sense(positions, r.world, sensing));
    if (!next) break;
    b = std::move(next);
    r.h_trace.push_back(min_h(*b));
    r.min_h = std::min(r.min_h, r.h_trace.back());
    r.interventions += rec.intervened ? 1 : 0;
    r.steps_taken.push_back(std::move(rec));
    r.trajectory.push_back(positions);
  }
  r.steps = r.steps_taken.size();
  r.final_belief = *b;
  return r;
}

}  // namespace

int run_run(const RunOptions& o, std::ostream& out, std::ostream& err) {
  const fs::path scenario_path = o.scenario.empty() ? default_source_path("deploy/scenarios/subt-12x12.yaml")
                                                    : fs::absolute(o.scenario);
  GridScenario scenario;
  try {
    scenario = load_scenario(scenario_path.string());
  } catch (const std::exception& e) {
    err << e.what() << '\n';
    return kExitBadInput;
  }
  if (o.dds != "fastdds" && o.dds != "cyclonedds" && o.dds != "mixed") {
    err << "beliefguard run: --dds " << o.dds << ": expected fastdds, cyclonedds or mixed\n";
    return kExitBadInput;
  }
  const grid::GridModel model(scenario.params);
  const fs::path out_dir = fs::absolute(o.out_dir);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    err << "beliefguard run: --out " << o.out_dir << ": " << ec.message() << '\n';
    return kExitBadInput;
  }
  const fs::path qos_dir = o.qos_dir.empty() ? default_source_path("deploy/qos") : fs::absolute(o.qos_dir);
  const fs::path bin = self_dir();
  const fs::path decision_log = out_dir / "decisions.jsonl";
  fs::remove(decision_log, ec);  // the arbiter appends: one mission per log

  // mixed: every agent ↔ service hop crosses vendors (agents Fast DDS, world and services Cyclone DDS).
  const std::string agents_vendor = o.dds == "mixed" ? "fastdds" : o.dds;
  const std::string services_vendor = o.dds == "mixed" ? "cyclonedds" : o.dds;
  auto common = [&](const std::string& exe, const std::string& vendor) {
    std::vector<std::string> a{(bin / exe).string(),
                               "--scenario", scenario_path.string(),
                               "--seed", std::to_string(o.seed),
                               "--dds", vendor,
                               "--domain", std::to_string(o.domain),
                               "--step-timeout-ms", std::to_string(o.step_timeout_ms),
                               "--loopback"};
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
    w.argv.insert(w.argv.end(), {"--replicas", std::to_string(o.replicas)});
    children.push_back(w);
  }
  for (const grid::RobotSpec& r : scenario.params.robots) {
    Child a{"agent-" + r.name, common("beliefguard-agent", agents_vendor)};
    a.argv.insert(a.argv.end(), {"--agent", r.name});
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
    a.argv.insert(a.argv.end(), {"--algorithm", o.algorithm, "--decision-log", decision_log.string()});
    children.push_back(a);
  }

  // Faults: checked against the processes before anything starts (a typo must not cost a mission).
  std::vector<FaultSpec> plan;
  {
    std::vector<std::string> names;
    for (const Child& c : children) names.push_back(c.name);
    try {
      for (const std::string& text : o.faults) plan.push_back(parse_fault(text));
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
          err << "beliefguard run: --fault " << f.text << ": the world opens the mission, it cannot start late\n";
          return kExitBadInput;
        }
        c.deferred = true;
        children[0].argv.insert(children[0].argv.end(), {"--skip-ready", c.name});
      }
    }
  }

  g_interrupted.store(false);
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  pid_t group = 0;
  bool spawn_failed = false;
  const fs::path pids_file = out_dir / "pids.txt";
  for (Child& c : children) {
    if (c.deferred) continue;
    if (const int rc = spawn(c, out_dir / (c.name + ".log"), group); rc != 0) {
      err << "beliefguard run: cannot start " << c.argv[0] << ": " << std::strerror(rc) << '\n';
      spawn_failed = true;
      break;
    }
  }
  write_pids(pids_file, children, group);
  const auto launched = Clock::now();
  const auto deadline = launched + std::chrono::seconds(o.timeout_s);
  FaultSchedule schedule(plan, launched);
  DecisionLogTail tail(decision_log);
  std::vector<FiredFault> fired;
  std::optional<Clock::time_point> world_exited;
  bool timed_out = false;
  while (!spawn_failed && !all_exited(children)) {
    if (g_interrupted.load()) break;
    if (Clock::now() > deadline) {
      timed_out = true;
      break;
    }
    const std::optional<std::uint64_t> decided = tail.poll();
    while (const std::optional<FaultSpec> f = schedule.due(Clock::now(), decided)) {
      Child* c = nullptr;
      for (Child& x : children)
        if (x.name == f->process) c = &x;
      FiredFault record{f->text, decided,
                        std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - launched).count(), ""};
      reap(children);
      if (f->action == FaultSpec::Action::kKill) {
        if (c->pid <= 0 || c->exit) {
          record.note = c->name + " had already exited";
        } else {
          ::kill(c->pid, SIGKILL);
          int status = 0;
          waitpid(c->pid, &status, 0);
          c->exit = 128 + SIGKILL;
          c->killed_last = true;
          ++c->killed;
        }
      } else if (const int rc = spawn(*c, out_dir / (c->name + ".log"), group); rc != 0) {
        record.note = "cannot start " + c->argv[0] + ": " + std::strerror(rc);
      }
      err << "beliefguard run: fault " << f->text << (record.note.empty() ? "" : " not carried out: " + record.note)
          << " (" << record.ms << " ms after launch"
          << (decided ? ", last decided step " + std::to_string(*decided) : std::string()) << ")\n";
      fired.push_back(std::move(record));
      schedule.fired(Clock::now());
      write_pids(pids_file, children, group);
    }
    // Once the world has gone, the others must follow soon (they only finish the last step).
    if (children[0].exit) {
      if (!world_exited) world_exited = Clock::now();
      if (Clock::now() - *world_exited > std::chrono::milliseconds(o.step_timeout_ms) * 2 + 5s) break;
    }
    std::this_thread::sleep_for(50ms);
    reap(children);
  }
  stop_all(children, group);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);

  // The outcome: the arbiter's end line (it carries the world's outcome and its own counters).
  const std::vector<std::string> lines = read_lines(decision_log);
  std::string outcome = "none";
  std::uint64_t steps = 0, interventions = 0, violations = 0, belief_violations = 0;
  std::vector<std::pair<std::size_t, std::size_t>> proposed_taken;
  for (const std::string& line : lines) {
    if (services::json_field(line, "event") == "end") {
      outcome = services::json_field(line, "outcome").value_or("none");
      steps = field_uint(line, "steps");
      interventions = field_uint(line, "interventions");
      violations = field_uint(line, "constraint_violations");
      belief_violations = field_uint(line, "belief_safety_violations");
    } else if (services::json_field(line, "command")) {
      const std::size_t taken = field_uint(line, "command");
      const auto p = services::json_field(line, "proposed");
      proposed_taken.emplace_back(p && *p != "null" ? field_uint(line, "proposed") : taken, taken);
    }
  }
  if (!proposed_taken.empty() || outcome != "none") {
    const sim::MissionResult picture = replay(model, o.seed, proposed_taken);
    sim::MissionSvgOptions svg;
    svg.title = scenario.name + " · " + o.algorithm + " · seed " + std::to_string(o.seed) + " · " + o.dds;
    std::ofstream(out_dir / "mission.svg") << sim::mission_svg(model, picture, svg);
  }

  bool failed = spawn_failed || timed_out || g_interrupted.load() || outcome == "none";
  // A process ended by a kill fault and not restarted is the fault's doing, not a failure.
  for (const Child& c : children) {
    if (c.deferred && c.starts == 0) continue;
    failed = failed || (!c.killed_last && (!c.exit || *c.exit != 0));
  }
  for (const FiredFault& f : fired) failed = failed || !f.note.empty();
  for (std::size_t i = schedule.fired_count(); i < plan.size(); ++i) {
    failed = true;
    err << "beliefguard run: fault " << plan[i].text << " never fired (the mission ended first)\n";
  }
  if (timed_out) err << "beliefguard run: the mission did not finish within " << o.timeout_s << " s: stopped\n";
  if (g_interrupted.load()) err << "beliefguard run: interrupted: every process stopped\n";
  for (const Child& c : children)
    if (c.exit && *c.exit != 0 && !c.killed_last)
      err << "beliefguard run: " << c.name << " exited with " << *c.exit << " (log: " << (out_dir / (c.name + ".log")).string()
          << ")\n";

  if (o.json) {
    out << "{\"outcome\":" << services::json_quote(outcome) << ",\"steps\":" << steps
        << ",\"interventions\":" << interventions << ",\"constraint_violations\":" << violations
        << ",\"belief_safety_violations\":" << belief_violations << ",\"processes\":[";
    for (std::size_t i = 0; i < children.size(); ++i)
      out << (i ? "," : "") << "{\"name\":" << services::json_quote(children[i].name)
          << ",\"exit\":" << (children[i].exit ? std::to_string(*children[i].exit) : std::string("null"))
          << ",\"starts\":" << children[i].starts << ",\"killed\":" << children[i].killed << "}";
    out << "],\"faults\":[";
    for (std::size_t i = 0; i < fired.size(); ++i)
      out << (i ? "," : "") << "{\"spec\":" << services::json_quote(fired[i].spec)
          << ",\"step\":" << (fired[i].step ? std::to_string(*fired[i].step) : std::string("null"))
          << ",\"ms\":" << fired[i].ms << ",\"carried_out\":" << (fired[i].note.empty() ? "true" : "false") << "}";
    out << "]}\n";
  } else {
    out << scenario.name << " over " << o.dds << " (domain " << o.domain << ", seed " << o.seed << ", " << o.replicas
        << (o.replicas == 1 ? " replica" : " replicas") << "): " << outcome << " after " << steps << " steps, "
        << interventions << " interventions, " << violations << " constraint violations, " << belief_violations
        << " belief-safety violations\n";
    for (const Child& c : children) {
      out << "  " << c.name << ": exit " << (c.exit ? std::to_string(*c.exit) : std::string("?"));
      if (c.starts > 1 || c.killed > 0 || c.deferred)
        out << " (started " << c.starts << "×, killed " << c.killed << "× by faults)";
      out << '\n';
    }
    for (const FiredFault& f : fired)
      out << "  fault " << f.spec << ": " << (f.note.empty() ? "carried out" : "not carried out: " + f.note) << " at "
          << f.ms << " ms" << (f.step ? ", after step " + std::to_string(*f.step) : std::string()) << '\n';
    out << "logs, decisions.jsonl and mission.svg in " << out_dir.string() << '\n';
  }
  return failed ? kExitFailure : kExitOk;
}

}  // namespace beliefguard::cli
