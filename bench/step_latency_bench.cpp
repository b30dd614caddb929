// Per-step latency of the distributed mission (issue 4, item 8): the real belief, planner and
// arbiter processes over each vendor, this program playing the world and the agents, beside ddsperf
// ping/pong.
//
// One step: the world opens step t, the agents publish z^t; the latency is from the publish of the
// last agent's observation to the moment the last agent holds the command of step t (four one-way
// hops: observation → belief → planner → arbiter → agents). Times come from steady_clock,
// system-wide on Linux, so the processes' clocks agree. The same services' code run in this process
// over the in-memory transport (no DDS, no thread wake-ups) gives the compute floor of a step.
#include <benchmark/benchmark.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "arbiter_service.hpp"
#include "belief_service.hpp"
#include "beliefguard/config/mission_loader.hpp"
#include "beliefguard/config/scenario.hpp"
#include "beliefguard/transport/memory_transport.hpp"
#include "beliefguard/transport/process_names.hpp"
#include "keyring.hpp"
#include "mission_codec.hpp"
#include "node.hpp"
#include "planner_service.hpp"
#include "process_group.hpp"
#include "status.hpp"
#include "transport_factory.hpp"

extern char** environ;

namespace {

using namespace beliefguard;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// ---- settings (flags of this program, taken out of argv before Google Benchmark sees it)
// ----------------

struct Settings {
  std::uint32_t steps = 1000;
  std::vector<std::string> vendors = services::deployment_names();
  // vendor k runs on domain_base + k (k < 3); ddsperf on domain_base + 3; --secure on + 4 + k
  // (the secure transport round trips on + 7 + k)
  std::uint32_t domain_base = 100;
  std::chrono::microseconds gap{
      1000};  // between a step's command and the next step (the world's own work)
  double ddsperf_seconds = 5.0;
  bool ddsperf = true;
  bool breakdown = false;
  // --answer-in=callback|loop: where the services (and this process's agents) take a sample: on
  // the vendor's delivery thread (the default), or on a thread of their own woken by it (before)
  std::string answer_in = "callback";
  // --pong=VENDOR: this process is the far end of transport_rtt (internal)
  std::string pong_vendor;
  std::uint32_t pong_domain = 0;  // this process also reads b^t and the proposals and stamps their
                                  // arrival (one more reader each)
  std::uint32_t step_timeout_ms =
      30000;        // the services' deadline: generous, a loaded machine must not fall back
  std::string out;  // Markdown table file ("" = stdout only)
  std::string services_dir = BELIEFGUARD_SERVICES_DIR;  // where beliefguard-belief etc. are
  std::string fastdds_library_file;  // set in main: deploy/qos/fastdds_library.xml unless the
                                     // caller set its own
  std::string scenario = std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/scenarios/subt-12x12.yaml";
  std::uint64_t seed = 7;
  // --secure=DIR (a `beliefguard keys` keyring of the scenario): each vendor's pipeline is measured
  // again under DDS Security right after its plain run, on domain_base + 4 + k
  std::string secure;
};
Settings g_settings;
bool g_failed = false;  // any benchmark failed: the program exits 1 (the smoke ctest relies on it)

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

// Returns false (with a message) on a bad flag of ours; leaves Google Benchmark's flags in argv.
bool parse_settings(int& argc, char** argv) {
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto eq = a.find('=');
    const std::string key = a.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : a.substr(eq + 1);
    try {
      if (key == "--steps") {
        g_settings.steps = static_cast<std::uint32_t>(std::stoul(value));
        if (g_settings.steps == 0) throw std::invalid_argument("0");
      } else if (key == "--vendors") {
        g_settings.vendors = split(value, ',');
        for (const std::string& v : g_settings.vendors)
          if (!services::find_deployment(v)) throw std::invalid_argument(v);
      } else if (key == "--domain-base") {
        g_settings.domain_base = static_cast<std::uint32_t>(std::stoul(value));
        if (g_settings.domain_base > 222) throw std::invalid_argument(value);  // keyrings: ≤ 230
      } else if (key == "--gap-us") {
        g_settings.gap = std::chrono::microseconds(std::stoul(value));
      } else if (key == "--ddsperf-seconds") {
        g_settings.ddsperf_seconds = std::stod(value);
        if (!(g_settings.ddsperf_seconds >= 1.0)) throw std::invalid_argument(value);
      } else if (key == "--breakdown") {
        g_settings.breakdown = true;
      } else if (key == "--answer-in") {
        if (value != "callback" && value != "loop") throw std::invalid_argument(value);
        g_settings.answer_in = value;
      } else if (key == "--pong") {
        g_settings.pong_vendor = value;
      } else if (key == "--pong-domain") {
        g_settings.pong_domain = static_cast<std::uint32_t>(std::stoul(value));
      } else if (key == "--no-ddsperf") {
        g_settings.ddsperf = false;
      } else if (key == "--step-timeout-ms") {
        g_settings.step_timeout_ms = static_cast<std::uint32_t>(std::stoul(value));
      } else if (key == "--services-dir") {
        g_settings.services_dir = value;
      } else if (key == "--out") {
        g_settings.out = value;
      } else if (key == "--scenario") {
        g_settings.scenario = value;
      } else if (key == "--seed") {
        g_settings.seed = std::stoull(value);
      } else if (key == "--secure") {
        g_settings.secure = value;
        if (!fs::is_directory(value)) throw std::invalid_argument(value);
      } else {
        rest.push_back(argv[i]);
        continue;
      }
    } catch (const std::exception&) {
      std::cerr << "step_latency_bench: " << key << ": bad value '" << value << "'\n";
      return false;
    }
  }
  argc = static_cast<int>(rest.size());
  for (int i = 0; i < argc; ++i) argv[i] = rest[static_cast<std::size_t>(i)];
  return true;
}

// ---- statistics

struct Stats {
  std::size_t n = 0;
  double p50 = 0, p99 = 0, mean = 0, max = 0;  // µs
};

