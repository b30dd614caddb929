// What every service executable shares: the common flags, the per-process spdlog logger, the
// start-up log line, signal handling and the poll loop around a node.
#pragma once

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "beliefguard/config/mission_loader.hpp"
#include "beliefguard/model/diagnostic.hpp"
#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/transport/transport.hpp"
#include "node.hpp"
#include "node_events.hpp"
#include "transport_factory.hpp"

namespace beliefguard::services {

struct CommonOptions {
  std::string scenario;   // a grid scenario, or
  std::string model;      // a .pomdp/.dpomdp model with
  std::string spec;       // its safety spec and
  std::size_t steps = 0;  // the mission's length (flat models only)
  std::uint64_t seed = 1;
  std::string dds = default_vendor();  // a registered vendor (transport/vendors.hpp)
  std::uint32_t domain = 0;
  std::string qos;                        // profile file, "" = the vendor's built-in defaults
  std::uint32_t step_timeout_ms = 5000;   // a step's inputs must arrive within this
  std::uint32_t idle_timeout_ms = 60000;  // no progress for this long: give up (never hang)
  bool loopback = false;                  // pin the transport to 127.0.0.1
  std::vector<std::string> peers;  // unicast discovery on these hosts, no multicast (--peers A,B,…)
  std::string secure;              // a keyring folder (keyring.hpp): DDS Security; "" = plain
  std::string search = "factored";     // how grid decisions are found (synthesis.hpp Search)
  std::string answer_in = "callback";  // RunLoopOptions::answer_in_callback, or "loop"
  std::string ros_namespace;           // --namespace: TransportOptions::ros_namespace
};

/// --scenario | --model --spec --steps, --seed, --dds, --domain, --qos, --step-timeout-ms,
/// --loopback, --peers, --secure, --idle-timeout-ms, --search, --answer-in, --namespace.
void add_common_options(CLI::App& app, CommonOptions& options);

/// The mission the flags name (load_mission), with `algorithm` instead of the spec's when given.
/// Throws InputError (exit code 2) for bad files.
std::unique_ptr<sim::MissionModel> load_mission_of(
    const CommonOptions& options, std::optional<Algorithm> algorithm = std::nullopt);

/// The process's one logger (stderr, named after the process).
std::shared_ptr<spdlog::logger> make_logger(const std::string& process);
void log_startup(spdlog::logger& log, const std::string& process, const CommonOptions& options);
void log_events(spdlog::logger& log, const NodeEvent& event);

/// Set by SIGINT/SIGTERM.
extern std::atomic<bool> g_stop_requested;
void install_stop_handlers();

/// Opens the transport for `process` and subscribes nothing (the node does); it drops every sample
/// of a mission other than `mission` (the model's identity) on receipt.
std::unique_ptr<transport::Transport> open_for(const std::string& process,
                                               const CommonOptions& options,
                                               std::uint64_t mission,
                                               std::uint32_t belief_strength = 0);

/// Linger after the last publish so reliable samples still in flight reach their readers before
/// the writers are deleted.
inline constexpr std::chrono::milliseconds kExitLinger{500};

/// A service's run_node settings from its flags: the idle timeout, where it answers, kExitLinger,
/// and its diagnostics as `process`.
RunLoopOptions loop_options(const CommonOptions& options, const std::string& process);

/// Deleting the DDS participant at exit can hang: Fast DDS 2.9 was seen, once in a CI soak, to hang
/// a replica for 15 s after its last log line (then killed by the launcher). After the work is done
/// and logged, a process that has not exited `limit` later exits anyway with `code`, saying so.
void arm_teardown_watchdog(int code,
                           std::chrono::milliseconds limit = std::chrono::milliseconds(5000));

/// Parses flags, runs `body` and maps errors to exit codes: 0 ok, 1 failure, 2 bad input.
/// `body` returns the exit code.
template <typename Body>
int run_process(CLI::App& app, int argc, char** argv, Body body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return body();
  } catch (const InputError& e) {
    spdlog::error("{}: {}", app.get_name(), e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", app.get_name(), e.what());
    return 1;
  }
}

}  // namespace beliefguard::services
