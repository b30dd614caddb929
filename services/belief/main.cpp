// beliefguard-belief: one belief replica (--replica K).
#include "belief_service.hpp"
#include "beliefguard/transport/process_names.hpp"
#include "option_checks.hpp"
#include "process_main.hpp"

// Only the option set-up can throw past run_process, and only on a programming error.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  using namespace beliefguard;
  CLI::App app{"beliefguard-belief: a belief replica — b^t from z^t and a^(t-1), with its digest",
               "beliefguard-belief"};
  services::CommonOptions common;
  services::add_common_options(app, common);
  services::BeliefOptions options;
  services::add_number_option(app, "--replica", options.replica,
                              "replica id (default 0; replica 0 owns the topic)", 0u, 15u);
  std::uint32_t republish_ms = 200;
  services::add_number_option(
      app, "--republish-ms", republish_ms,
      "re-publish the newest belief this often while waiting for the next step (default 200; 0 = "
      "never): a standby that takes over must deliver the current step, and the belief deadline "
      "is met",
      0u, 60000u);
  return services::run_process(app, argc, argv, [&] {
    const std::string process = transport::replica_process(options.replica);
    auto log = services::make_logger(process);
    services::log_startup(*log, process, common);
    services::install_stop_handlers();
    const std::unique_ptr<sim::MissionModel> model = services::load_mission_of(common);
    // Exclusive ownership: the lowest replica id is the strongest writer (hot standby after it).
    options.end_grace = std::chrono::milliseconds(common.step_timeout_ms);
    options.republish = std::chrono::milliseconds(republish_ms);
    log->info("replica {}: ownership strength {}, re-publish every {} ms", options.replica,
              100 - options.replica, republish_ms);
    auto transport = services::open_for(process, common, model->identity(), 100 - options.replica);
    services::BeliefService node(*model, options, *transport);
    const services::RunLoopOptions loop = services::loop_options(common, process);
    const int code = services::run_node(
        node, *transport, loop,
        [&](const services::NodeEvent& e) { services::log_events(*log, e); },
        services::g_stop_requested);
    const auto& c = node.counters();
    log->info(
        "exit {}: {} updates, {} re-published; observations {} accepted, {} malformed, {} "
        "duplicate, {} out of order, "
        "{} superseded by a snapshot",
        code, node.updates(), node.republished(), c.accepted, c.malformed, c.duplicate,
        c.out_of_order, c.superseded);
    const auto& u = node.catch_up();
    if (u.snapshots_adopted > 0)
      log->info(
          "caught up: {} snapshot(s) adopted, {} rejected; last from replica {} at step {}; first "
          "own belief {}",
          u.snapshots_adopted, u.snapshots_rejected, u.from_replica.value_or(0),
          u.snapshot_step.value_or(0),
          u.first_own_step ? std::to_string(*u.first_own_step) : std::string("none"));
    services::arm_teardown_watchdog(code);  // the transport is deleted on return
    return code;
  });
}
