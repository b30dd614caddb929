// Shared plumbing of the service executables (flags, logger, signals, transport).
#include "process_main.hpp"

#include <arpa/inet.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "beliefguard/transport/ros_names.hpp"
#include "keyring.hpp"
#include "option_checks.hpp"
#include "transport_factory.hpp"

namespace beliefguard::services {

std::atomic<bool> g_stop_requested{false};

namespace {
extern "C" void on_stop_signal(int) { g_stop_requested.store(true); }

// TransportOptions::loopback is newer than this file: set it when the interface has it, so the
// services build against either version of transport.hpp.
template <typename Options>
void set_loopback(Options& t, bool on) {
  if constexpr (requires { t.loopback; }) {
    t.loopback = on;
  } else {
    (void)t;
    (void)on;
  }
}
}  // namespace

void add_common_options(CLI::App& app, CommonOptions& o) {
  CLI::Option* scenario =
      app.add_option("--scenario", o.scenario, "grid scenario file (YAML)")->check(readable_file());
  CLI::Option* model =
      app.add_option("--model", o.model, "a .pomdp or .dpomdp model (with --spec and --steps)")
          ->check(readable_file());
  scenario->excludes(model);
  app.add_option("--spec", o.spec, "the model's safety spec (YAML)")
      ->needs(model)
      ->check(readable_file());
  add_number_option(app, "--steps", o.steps, "a flat model's mission length", std::size_t{1},
                    std::size_t{100000000})
      ->needs(model);
  add_number_option(app, "--seed", o.seed, "world and noise seed (default 1)");
  add_search_option(app, o.search);
  add_answer_in_option(app, o.answer_in);
  app.add_option("--dds", o.dds, one_of(vendor_names()))->check(CLI::IsMember(vendor_names()));
  add_number_option(app, "--domain", o.domain, "DDS domain id (default 0)", 0u, 232u);
  app.add_option("--qos", o.qos, "QoS profile file (Fast DDS XML or Cyclone DDS config)")
      ->check(readable_file());
  add_number_option(app, "--step-timeout-ms", o.step_timeout_ms,
                    "deadline of a step's inputs (default 5000)", 1u, 3600000u);
  CLI::Option* loopback =
      app.add_flag("--loopback", o.loopback,
                   "pin discovery and data to 127.0.0.1 (one host; the launcher sets it)");
  app.add_option("--peers", o.peers,
                 "discover by unicast on these hosts' IPv4 addresses, A,B,… (no multicast)")
      ->delimiter(',')
      ->check(CLI::Validator(
          [](std::string& peer) {
            in_addr a{};
            return inet_pton(AF_INET, peer.c_str(), &a) == 1
                       ? std::string()
                       : "'" + peer + "' is not an IPv4 address (expected e.g. 10.77.0.10)";
          },
          "IPV4"))
      ->excludes(loopback);
  app.add_option("--secure", o.secure,
                 "DDS Security with the keyring in this folder (`beliefguard keys`): this "
                 "process's identity authenticates, its permissions limit what it publishes "
                 "and reads, payloads are encrypted")
      ->check(CLI::ExistingDirectory);
  add_namespace_option(app, o.ros_namespace);
  add_number_option(app, "--idle-timeout-ms", o.idle_timeout_ms,
                    "give up after this long without progress (default 60000)", 1u, 86400000u);
}

std::shared_ptr<spdlog::logger> make_logger(const std::string& process) {
  auto log = spdlog::stderr_color_mt(process);
  log->set_pattern("%Y-%m-%dT%H:%M:%S.%e [%n] %l: %v");
  log->flush_on(spdlog::level::info);
  spdlog::set_default_logger(log);
  return log;
}

RunLoopOptions loop_options(const CommonOptions& options, const std::string& process) {
  RunLoopOptions loop;
  loop.diagnostics_name =
      transport::diagnostic_name(transport::normalized_namespace(options.ros_namespace), process);
  loop.idle_timeout = std::chrono::milliseconds(options.idle_timeout_ms);
  loop.linger = kExitLinger;
  loop.answer_in_callback = options.answer_in == "callback";
  return loop;
}

void log_startup(spdlog::logger& log, const std::string& process, const CommonOptions& o) {
  std::string discovery = o.loopback ? "loopback" : "multicast";
  if (!o.peers.empty()) {
    discovery = "unicast peers";
    for (std::size_t i = 0; i < o.peers.size(); ++i) discovery += (i ? "," : " ") + o.peers[i];
  }
  const std::string mission = o.model.empty() ? "scenario " + o.scenario
                                              : "model " + o.model + ", spec " + o.spec + ", " +
                                                    std::to_string(o.steps) + " steps";
  log.info(
      "{} starting: {}, seed {}, vendor {}, domain {}, QoS {}, step timeout {} ms, discovery {}, "
      "{}",
      process, mission, o.seed, o.dds, o.domain, o.qos.empty() ? "(vendor defaults)" : o.qos,
      o.step_timeout_ms, discovery, o.secure.empty() ? "plain DDS" : "DDS Security " + o.secure);
}

void log_events(spdlog::logger& log, const NodeEvent& e) {
  {
    switch (e.level) {
      case EventLevel::kInfo:
        log.info("{}", e.text);
        break;
      case EventLevel::kWarn:
        log.warn("{}", e.text);
        break;
      case EventLevel::kError:
        log.error("{}", e.text);
        break;
    }
  }
}

void arm_teardown_watchdog(int code, std::chrono::milliseconds limit) {
  std::thread([code, limit] {
    std::this_thread::sleep_for(limit);
    std::fprintf(
        stderr,
        "deleting the DDS entities did not finish within %lld ms: exiting with %d without it\n",
        static_cast<long long>(limit.count()), code);
    std::fflush(stderr);
    std::_Exit(code);
  }).detach();
}

void install_stop_handlers() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

std::unique_ptr<sim::MissionModel> load_mission_of(const CommonOptions& o,
                                                   std::optional<Algorithm> algorithm) {
  MissionFiles files;
  files.scenario = o.scenario;
  files.model = o.model;
  files.spec = o.spec;
  if (o.steps > 0) files.steps = o.steps;
  files.algorithm = algorithm;
  files.search = search_from_string(o.search);
  std::vector<Diagnostic> warnings;
  std::unique_ptr<sim::MissionModel> m = load_mission(files, &warnings);
  for (const Diagnostic& w : warnings) spdlog::warn("{}", w.to_string());
  spdlog::info("mission {:016x}: {} model, {} agents, {} joint actions, algorithm {}, lookahead {}",
               m->identity(), sim::to_string(m->kind()), m->num_agents(), m->num_joint_actions(),
               to_string(m->algorithm()), to_string(m->lookahead()));
  return m;
}

std::unique_ptr<transport::Transport> open_for(const std::string& process,
                                               const CommonOptions& o,
                                               std::uint64_t mission,
                                               std::uint32_t belief_strength) {
  transport::TransportOptions t;
  t.mission = mission;
  t.domain = o.domain;
  t.participant_name = process;
  t.qos_file = o.qos;
  t.belief_strength = belief_strength;
  set_loopback(t, o.loopback);
  t.peers = o.peers;
  t.ros_namespace = transport::normalized_namespace(o.ros_namespace);
  if (!o.secure.empty())
    t.security = secure_participant(o.secure, process, o.dds, o.domain, o.ros_namespace);
  return open_transport(o.dds, t);
}

}  // namespace beliefguard::services
