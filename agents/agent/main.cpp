// beliefguard-agent: one robot's process (--agent NAME).
#include "agent_node.hpp"
#include "beliefguard/config/scenario.hpp"
#include "process_main.hpp"

int main(int argc, char** argv) {
  using namespace beliefguard;
  CLI::App app{"beliefguard-agent: a robot — publishes its observation, executes its part of the command",
               "beliefguard-agent"};
  services::CommonOptions common;
  services::add_common_options(app, common);
  agents::AgentOptions options;
  app.add_option("--agent", options.name, "the robot's name in the scenario")->required();
  return services::run_process(app, argc, argv, [&] {
    const std::string process = "agent-" + options.name;
    auto log = services::make_logger(process);
    services::log_startup(*log, process, common);
    services::install_stop_handlers();
    const GridScenario scenario = load_scenario(common.scenario);
    const grid::GridModel model(scenario.params);
    options.fallback = scenario.mission.fallback;
    auto transport = services::open_for(process, common);
    agents::AgentNode node(model, options, *transport);
    services::RunLoopOptions loop;
    loop.idle_timeout = std::chrono::milliseconds(common.idle_timeout_ms);
    loop.linger = services::kExitLinger;
    const int code = services::run_node(
        node, *transport, loop, [&](const services::NodeEvent& e) { services::log_events(*log, e); },
        services::g_stop_requested);
    log->info("exit {}: {} observations, {} re-sent unconfirmed, {} actuations, {} stale commands not executed, "
              "{} refused (two arbiters)",
              code, node.observations_published(), node.observations_resent(), node.actuations_published(),
              node.stale_commands(), node.refused_commands());
    services::arm_teardown_watchdog(code);  // the transport is deleted on return
    return code;
  });
}
