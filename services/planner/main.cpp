// beliefguard-planner: the nominal planner process (or silent, for an outside planner).
#include "option_checks.hpp"
#include "planner_service.hpp"
#include "process_main.hpp"

// Only the option set-up can throw past run_process, and only on a programming error.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  using namespace beliefguard;
  CLI::App app{"beliefguard-planner: proposes the nominal joint action for each belief",
               "beliefguard-planner"};
  services::CommonOptions common;
  services::add_common_options(app, common);
  services::PlannerOptions options;
  std::string source = "nominal";
  app.add_option("--source", source,
                 "nominal (propose) | external (an outside planner publishes the proposals)")
      ->check(CLI::IsMember({"nominal", "external"}));
  services::add_number_option(app, "--unsafe-every", options.unsafe_every,
                              "fault injection: every N-th step propose an inadmissible joint "
                              "action on purpose (default 0: never)",
                              0u, 1000000u);
  return services::run_process(app, argc, argv, [&] {
    auto log = services::make_logger("planner");
    services::log_startup(*log, "planner", common);
    services::install_stop_handlers();
    const std::unique_ptr<sim::MissionModel> model = services::load_mission_of(common);
    options.external = source == "external";
    if (options.unsafe_every > 0)
      log->warn("fault injection: every {} step(s) an inadmissible proposal on purpose",
                options.unsafe_every);
    auto transport = services::open_for("planner", common, model->identity());
    services::PlannerService node(*model, options, *transport);
    const services::RunLoopOptions loop = services::loop_options(common, "planner");
    const int code = services::run_node(
        node, *transport, loop,
        [&](const services::NodeEvent& e) { services::log_events(*log, e); },
        services::g_stop_requested);
    log->info("exit {}: {} proposals, {} unsafe on purpose ({} of them commanded), {} re-sent",
              code, node.proposals(), node.unsafe_proposals(), node.unsafe_commanded(),
              node.resent());
    services::arm_teardown_watchdog(code);  // the transport is deleted on return
    return code;
  });
}
