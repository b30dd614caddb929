// beliefguard-planner: the nominal planner process (or silent, for an outside planner).
#include "beliefguard/config/scenario.hpp"
#include "planner_service.hpp"
#include "process_main.hpp"

int main(int argc, char** argv) {
  using namespace beliefguard;
  CLI::App app{"beliefguard-planner: proposes the nominal joint action for each belief", "beliefguard-planner"};
  services::CommonOptions common;
  services::add_common_options(app, common);
  services::PlannerOptions options;
  std::string source = "nominal";
  app.add_option("--source", source, "nominal (propose) | external (an outside planner publishes the proposals)")
      ->check(CLI::IsMember({"nominal", "external"}));
  return services::run_process(app, argc, argv, [&] {
    auto log = services::make_logger("planner");
    services::log_startup(*log, "planner", common);
    services::install_stop_handlers();
    const GridScenario scenario = load_scenario(common.scenario);
    const grid::GridModel model(scenario.params);
    options.nominal = scenario.mission.planner;
    options.external = source == "external";
    auto transport = services::open_for("planner", common);
    services::PlannerService node(model, options, *transport);
    services::RunLoopOptions loop;
    loop.idle_timeout = std::chrono::milliseconds(common.idle_timeout_ms);
    loop.linger = services::kExitLinger;
    const int code = services::run_node(
        node, *transport, loop, [&](const services::NodeEvent& e) { services::log_events(*log, e); },
        services::g_stop_requested);
    log->info("exit {}: {} proposals", code, node.proposals());
    return code;
  });
}
