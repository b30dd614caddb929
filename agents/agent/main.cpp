// beliefguard-agent: one agent's process (--agent NAME).
#include "agent_node.hpp"
#include "beliefguard/transport/process_names.hpp"
#include "process_main.hpp"

// Only the option set-up can throw past run_process, and only on a programming error.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  using namespace beliefguard;
  CLI::App app{
      "beliefguard-agent: a robot — publishes its observation, executes its part of the command",
      "beliefguard-agent"};
  services::CommonOptions common;
  services::add_common_options(app, common);
  agents::AgentOptions options;
  app.add_option("--agent", options.name,
                 "the agent's name in the model (a scenario's robot; a .dpomdp agent, or its index "
                 "when unnamed)")
      ->required();
  return services::run_process(app, argc, argv, [&] {
    const std::string process = transport::agent_process(options.name);
    auto log = services::make_logger(process);
    services::log_startup(*log, process, common);
    services::install_stop_handlers();
    const std::unique_ptr<sim::MissionModel> model = services::load_mission_of(common);
    auto transport = services::open_for(process, common, model->identity());
    agents::AgentNode node(*model, options, *transport);
    const services::RunLoopOptions loop = services::loop_options(common, process);
    const int code = services::run_node(
        node, *transport, loop,
        [&](const services::NodeEvent& e) { services::log_events(*log, e); },
        services::g_stop_requested);
    log->info(
        "exit {}: {} observations, {} re-sent unconfirmed, {} actuations, {} stale commands not "
        "executed, "
        "{} refused (two arbiters)",
        code, node.observations_published(), node.observations_resent(),
        node.actuations_published(), node.stale_commands(), node.refused_commands());
    services::arm_teardown_watchdog(code);  // the transport is deleted on return
    return code;
  });
}