Stats stats_of(std::vector<double> us) {
  Stats s;
  s.n = us.size();
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  // Nearest rank: the smallest value with at least q of the samples at or below it.
  auto rank = [&](double q) {
    return us[static_cast<std::size_t>(std::ceil(q * static_cast<double>(us.size()))) - 1];
  };
  s.p50 = rank(0.50);
  s.p99 = rank(0.99);
  double sum = 0;
  for (double v : us) sum += v;
  s.mean = sum / static_cast<double>(us.size());
  s.max = us.back();
  return s;
}

double us_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

// ---- child processes

/// Starts a child of this program in `group` (stopped, SIGTERM then SIGKILL, when the group goes):
/// stdout and stderr into `log`, argv[0] looked up on PATH (ddsperf), `env` as its environment.
/// "" or why it could not start.
std::string start_child(services::ProcessGroup& group,
                        const std::string& name,
                        std::vector<std::string> argv,
                        const fs::path& log,
                        const std::vector<std::string>& env) {
  services::ProcessGroup::StartOptions options;
  options.search_path = true;
  options.environment = env;
  return group.start(name, std::move(argv), log, std::move(options));
}

/// "" when every child exited 0, else which did not, with its log.
std::string failures(services::ProcessGroup& group) {
  group.reap();
  std::string out;
  for (const services::ProcessGroup::Member& p : group.members()) {
    if (p.pid <= 0 || (p.exit && *p.exit == 0)) continue;  // never started, or fine
    out += (out.empty() ? "" : "; ") + p.name +
           (p.exit ? " exited " + std::to_string(*p.exit) : " still running") + " (log " +
           p.log.string() + ")";
  }
  return out;
}

fs::path scratch_root() {
  static const fs::path root = [] {
    const fs::path p =
        fs::temp_directory_path() / ("beliefguard-step-latency-" + std::to_string(getpid()));
    fs::create_directories(p);
    return p;
  }();
  return root;
}

constexpr const char* kFastDdsDefaultProfiles = "FASTRTPS_DEFAULT_PROFILES_FILE";

/// This process's environment, less `drop` (NAME=…) and plus `add` (NAME=value) when given.
std::vector<std::string> environment(const std::string& drop, const std::string& add = "") {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e)
    if (drop.empty() || std::strncmp(*e, (drop + "=").c_str(), drop.size() + 1) != 0)
      env.emplace_back(*e);
  if (!add.empty()) env.push_back(add);
  return env;
}

/// The environment of the service processes: as this one's, without the bench's own Fast DDS
/// library settings.
std::vector<std::string> service_environment() {
  return environment(g_settings.fastdds_library_file.empty() ? std::string()
                                                             : kFastDdsDefaultProfiles);
}

// ---- ddsperf ping/pong: the round-trip floor of the machine, in this run

struct RttResult {
  bool ok = false;
  std::string error;
  std::string ping_command, pong_command;
  // p50: median of the per-second medians; p99: median of the per-second 99th percentiles
  Stats rtt;
  std::uint64_t roundtrips = 0;
};

// ddsperf prints one line per second: "... size 12 mean 6.2us min 4.1us 50% 4.3us 90% 4.8us
// 99% 12.1us max ... cnt N".
RttResult parse_ddsperf(const fs::path& file) {
  RttResult r;
  std::ifstream in(file);
  const std::regex line_re(
      R"(size (\d+) mean ([0-9.]+)us min ([0-9.]+)us 50% ([0-9.]+)us 90% ([0-9.]+)us 99% ([0-9.]+)us max ([0-9.]+)us cnt (\d+))");
  std::vector<double> p50s, p99s, maxes;
  double weighted_mean = 0;
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, line_re)) continue;
    const std::uint64_t cnt = std::stoull(m[8]);
    if (cnt == 0) continue;
    p50s.push_back(std::stod(m[4]));
    p99s.push_back(std::stod(m[6]));
    maxes.push_back(std::stod(m[7]));
    weighted_mean += std::stod(m[2]) * static_cast<double>(cnt);
    r.roundtrips += cnt;
  }
  if (p50s.empty()) {
    r.error = "no round-trip line in " + file.string();
    return r;
  }
  r.rtt.n = p50s.size();
  r.rtt.p50 = stats_of(p50s).p50;
  r.rtt.p99 = stats_of(p99s).p50;
  r.rtt.max = *std::max_element(maxes.begin(), maxes.end());
  r.rtt.mean = weighted_mean / static_cast<double>(r.roundtrips);
  r.ok = true;
  return r;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : " ") + s;
  return out;
}

/// ping and pong as two processes on a private domain, pinned to 127.0.0.1 (no multicast needed).
/// `rate` "" = the next ping as soon as the pong is back (hot threads); "1kHz" = a ping per ms, as
/// the steps. `trigger` "" = ddsperf's default, answering from the listener, as the services do
/// (run_node's arrival hook); "waitset": from a thread woken by the listener's data, the hand-off
/// a service made before.
RttResult run_ddsperf(const std::string& rate, const std::string& trigger) {
  const std::string domain = std::to_string(g_settings.domain_base + 3);
  const std::string uri =
      "CYCLONEDDS_URI=<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface "
      "address=\"127.0.0.1\"/>"
      "</Interfaces><AllowMulticast>false</AllowMulticast></"
      "General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
      "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
  const std::vector<std::string> env = environment("CYCLONEDDS_URI", uri);
  const auto secs = static_cast<long>(std::ceil(g_settings.ddsperf_seconds));
  std::vector<std::string> pong{"ddsperf", "-i", domain, "-D", std::to_string(secs + 12), "pong"};
  // One more second than asked: the first one may go to discovery and print no round-trip line.
  std::vector<std::string> ping{
      "ddsperf",       "-i",  domain, "-D", std::to_string(secs + 2), "-Qminmatch:1",
      "-Qinitwait:10", "ping"};
  if (!rate.empty()) ping.push_back(rate);
  if (!trigger.empty()) {
    ping.push_back(trigger);
    pong.push_back(trigger);
  }
  RttResult r;
  r.pong_command = join(pong);
  r.ping_command = join(ping);
  const fs::path dir = scratch_root() / ("ddsperf" + (rate.empty() ? std::string() : "-" + rate) +
                                         (trigger.empty() ? std::string() : "-" + trigger));
  fs::create_directories(dir);
  services::ProcessGroup children;
  std::string why = start_child(children, "pong", pong, dir / "pong.log", env);
  if (why.empty()) why = start_child(children, "ping", ping, dir / "ping.log", env);
  if (!why.empty()) {
    r.error = why + " (ddsperf is in the Debian package cyclonedds-tools)";
    return r;
  }
  // ping ends by itself (-D); pong is stopped once ping is done.
  const auto ping_deadline =
      std::chrono::milliseconds(static_cast<long>((static_cast<double>(secs) + 14) * 1000));
  const std::optional<int> ping_exit = children.wait("ping", ping_deadline);
  children.stop();
  if (!ping_exit || *ping_exit != 0) {
    r.error = "ddsperf ping " +
              (ping_exit ? "exited " + std::to_string(*ping_exit) : std::string("did not finish")) +
              " (log " + (dir / "ping.log").string() + ")";
    return r;
  }
  RttResult parsed = parse_ddsperf(dir / "ping.log");
  parsed.ping_command = r.ping_command;
  parsed.pong_command = r.pong_command;
  return parsed;
}

