// beliefguard-world: the ground-truth simulator process (stands in for the robots' physics).
#include <atomic>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "process_main.hpp"
#include "world_node.hpp"

int main(int argc, char** argv) {
  using namespace beliefguard;
  CLI::App app{"beliefguard-world: the mission's ground truth, sensing and motion", "beliefguard-world"};
  services::CommonOptions common;
  services::add_common_options(app, common);
  std::uint32_t replicas = 1;
  std::uint32_t start_timeout_ms = 30000;
  app.add_option("--replicas", replicas, "belief replicas to wait for before step 0 (default 1)")
      ->check(CLI::Range(1u, 16u));
  app.add_option("--start-timeout-ms", start_timeout_ms, "how long to wait for every process (default 30000)");
  std::string executed_log;
  app.add_option("--executed-log", executed_log,
                 "at exit, write the joint action executed at each step (\"STEP JOINT_ACTION\" lines) here");
  std::vector<std::string> skip_ready;
  app.add_option("--skip-ready", skip_ready, "a process not to wait for (started later, e.g. belief-2); repeatable");
  return services::run_process(app, argc, argv, [&] {
    auto log = services::make_logger("world");
    services::log_startup(*log, "world", common);
    services::install_stop_handlers();
    const GridScenario scenario = load_scenario(common.scenario);
    const grid::GridModel model(scenario.params);
    agents::WorldOptions options;
    options.seed = common.seed;
    options.start_timeout = std::chrono::milliseconds(start_timeout_ms);
    options.idle_timeout = std::chrono::milliseconds(common.idle_timeout_ms);
    options.settle = std::chrono::milliseconds(500);
    for (const grid::RobotSpec& r : model.params().robots) options.expect.insert("agent-" + r.name);
    for (std::uint32_t k = 0; k < replicas; ++k) options.expect.insert("belief-" + std::to_string(k));
    options.expect.insert("planner");
    options.expect.insert("arbiter");
    for (const std::string& name : skip_ready) {
      if (!options.expect.erase(name))
        throw std::invalid_argument("--skip-ready " + name + ": the world does not wait for such a process");
    }
    auto transport = services::open_for("world", common);
    agents::WorldNode node(model, scenario.mission, options, *transport);
    services::RunLoopOptions loop;
    loop.idle_timeout = std::chrono::milliseconds(common.idle_timeout_ms) + options.start_timeout;
    loop.linger = services::kExitLinger;
    const int code = services::run_node(
        node, *transport, loop, [&](const services::NodeEvent& e) { services::log_events(*log, e); },
        services::g_stop_requested);
    log->info("exit {}: outcome {}, {} steps", code, node.outcome().empty() ? "none" : node.outcome(), node.steps());
    // What the robots really did, for the launcher's check that every executed command was checked.
    if (!executed_log.empty()) {
      std::ofstream out(executed_log, std::ios::trunc);
      for (std::size_t t = 0; t < node.executed().size(); ++t) out << t << ' ' << node.executed()[t] << '\n';
      if (!out) log->error("cannot write --executed-log {}", executed_log);
    }
    return code;
  });
}
