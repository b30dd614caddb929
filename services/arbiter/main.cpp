// beliefguard-arbiter: the safety arbiter process and its decision log.
#include <fstream>

#include "arbiter_service.hpp"
#include "beliefguard/config/scenario.hpp"
#include "process_main.hpp"

int main(int argc, char** argv) {
  using namespace beliefguard;
  CLI::App app{"beliefguard-arbiter: checks every proposal (Algorithm 3, or 1/2) and commands", "beliefguard-arbiter"};
  services::CommonOptions common;
  services::add_common_options(app, common);
  std::string algorithm = "filter";
  std::string decision_log;
  app.add_option("--algorithm", algorithm, "filter (Algorithm 3, default) | greedy (1) | per-agent (2)")
      ->check(CLI::IsMember({"filter", "greedy", "per-agent"}));
  app.add_option("--decision-log", decision_log, "append-only JSON lines, one per step (default: none)");
  return services::run_process(app, argc, argv, [&] {
    auto log = services::make_logger("arbiter");
    services::log_startup(*log, "arbiter", common);
    log->info("algorithm {}, decision log {}", algorithm, decision_log.empty() ? "(none)" : decision_log);
    services::install_stop_handlers();
    const GridScenario scenario = load_scenario(common.scenario);
    const grid::GridModel model(scenario.params);
    std::ofstream file;
    if (!decision_log.empty()) {
      file.open(decision_log, std::ios::app);
      if (!file) throw std::runtime_error("--decision-log " + decision_log + ": cannot open for appending");
    }
    services::ArbiterOptions options;
    options.algorithm = *algorithm_from_string(algorithm);
    options.step_timeout = std::chrono::milliseconds(common.step_timeout_ms);
    options.seed = common.seed;
    options.scenario = common.scenario;
    auto transport = services::open_for("arbiter", common);
    services::ArbiterService node(model, scenario.mission, options, *transport, file.is_open() ? &file : nullptr);
    services::RunLoopOptions loop;
    loop.idle_timeout = std::chrono::milliseconds(common.idle_timeout_ms);
    loop.linger = services::kExitLinger;
    const int code = services::run_node(
        node, *transport, loop, [&](const services::NodeEvent& e) { services::log_events(*log, e); },
        services::g_stop_requested);
    const auto& s = node.summary();
    log->info("exit {}: outcome {}, {} steps, {} interventions, {} fallbacks", code, s.outcome, s.steps, s.interventions,
              s.fallbacks);
    return code;
  });
}