std::map<std::string, RttResult>& rtt_results() {
  static std::map<std::string, RttResult> results;
  return results;
}

/// Measured once per run (the first benchmark that needs it), then shared by every ratio.
const RttResult& rtt(const std::string& mode) {
  auto& all = rtt_results();
  auto it = all.find(mode);
  if (it == all.end()) {
    if (mode == "back-to-back")
      it = all.emplace(mode, run_ddsperf("", "")).first;
    else if (mode == "1kHz")
      it = all.emplace(mode, run_ddsperf("1kHz", "")).first;
    else
      it = all.emplace(mode, run_ddsperf("1kHz", "waitset")).first;  // "1kHz-waitset"
  }
  return it->second;
}

void bm_ddsperf(benchmark::State& state, const std::string& mode) {
  const RttResult& r = rtt(mode);
  for (auto _ : state) state.SetIterationTime(r.rtt.p50 * 1e-6);
  if (!r.ok) {
    g_failed = true;
    state.SkipWithError(r.error.c_str());
    return;
  }
  state.counters["p50_us"] = r.rtt.p50;
  state.counters["p99_us"] = r.rtt.p99;
  state.counters["mean_us"] = r.rtt.mean;
  state.counters["max_us"] = r.rtt.max;
  state.counters["roundtrips"] = static_cast<double>(r.roundtrips);
}

// ---- the pipeline over DDS: real service processes, this process as the world and the agents
// ----------------

struct Model {
  std::unique_ptr<sim::MissionModel> mission;
  explicit Model(const std::string& path)
      : mission(load_mission(MissionFiles{path, "", "", {}, {}, {}, {}})) {}
};
const Model& model() {
  static const Model m(g_settings.scenario);
  return m;
}

/// The ground truth the observations are drawn from (the world process's: the bench plays the
/// world), so every observation is possible under the model. Outcomes are not judged: the carrier
/// may reach the sample and the mission goes on, so any number of steps can be driven.
class Truth {
 public:
  Truth(const sim::MissionModel& m, std::uint64_t seed) : m_(m), truth_(m.truth(seed)) {}
  std::vector<transport::ObservationMsg> observe(std::uint32_t step) {
    std::vector<transport::ObservationMsg> out;
    const std::optional<sim::JointObservation>& z = truth_->observation();
    for (std::size_t i = 0; z && i < z->size(); ++i)
      out.push_back(services::to_observation(
          services::to_sensing(m_, step, static_cast<std::uint32_t>(i), (*z)[i])));
    return out;
  }
  void move(std::size_t joint_action) { truth_->execute(joint_action); }

 private:
  const sim::MissionModel& m_;
  std::unique_ptr<sim::MissionTruth> truth_;
};

/// The world's clock: step `value` opens, or the mission ends after `value` steps (timeout: the
/// bench's step limit; "aborted" would fail the services).
transport::ClockMsg world_clock(transport::ClockEvent event, std::uint32_t value) {
  transport::ClockMsg c;
  c.mission = model().mission->identity();
  c.event = event;
  c.step = value;
  c.outcome = transport::ClockOutcome::kTimeout;
  return c;
}

/// One agent: its own participant (as its own process would have), stamping each command on the
/// delivery thread that brings it, where AgentNode answers too (run_node's arrival hook); with
/// --answer-in=loop, on a thread of its own blocked in wait().
class AgentEndpoint {
 public:
  struct Received {
    std::uint32_t step;
    std::uint32_t joint_action;
    bool fallback;
    Clock::time_point at;
  };

  AgentEndpoint(std::unique_ptr<transport::Transport> t, std::mutex& m, std::condition_variable& cv)
      : t_(std::move(t)), m_(m), cv_(cv) {
    t_->subscribe(transport::Topic::kCommand);
    if (g_settings.answer_in == "loop" || !t_->set_arrival_hook([this] { receive(); }))
      thread_ = std::thread([this] {
        while (!stop_) {
          (void)t_->wait(20ms);
          receive();
        }
      });
  }
  ~AgentEndpoint() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    (void)t_->set_arrival_hook({});
    t_.reset();  // waits for a hook still running
  }
  AgentEndpoint(const AgentEndpoint&) = delete;
  AgentEndpoint& operator=(const AgentEndpoint&) = delete;

  transport::Transport& transport() { return *t_; }
  /// Under the shared mutex.
  const std::optional<Received>& last() const { return last_; }

 private:
  void receive() {
    std::vector<transport::CommandMsg> cmds = t_->take<transport::CommandMsg>();
    if (cmds.empty()) return;
    const Clock::time_point now = Clock::now();
    {
      const std::lock_guard<std::mutex> lock(m_);
      for (const transport::CommandMsg& c : cmds)
        if (!last_ || c.step > last_->step)
          last_ = Received{c.step, c.joint_action, c.fallback, now};
    }
    cv_.notify_all();
  }

  std::unique_ptr<transport::Transport> t_;
  std::mutex& m_;
  std::condition_variable& cv_;
  std::optional<Received> last_;
  std::atomic<bool> stop_{false};
  std::thread thread_;  // --answer-in=loop: the agent's own thread takes the commands
};

/// The name a pipeline's results go by: the deployment, "+secure" under DDS Security.
std::string case_name(const std::string& vendor, bool secure) {
  return vendor + (secure ? "+secure" : "");
}

