// beliefguard-world: the ground-truth simulator process (stands in for the robots' physics), or
// with --external the step clock alone, beside the team's own robots.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "beliefguard/transport/process_names.hpp"
#include "option_checks.hpp"
#include "process_main.hpp"
#include "world_node.hpp"

namespace {
// SIGUSR1s received: the launcher releases one hold of --hold-after with each, in order.
std::atomic<std::uint32_t> g_releases{0};
extern "C" void on_release(int) { g_releases.fetch_add(1); }
}  // namespace

// Only the option set-up can throw past run_process, and only on a programming error.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  using namespace beliefguard;
  CLI::App app{"beliefguard-world: the mission's ground truth, sensing and motion",
               "beliefguard-world"};
  services::CommonOptions common;
  services::add_common_options(app, common);
  std::uint32_t replicas = 1;
  std::uint32_t start_timeout_ms = 30000;
  services::add_number_option(app, "--replicas", replicas,
                              "belief replicas to wait for before step 0 (default 1)", 1u, 16u);
  services::add_number_option(app, "--start-timeout-ms", start_timeout_ms,
                              "how long to wait for every process (default 30000)", 1u, 86400000u);
  std::string executed_log;
  app.add_option(
         "--executed-log", executed_log,
         "write the joint action executed at each step here as it is executed (\"STEP "
         "JOINT_ACTION\" "
         "lines, "
         "flushed each: the file is complete up to the last executed step even after kill -9)")
      ->check(services::writable_file());
  bool external = false;
  app.add_flag("--external", external,
               "the robots keep the truth and sense themselves: keep the step clock only (a "
               "--model mission; it ends at --steps)");
  std::vector<std::uint32_t> hold_after;
  services::add_number_option(app, "--hold-after", hold_after,
                              "hold the mission after this step until a SIGUSR1 comes (one per "
                              "hold, in order): the launcher's --fault …@step=N lands at step N; "
                              "repeatable");
  std::vector<std::string> skip_ready;
  app.add_option("--skip-ready", skip_ready,
                 "a process not to wait for (started later, e.g. belief-2); repeatable");
  return services::run_process(app, argc, argv, [&] {
    auto log = services::make_logger("world");
    services::log_startup(*log, "world", common);
    services::install_stop_handlers();
    const std::unique_ptr<sim::MissionModel> model = services::load_mission_of(common);
    if (external && model->kind() == sim::ModelKind::kGrid)
      throw InputError(Diagnostic{Severity::kError,
                                  common.scenario,
                                  {},
                                  "--external: the grid's world is the case study's simulator; a "
                                  "world of your own robots needs a --model mission"});
    agents::WorldOptions options;
    options.seed = common.seed;
    options.external = external;
    options.start_timeout = std::chrono::milliseconds(start_timeout_ms);
    options.idle_timeout = std::chrono::milliseconds(common.idle_timeout_ms);
    // A ready heartbeat proves the heartbeat topic matched between that process and the world, not
    // that every agent's observation writer matched every replica (Fast DDS ↔ Cyclone DDS matching
    // takes 1.5–4.5 s, docs/design.md §4): at 500 ms a standby replica of a mixed run sometimes
    // missed step 0's observations and could never form a belief.
    options.settle = std::chrono::milliseconds(2000);
    options.end_handshake = std::chrono::milliseconds(5000);
    for (const std::string& name : model->agent_names())
      options.expect.insert(transport::agent_process(name));
    for (std::uint32_t k = 0; k < replicas; ++k)
      options.expect.insert(transport::replica_process(k));
    options.expect.insert("planner");
    options.expect.insert("arbiter");
    if (!hold_after.empty()) {
      std::sort(hold_after.begin(), hold_after.end());
      hold_after.erase(std::unique(hold_after.begin(), hold_after.end()), hold_after.end());
      struct sigaction sa {};
      sa.sa_handler = on_release;
      sa.sa_flags = SA_RESTART;
      sigemptyset(&sa.sa_mask);
      sigaction(SIGUSR1, &sa, nullptr);
      // Step `step` opens once every hold before it was released.
      options.may_open = [holds = hold_after](std::uint32_t step) {
        const auto due = std::upper_bound(holds.begin(), holds.end(), step - 1) - holds.begin();
        return g_releases.load() >= static_cast<std::uint32_t>(due);
      };
    }
    for (const std::string& name : skip_ready) {
      if (!options.expect.erase(name))
        throw std::invalid_argument("--skip-ready " + name +
                                    ": the world does not wait for such a process");
    }
    // What the robots really did, for the launcher's check that every executed command was checked.
    std::ofstream executed;
    if (!executed_log.empty()) {
      executed.open(executed_log, std::ios::trunc);
      if (!executed)
        throw std::runtime_error("--executed-log " + executed_log + ": cannot open for writing");
      options.on_executed = [&](std::uint32_t step, std::size_t joint_action) {
        executed << step << ' ' << joint_action << '\n';
        executed.flush();
        if (!executed)
          throw std::runtime_error("--executed-log " + executed_log + ": write failed");
      };
    }
    auto transport = services::open_for("world", common, model->identity());
    agents::WorldNode node(*model, options, *transport);
    services::RunLoopOptions loop = services::loop_options(common, "world");
    loop.idle_timeout += options.start_timeout;
    const int code = services::run_node(
        node, *transport, loop,
        [&](const services::NodeEvent& e) { services::log_events(*log, e); },
        services::g_stop_requested);
    const agents::ActuationCounters& c = node.counters();
    log->info(
        "exit {}: outcome {}, {} steps; actuations {} accepted, {} duplicate, {} out of order, {} "
        "malformed, {} from a replaced incarnation; sensing re-sent {} times",
        code, node.outcome().empty() ? "none" : node.outcome(), node.steps(), c.accepted,
        c.duplicate, c.out_of_order, c.malformed, c.superseded, node.resends());
    services::arm_teardown_watchdog(code);  // the transport is deleted on return
    return code;
  });
}
