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
#include "json_text.hpp"
#include "placement.hpp"
#include "world_node.hpp"

extern char** environ;

namespace beliefguard::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::atomic<bool> g_interrupted{false};
constexpr auto kHostsDiscoveryHeadStart = 5s;  // --placement: the others' start before the world's
extern "C" void on_interrupt(int) { g_interrupted.store(true); }

struct Child {
  Child(std::string n, std::vector<std::string> a) : name(std::move(n)), argv(std::move(a)) {}
  std::string name;
  std::vector<std::string> argv;
  pid_t pid = -1;
  std::optional<int> exit;  // exit code, or 128 + signal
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
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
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
  if (rc == 0 && group == 0) group = c.pid;
  return rc;
}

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
                               "--step-timeout-ms", std::to_string(o.step_timeout_ms)};
    // On one host everything is pinned to 127.0.0.1; across hosts the vendors discover by multicast or peers.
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
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  pid_t group = 0;
  bool spawn_failed = false;
  // Across hosts, endpoint discovery between every pair of processes takes longer than on loopback, and the
  // world starts the mission once it has seen every process's status, not every pair matched: there the others
  // start first and discover each other before the world (children[0]) joins.
  std::vector<std::size_t> order(children.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = o.placement.empty() ? i : (i + 1) % order.size();
  for (std::size_t i : order) {
    Child& c = children[i];
    if (i == 0 && !o.placement.empty())
      for (auto until = Clock::now() + kHostsDiscoveryHeadStart; Clock::now() < until && !g_interrupted.load();)
        std::this_thread::sleep_for(50ms);
    if (const int rc = spawn(c, out_dir / (c.name + ".log"), group); rc != 0) {
      err << "beliefguard run: cannot start " << c.argv[0] << ": " << std::strerror(rc) << '\n';
      spawn_failed = true;
      break;
    }
  }
  const auto deadline = Clock::now() + std::chrono::seconds(o.timeout_s);
  std::optional<Clock::time_point> world_exited;
  bool timed_out = false;
  while (!spawn_failed && !all_exited(children)) {
    if (g_interrupted.load()) break;
    if (Clock::now() > deadline) {
      timed_out = true;
      break;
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
  for (const Child& c : children) failed = failed || !c.exit || *c.exit != 0;
  if (timed_out) err << "beliefguard run: the mission did not finish within " << o.timeout_s << " s: stopped\n";
  if (g_interrupted.load()) err << "beliefguard run: interrupted: every process stopped\n";
  for (const Child& c : children)
    if (c.exit && *c.exit != 0)
      err << "beliefguard run: " << c.name << " exited with " << *c.exit << " (log: " << (out_dir / (c.name + ".log")).string()
          << ")\n";

  if (o.json) {
    out << "{\"outcome\":" << services::json_quote(outcome) << ",\"steps\":" << steps
        << ",\"interventions\":" << interventions << ",\"constraint_violations\":" << violations
        << ",\"belief_safety_violations\":" << belief_violations << ",\"processes\":[";
    for (std::size_t i = 0; i < children.size(); ++i)
      out << (i ? "," : "") << "{\"name\":" << services::json_quote(children[i].name)
          << ",\"exit\":" << (children[i].exit ? std::to_string(*children[i].exit) : std::string("null")) << "}";
    out << "]}\n";
  } else {
    out << scenario.name << " over " << o.dds << " (domain " << o.domain << ", seed " << o.seed << ", " << o.replicas
        << (o.replicas == 1 ? " replica" : " replicas") << "): " << outcome << " after " << steps << " steps, "
        << interventions << " interventions, " << violations << " constraint violations, " << belief_violations
        << " belief-safety violations\n";
    for (const Child& c : children)
      out << "  " << c.name << ": exit " << (c.exit ? std::to_string(*c.exit) : std::string("?")) << '\n';
    out << "logs, decisions.jsonl and mission.svg in " << out_dir.string() << '\n';
  }
  return failed ? kExitFailure : kExitOk;
}

}  // namespace beliefguard::cli