class Pipeline {
 public:
  Pipeline(const std::string& vendor, std::uint32_t domain, bool secure)
      : vendor_(vendor),
        domain_(domain),
        secure_(secure),
        dir_(scratch_root() / case_name(vendor, secure)),
        truth_(*model().mission, g_settings.seed) {}

  /// Starts the services and waits until they are up and matched; "" or why not.
  std::string start() {
    fs::create_directories(dir_);
    // As `beliefguard run --dds <deployment>`: the agents' vendor and the rest's.
    const std::string agents_vendor = services::find_deployment(vendor_)->agents;
    const std::string services_vendor = services::find_deployment(vendor_)->services;
    const fs::path qos_dir = fs::path(BELIEFGUARD_SOURCE_DIR) / "deploy" / "qos";
    const fs::path bin = g_settings.services_dir;
    auto common = [&](const std::string& exe) {
      std::vector<std::string> argv{(bin / exe).string(),
                                    "--scenario",
                                    g_settings.scenario,
                                    "--seed",
                                    std::to_string(g_settings.seed),
                                    "--dds",
                                    services_vendor,
                                    "--domain",
                                    std::to_string(domain_),
                                    "--step-timeout-ms",
                                    std::to_string(g_settings.step_timeout_ms),
                                    "--loopback",
                                    "--qos",
                                    (qos_dir / (services_vendor + ".xml")).string(),
                                    "--answer-in",
                                    g_settings.answer_in};
      if (secure_) argv.insert(argv.end(), {"--secure", g_settings.secure});
      return argv;
    };
    auto belief = common("beliefguard-belief");
    belief.insert(belief.end(), {"--replica", "0"});
    auto arbiter = common("beliefguard-arbiter");
    arbiter.insert(arbiter.end(), {"--algorithm", "filter", "--decision-log",
                                   (dir_ / "decisions.jsonl").string()});
    fs::remove(dir_ / "decisions.jsonl");
    const std::vector<std::string> env = service_environment();
    for (auto& [name, argv] :
         {std::pair{"belief-0", belief}, std::pair{"planner", common("beliefguard-planner")},
          std::pair{"arbiter", arbiter}})
      if (std::string why =
              start_child(children_, name, argv, dir_ / (name + std::string(".log")), env);
          !why.empty())
        return why;

    auto open = [&](const std::string& v, const std::string& name) {
      transport::TransportOptions o;
      o.domain = domain_;
      o.participant_name = name;
      o.qos_file = (qos_dir / (v + ".xml")).string();
      o.loopback = true;
      if (secure_)
        o.security = services::secure_participant(g_settings.secure, name, v, domain_, "");
      return services::open_transport(v, o);
    };
    world_ = open(services_vendor, "world");
    world_->subscribe(transport::Topic::kHeartbeat);
    if (g_settings.breakdown) {
      world_->subscribe(transport::Topic::kBelief);
      world_->subscribe(transport::Topic::kProposal);
    }
    for (const std::string& name : model().mission->agent_names())
      agents_.push_back(std::make_unique<AgentEndpoint>(
          open(agents_vendor, transport::agent_process(name)), mutex_, cv_));

    // The services announce themselves until the world's first status: wait for all three.
    std::set<std::string> ready;
    const std::set<std::string> expect{"belief-0", "planner", "arbiter"};
    const auto deadline = Clock::now() + 30s;
    while (ready != expect) {
      if (Clock::now() > deadline)
        return "the services did not come up within 30 s: " + failures(children_);
      if (const std::string f = failures(children_); f.find("exited") != std::string::npos)
        return f;
      (void)world_->wait(100ms);
      for (const transport::HeartbeatMsg& h : world_->take<transport::HeartbeatMsg>())
        if (expect.count(h.process)) ready.insert(h.process);
    }
    // The endpoints of the other topics may still be matching (DDS discovery is per endpoint):
    // settle, as the world does; step 0 (untimed) then re-sends its observations until its command
    // comes back.
    std::this_thread::sleep_for(500ms);
    if (g_settings.breakdown) (void)world_->set_arrival_hook([this] { observe(); });
    return "";
  }

  ~Pipeline() {
    if (world_) (void)world_->set_arrival_hook({});
    world_.reset();  // waits for a hook still running
  }
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  /// Drives step t; the latency in µs, or nullopt with `why`. `resend`: publish the observations
  /// again every second until the command comes (the belief drops the duplicates): for step 0,
  /// whose samples may meet readers that are still matching.
  std::optional<double> step(std::uint32_t t, std::string& why, bool resend = false) {
    world_->publish(world_clock(transport::ClockEvent::kStep, t));
    const std::vector<transport::ObservationMsg> z = truth_.observe(t);
    Clock::time_point sent;
    auto publish = [&] {
      for (std::size_t i = 0; i < z.size(); ++i) {
        if (i + 1 == z.size()) sent = Clock::now();
        agents_[i]->transport().publish(z[i]);
      }
    };
    publish();
    std::unique_lock<std::mutex> lock(mutex_);
    const auto deadline =
        Clock::now() + std::chrono::milliseconds(g_settings.step_timeout_ms) + 10s;
    auto arrived = [&] {
      return std::all_of(agents_.begin(), agents_.end(),
                         [&](const auto& a) { return a->last() && a->last()->step >= t; });
    };
    bool all = false;
    while (!(all = cv_.wait_for(lock, resend ? 1s : deadline - Clock::now(), arrived)) &&
           Clock::now() < deadline) {
      lock.unlock();
      publish();
      lock.lock();
    }
    if (!all) {
      why = "step " + std::to_string(t) +
            ": not every agent received its command: " + failures(children_);
      return std::nullopt;
    }
    Clock::time_point last_received = sent;
    for (const auto& a : agents_) {
      if (a->last()->step != t || a->last()->joint_action != agents_[0]->last()->joint_action) {
        why = "step " + std::to_string(t) + ": the agents hold different commands";
        return std::nullopt;
      }
      last_received = std::max(last_received, a->last()->at);
    }
    if (g_settings.breakdown) {
      const auto b = belief_at_.find(t);
      const auto p = proposal_at_.find(t);
      if (b != belief_at_.end() && p != proposal_at_.end()) {
        to_belief_.push_back(us_between(sent, b->second));
        to_proposal_.push_back(us_between(b->second, p->second));
        to_command_.push_back(us_between(p->second, last_received));
      }
      belief_at_.erase(belief_at_.begin(), belief_at_.upper_bound(t));
      proposal_at_.erase(proposal_at_.begin(), proposal_at_.upper_bound(t));
    }
    fallbacks_ += agents_[0]->last()->fallback ? 1 : 0;
    const std::size_t action = agents_[0]->last()->joint_action;
    lock.unlock();
    truth_.move(action);
    return us_between(sent, last_received);
  }

  /// The world's end after `steps` steps, the final observation, and every service's exit; "" or
  /// why not.
  std::string finish(std::uint32_t steps) {
    world_->publish(world_clock(transport::ClockEvent::kEnd, steps));
    const std::vector<transport::ObservationMsg> z = truth_.observe(steps);
    for (std::size_t i = 0; i < z.size(); ++i) agents_[i]->transport().publish(z[i]);
    (void)children_.wait_all(std::chrono::milliseconds(g_settings.step_timeout_ms) + 15s);
    std::string f = failures(children_);
    children_.stop();
    return f;
  }

  std::uint64_t fallbacks() const { return fallbacks_; }
  const fs::path& dir() const { return dir_; }
  /// --breakdown: last observation → b^t here, b^t → proposal here, proposal here → last command
  /// (µs per step).
  const std::vector<double>& to_belief() const { return to_belief_; }
  const std::vector<double>& to_proposal() const { return to_proposal_; }
  const std::vector<double>& to_command() const { return to_command_; }

 private:
  /// --breakdown, on the world's delivery thread: when b^t and the proposal arrive here.
  void observe() {
    const auto beliefs = world_->take<transport::BeliefMsg>();
    const auto proposals = world_->take<transport::ProposalMsg>();
    (void)world_->take<transport::HeartbeatMsg>();
    const Clock::time_point now = Clock::now();
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& b : beliefs) belief_at_.emplace(b.step, now);
    for (const auto& p : proposals) proposal_at_.emplace(p.step, now);
  }

  std::string vendor_;
  std::uint32_t domain_;
  bool secure_;
  fs::path dir_;
  Truth truth_;
  // Declared before the transports: they are closed before the children are stopped.
  services::ProcessGroup children_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::unique_ptr<transport::Transport> world_;
  std::vector<std::unique_ptr<AgentEndpoint>> agents_;
  std::uint64_t fallbacks_ = 0;
  std::map<std::uint32_t, Clock::time_point> belief_at_, proposal_at_;  // under mutex_
  std::vector<double> to_belief_, to_proposal_, to_command_;
};

struct StepResult {
  bool ok = false;
  std::string error;
  Stats latency;
  std::uint64_t fallbacks = 0;
};
std::map<std::string, StepResult>& step_results() {
  static std::map<std::string, StepResult> results;
  return results;
}

void bm_step_latency(benchmark::State& state,
                     const std::string& vendor,
                     std::uint32_t domain,
                     bool secure) {
  StepResult& result = step_results()[case_name(vendor, secure)];
  auto fail = [&](const std::string& why) {
    g_failed = true;
    result.error = why;
    state.SkipWithError(why.c_str());
  };
  if (!services::dds_available()) return fail("this build has no DDS transport");
  Pipeline p(vendor, domain, secure);
  // An error set before the loop keeps Google Benchmark from entering it.
  std::string started;
  try {
    started = p.start();
  } catch (const std::exception& e) {  // e.g. a keyring without this vendor's identities
    started = e.what();
  }
  if (!started.empty()) return fail(started);
  std::string why;
  if (!p.step(0, why, true)) return fail(why + " (" + p.finish(1) + ")");
  std::vector<double> us;
  us.reserve(g_settings.steps);
  std::uint32_t t = 1;  // step 0 was the warm-up: the timed steps are 1..steps
  for (auto _ : state) {
    const std::optional<double> lat = p.step(t, why);
    if (!lat) break;
    state.SetIterationTime(*lat * 1e-6);
    us.push_back(*lat);
    ++t;
    std::this_thread::sleep_for(g_settings.gap);
  }
  if (!why.empty()) {
    (void)p.finish(t);
    return fail(why);
  }
  if (const std::string f = p.finish(t); !f.empty())
    return fail("a service did not exit cleanly: " + f);
  result.ok = true;
  result.latency = stats_of(us);
  result.fallbacks = p.fallbacks();
  state.counters["steps"] = static_cast<double>(us.size());
  state.counters["p50_us"] = result.latency.p50;
  state.counters["p99_us"] = result.latency.p99;
  state.counters["mean_us"] = result.latency.mean;
  state.counters["max_us"] = result.latency.max;
  state.counters["fallbacks"] = static_cast<double>(result.fallbacks);
  if (g_settings.breakdown) {
    state.counters["to_belief_p50_us"] = stats_of(p.to_belief()).p50;
    state.counters["to_proposal_p50_us"] = stats_of(p.to_proposal()).p50;
    state.counters["to_command_p50_us"] = stats_of(p.to_command()).p50;
  }
  if (g_settings.ddsperf) {
    for (const std::string mode : {"back-to-back", "1kHz"}) {
      const RttResult& r = rtt(mode);
      if (r.ok) state.counters["p50_over_rtt_" + mode] = result.latency.p50 / r.rtt.p50;
    }
  }
  if (const auto it = rtt_results().find("transport-" + case_name(vendor, secure));
      it != rtt_results().end() && it->second.ok)
    state.counters["p50_over_transport_rtt"] = result.latency.p50 / it->second.rtt.p50;
  if (const auto plain = step_results().find(vendor);
      secure && plain != step_results().end() && plain->second.ok) {
    state.counters["p50_over_plain"] = result.latency.p50 / plain->second.latency.p50;
    state.counters["p99_over_plain"] = result.latency.p99 / plain->second.latency.p99;
  }
  fs::remove_all(p.dir());
}

// ---- one round trip over the project's transport: a service's receive path (listener → inbox →
// run_node's poll on the delivery thread) -------

/// `secure`: as the keyring's identity `name` (--secure).
transport::TransportOptions transport_options(const std::string& vendor,
                                              std::uint32_t domain,
                                              const std::string& name,
                                              bool secure = false) {
  transport::TransportOptions o;
  o.domain = domain;
  o.participant_name = name;
  o.qos_file = (fs::path(BELIEFGUARD_SOURCE_DIR) / "deploy" / "qos" / (vendor + ".xml")).string();
  o.loopback = true;
  if (secure)
    o.security = services::secure_participant(g_settings.secure, name, vendor, domain, "");
  return o;
}

// Under --secure the round trip is the planner's proposal and the arbiter's command, as their
// permissions allow; "ping" and "pong" otherwise.
const char* ping_identity(bool secure) { return secure ? "planner" : "ping"; }
const char* pong_identity(bool secure) { return secure ? "arbiter" : "pong"; }

/// The far end: answers each proposal with a command of the same step, in run_node as a service
/// does; a proposal from "end" finishes it.
class PongNode final : public services::Node {
 public:
  explicit PongNode(transport::Transport& t) : t_(t) { t_.subscribe(transport::Topic::kProposal); }
  void poll(services::Clock::time_point now) override {
    for (const transport::ProposalMsg& p : t_.take<transport::ProposalMsg>()) {
      if (p.source == "end") {
        done_ = true;
        continue;
      }
      transport::CommandMsg c;
      c.step = p.step;
      c.joint_action = p.joint_action;
      t_.publish(c);
      progressed(now);
    }
  }
  bool done() const override { return done_; }

 private:
  transport::Transport& t_;
  bool done_ = false;
};

int run_pong() {
  auto t = services::open_transport(
      g_settings.pong_vendor,
      transport_options(g_settings.pong_vendor, g_settings.pong_domain,
                        pong_identity(!g_settings.secure.empty()), !g_settings.secure.empty()));
  PongNode node(*t);
  services::RunLoopOptions loop;
  loop.idle_timeout = 300s;
  loop.linger = 200ms;
  loop.answer_in_callback = g_settings.answer_in == "callback";
  const std::atomic<bool> stop{false};
  return services::run_node(node, *t, loop, {}, stop);
}

void bm_transport_rtt(benchmark::State& state,
                      const std::string& vendor,
                      std::uint32_t domain,
                      bool secure) {
  auto fail = [&](const std::string& why) {
    g_failed = true;
    state.SkipWithError(why.c_str());
  };
  if (!services::dds_available()) return fail("this build has no DDS transport");
  const fs::path dir = scratch_root() / ("transport-rtt-" + case_name(vendor, secure));
  fs::create_directories(dir);
  // As the pipeline's deployment: this end on the agents' vendor, the far end on the services'.
  const std::string near = services::find_deployment(vendor)->agents;
  const std::string far = services::find_deployment(vendor)->services;
  services::ProcessGroup children;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return fail("cannot start the pong process: " + ec.message());
  std::vector<std::string> pong{self.string(), "--pong=" + far,
                                "--pong-domain=" + std::to_string(domain),
                                "--answer-in=" + g_settings.answer_in};
  if (secure) pong.push_back("--secure=" + g_settings.secure);
  if (const std::string why =
          start_child(children, "pong", pong, dir / "pong.log", service_environment());
      !why.empty())
    return fail("cannot start the pong process: " + why);
  // This end receives as an agent does: the command is stamped on the delivery thread.
  std::mutex mutex;
  std::condition_variable arrived;
  std::unique_ptr<AgentEndpoint> ping;
  try {
    ping = std::make_unique<AgentEndpoint>(
        services::open_transport(near,
                                 transport_options(near, domain, ping_identity(secure), secure)),
        mutex, arrived);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  transport::Transport& t = ping->transport();
  // One round trip (with a resend each 100 ms until the first answer: discovery is asynchronous).
  auto round_trip = [&](std::uint32_t step,
                        std::chrono::milliseconds resend) -> std::optional<double> {
    const auto deadline = Clock::now() + 20s;
    Clock::time_point sent = Clock::now();
    t.publish(transport::ProposalMsg{.step = step, .joint_action = 0, .source = "ping"});
    auto last = sent;
    std::unique_lock<std::mutex> lock(mutex);
    while (Clock::now() < deadline) {
      if (arrived.wait_for(lock, 10ms, [&] { return ping->last() && ping->last()->step >= step; }))
        return us_between(sent, ping->last()->at);
      if (Clock::now() - last > resend) {
        lock.unlock();
        last = sent = Clock::now();
        t.publish(transport::ProposalMsg{.step = step, .joint_action = 0, .source = "ping"});
        lock.lock();
      }
    }
    return std::nullopt;
  };
  if (!round_trip(0, 100ms))
    return fail("no answer from the pong process (log " + (dir / "pong.log").string() + ")");
  std::this_thread::sleep_for(200ms);
  std::vector<double> us;
  std::uint32_t step = 1;
  for (auto _ : state) {
    const std::optional<double> rt = round_trip(step++, 60s);
    if (!rt) {
      fail("round trip " + std::to_string(step - 1) + " got no answer");
      break;
    }
    state.SetIterationTime(*rt * 1e-6);
    us.push_back(*rt);
    std::this_thread::sleep_for(g_settings.gap);
  }
  t.publish(transport::ProposalMsg{.step = 0, .joint_action = 0, .source = "end"});
  if (!children.wait_all(10s) || !failures(children).empty()) fail("pong: " + failures(children));
  const Stats s = stats_of(us);
  RttResult& result = rtt_results()["transport-" + case_name(vendor, secure)];
  result.rtt = s;
  result.ok = !us.empty();
  state.counters["p50_us"] = s.p50;
  state.counters["p99_us"] = s.p99;
  state.counters["mean_us"] = s.mean;
  state.counters["max_us"] = s.max;
}

// ---- the same nodes in this process over the in-memory transport: what a step costs without DDS
// -----------

void bm_step_compute(benchmark::State& state) {
  const Model& m = model();
  auto bus = transport::MemoryBus::create();
  auto world = bus->endpoint("world");
  auto agent = bus->endpoint("agents");
  auto tb = bus->endpoint("belief-0");
  auto tp = bus->endpoint("planner");
  auto ta = bus->endpoint("arbiter");
  agent->subscribe(transport::Topic::kCommand);
  services::BeliefService belief(*m.mission, services::BeliefOptions{}, *tb);
  services::PlannerService planner(*m.mission, services::PlannerOptions{}, *tp);
  services::ArbiterOptions ao;
  ao.step_timeout = std::chrono::milliseconds(g_settings.step_timeout_ms);
  services::ArbiterService arbiter(*m.mission, ao, *ta, nullptr);
  Truth truth(*m.mission, g_settings.seed);
  std::vector<double> us, belief_us, planner_us, arbiter_us;
  std::uint32_t t = 0;
  for (auto _ : state) {
    world->publish(world_clock(transport::ClockEvent::kStep, t));
    const auto z = truth.observe(t);
    const Clock::time_point start = Clock::now();
    for (const auto& o : z) agent->publish(o);
    const Clock::time_point now = Clock::now();
    belief.poll(now);
    const Clock::time_point believed = Clock::now();
    planner.poll(now);
    const Clock::time_point proposed = Clock::now();
    arbiter.poll(now);
    const std::vector<transport::CommandMsg> cmds = agent->take<transport::CommandMsg>();
    const Clock::time_point end = Clock::now();
    belief_us.push_back(us_between(now, believed));
    planner_us.push_back(us_between(believed, proposed));
    arbiter_us.push_back(us_between(proposed, end));
    if (cmds.size() != 1 || cmds[0].step != t) {
      g_failed = true;
      state.SkipWithError(("in-process step " + std::to_string(t) + ": no command").c_str());
      break;
    }
    belief.poll(
        end);  // takes the command a^t before step t+1 (outside the timed span, as over DDS)
    state.SetIterationTime(us_between(start, end) * 1e-6);
    us.push_back(us_between(start, end));
    truth.move(cmds[0].joint_action);
    ++t;
  }
  const Stats s = stats_of(us);
  step_results()["in-process"] = StepResult{true, "", s, 0};
  state.counters["belief_p50_us"] = stats_of(belief_us).p50;
  state.counters["planner_p50_us"] = stats_of(planner_us).p50;
  state.counters["arbiter_p50_us"] = stats_of(arbiter_us).p50;
  state.counters["p50_us"] = s.p50;
  state.counters["p99_us"] = s.p99;
  state.counters["mean_us"] = s.mean;
  state.counters["max_us"] = s.max;
}

// ---- the table

std::string fixed(double v, int digits = 1) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return buf;
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string machine() {
  utsname u{};
  uname(&u);
  std::string cpu;
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return std::string(u.sysname) + " " + u.release + ", " +
         std::to_string(std::thread::hardware_concurrency()) + " cores" +
         (cpu.empty() ? "" : " (" + cpu + ")");
}

std::string table(const std::string& load_before) {
  std::ostringstream o;
  auto find = [](const std::string& key) -> const RttResult* {
    const auto it = rtt_results().find(key);
    return it == rtt_results().end() || !it->second.ok ? nullptr : &it->second;
  };
  const RttResult* hot = find("back-to-back");
  const RttResult* paced = find("1kHz");
  const RttResult* handed = find("1kHz-waitset");
  auto ratio = [](double p50, const RttResult* r) {
    return r ? fixed(p50 / r->rtt.p50, 1) + "×" : std::string("–");
  };
  // The floor of a step over DDS (issue 13): its compute in one process plus the pipeline's four
  // one-way hops, i.e. two paced ddsperf round trips, both measured in this run.
  std::optional<double> floor;
  if (const auto it = step_results().find("in-process");
      paced && it != step_results().end() && it->second.ok)
    floor = it->second.latency.p50 + 2.0 * paced->rtt.p50;
  o << "| vendor | steps | p50 µs | p99 µs | mean µs | max µs | ddsperf RTT p50 µs | ratio | ratio "
       "to ddsperf at 1 kHz "
       "| ratio to transport RTT | p50 / floor | p99 / p50 |\n"
    << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  std::vector<std::pair<std::string, std::string>> cases;  // (row, the vendor it runs on)
  for (const std::string& vendor : services::deployment_names())
    for (bool secure : {false, true}) cases.emplace_back(case_name(vendor, secure), vendor);
  for (const auto& [name, vendor] : cases) {
    const auto it = step_results().find(name);
    if (it == step_results().end()) continue;
    const StepResult& r = it->second;
    if (!r.ok) {
      o << "| " << name << " | failed: " << r.error << " |||||||||||\n";
      continue;
    }
    o << "| " << name << " | " << r.latency.n << " | " << fixed(r.latency.p50) << " | "
      << fixed(r.latency.p99) << " | " << fixed(r.latency.mean) << " | " << fixed(r.latency.max)
      << " | " << (hot ? fixed(hot->rtt.p50) : "–") << " | " << ratio(r.latency.p50, hot) << " | "
      << ratio(r.latency.p50, paced) << " | " << ratio(r.latency.p50, find("transport-" + name))
      << " | " << (floor ? fixed(r.latency.p50 / *floor, 2) + "×" : std::string("–")) << " | "
      << (r.latency.p50 > 0 ? fixed(r.latency.p99 / r.latency.p50, 2) + "×" : std::string("–"))
      << " |\n";
  }
  o << "\n| baseline, same run | p50 µs | p99 µs | mean µs | max µs | samples "
       "|\n|---|---:|---:|---:|---:|---:|\n";
  auto row = [&](const std::string& name, const Stats& st, std::uint64_t n) {
    o << "| " << name << " | " << fixed(st.p50) << " | " << fixed(st.p99) << " | " << fixed(st.mean)
      << " | " << fixed(st.max) << " | " << n << " |\n";
  };
  if (hot) row("ddsperf ping/pong RTT, back to back (listener)", hot->rtt, hot->roundtrips);
  if (paced) row("ddsperf ping/pong RTT, 1 kHz (listener)", paced->rtt, paced->roundtrips);
  if (handed) row("ddsperf ping/pong RTT, 1 kHz (waitset)", handed->rtt, handed->roundtrips);
  for (const auto& [name, vendor] : cases)
    if (const RttResult* r = find("transport-" + name))
      row("transport RTT, " + name + ", 1 kHz", r->rtt, r->rtt.n);
  if (const auto it = step_results().find("in-process");
      it != step_results().end() && it->second.ok)
    row("one step in-process (no DDS)", it->second.latency, it->second.latency.n);
  o << "\n- " << utc_now() << "; " << machine() << "; load average " << load_before << " before, "
    << load_average() << " after (the machine is shared: figures move with its load).\n";
  o << "- Step latency: publish of the last agent's observation of step t → the last agent holds "
       "the command of step t; "
    << "scenario " << fs::path(g_settings.scenario).filename().string() << ", seed "
    << g_settings.seed << ", "
    << "Algorithm 3 (filter), one belief replica, " << g_settings.gap.count()
    << " µs between a command and the next step; mixed = agents on Fast DDS, world and services on "
       "Cyclone DDS; every process answers in its "
    << (g_settings.answer_in == "callback" ? "vendor's delivery thread" : "own loop thread")
    << " (--answer-in=" << g_settings.answer_in << ").\n";
  o << "- in-process = the same belief, planner and arbiter nodes polled in one thread over the "
       "in-memory transport: "
    << "the compute floor of a step, no DDS and no thread wake-ups.\n";
  if (floor)
    o << "- floor = in-process p50 + 2 × ddsperf RTT p50 at 1 kHz = " << fixed(*floor)
      << " µs: the step's compute and its four one-way hops (observation → replica → planner → "
         "arbiter → agents). Targets: p50 ≤ 1.5× the floor on Cyclone DDS and mixed, ≤ 2× on Fast "
         "DDS; p99 ≤ 5× p50.\n";
  o << "- transport RTT = one round trip over this project's transport (proposal out, command "
       "back) between this process and "
    << "a second one answering from run_node as a service does, one a ms, same profiles as the "
       "services: what two of the "
    << "pipeline's hops cost without the services' work.\n";
  for (const RttResult* r : {hot, paced, handed}) {
    if (!r) continue;
    o << "- `" << r->pong_command << "` and `" << r->ping_command
      << "` (CYCLONEDDS_URI: 127.0.0.1, no multicast): ";
    if (r->ok)
      o << r->roundtrips << " round trips of 12 bytes; p50 " << fixed(r->rtt.p50)
        << " µs is the median of the per-second medians, p99 " << fixed(r->rtt.p99)
        << " µs the median of the per-second 99th percentiles.\n";
    else
      o << "failed: " << r->error << "\n";
  }
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (!parse_settings(argc, argv)) return 2;
  // Before the first Fast DDS participant: the factory reads this file once (see the file for why).
  if (std::getenv(kFastDdsDefaultProfiles) == nullptr) {
    g_settings.fastdds_library_file =
        std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/qos/fastdds_library.xml";
    setenv(kFastDdsDefaultProfiles, g_settings.fastdds_library_file.c_str(), 1);
  }
  if (!g_settings.pong_vendor.empty()) {
    try {
      return run_pong();
    } catch (const std::exception& e) {
      std::cerr << "step_latency_bench --pong: " << e.what() << '\n';
      return 1;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  try {
    (void)model();
  } catch (const std::exception& e) {
    std::cerr << "step_latency_bench: --scenario " << g_settings.scenario << ": " << e.what()
              << '\n';
    return 2;
  }
  const std::string load_before = load_average();
  if (g_settings.ddsperf) {
    for (const std::string mode : {"back-to-back", "1kHz", "1kHz-waitset"})
      benchmark::RegisterBenchmark(("ddsperf_rtt/" + mode).c_str(), bm_ddsperf, mode)
          ->Iterations(1)
          ->UseManualTime()
          ->Unit(benchmark::kMicrosecond);
  }
  benchmark::RegisterBenchmark("step_compute/in-process", bm_step_compute)
      ->Iterations(g_settings.steps)
      ->UseManualTime()
      ->Unit(benchmark::kMicrosecond);
  const std::vector<std::string> order = services::deployment_names();
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (std::find(g_settings.vendors.begin(), g_settings.vendors.end(), order[k]) ==
        g_settings.vendors.end())
      continue;
    for (bool secure : {false, true}) {
      if (secure && (g_settings.secure.empty() || order[k] == "mixed")) continue;
      benchmark::RegisterBenchmark(
          ("transport_rtt/" + case_name(order[k], secure)).c_str(), bm_transport_rtt, order[k],
          g_settings.domain_base + static_cast<std::uint32_t>(k) + (secure ? 7 : 0), secure)
          ->Iterations(g_settings.steps)
          ->UseManualTime()
          ->Unit(benchmark::kMicrosecond);
    }
  }
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (std::find(g_settings.vendors.begin(), g_settings.vendors.end(), order[k]) ==
        g_settings.vendors.end())
      continue;
    for (bool secure : {false, true}) {
      // Under DDS Security only Fast DDS: this program plays the world and every agent, one
      // participant each, and Cyclone DDS judges every secure participant of a process by the
      // first one's permissions; mixed vendors are refused (docs/security.md). The secure
      // transport round trip above covers Cyclone DDS.
      if (secure && (g_settings.secure.empty() || order[k] != "fastdds")) continue;
      benchmark::RegisterBenchmark(
          ("step_latency/" + case_name(order[k], secure)).c_str(), bm_step_latency, order[k],
          g_settings.domain_base + static_cast<std::uint32_t>(k) + (secure ? 4 : 0), secure)
          ->Iterations(g_settings.steps)
          ->UseManualTime()
          ->Unit(benchmark::kMicrosecond);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const std::string t = table(load_before);
  std::cout << '\n' << t;
  if (!g_settings.out.empty()) {
    std::ofstream out(g_settings.out);
    out << "# Per-step latency of the distributed mission\n\n"
        << "Measured by `bench/step_latency.sh` (bench/step_latency_bench.cpp); docs/design.md "
           "§4's "
           "target: p50 within 4× the "
           "ddsperf round trip (the pipeline has four one-way hops).\n\n"
        << t;
    if (!out) {
      std::cerr << "step_latency_bench: --out " << g_settings.out << ": cannot write\n";
      return 1;
    }
  }
  if (!g_failed) fs::remove_all(scratch_root());
  return g_failed ? 1 : 0;
}
