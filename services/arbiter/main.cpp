// beliefguard-arbiter: the safety arbiter process and its decision log.
#include <malloc.h>  // malloc_trim (glibc)

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "arbiter_service.hpp"
#include "option_checks.hpp"
#include "process_main.hpp"

// Only the option set-up can throw past run_process, and only on a programming error.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  using namespace beliefguard;
  CLI::App app{"beliefguard-arbiter: checks every proposal (Algorithm 3, or 1/2) and commands",
               "beliefguard-arbiter"};
  services::CommonOptions common;
  services::add_common_options(app, common);
  std::string algorithm;  // "": the spec's (a scenario: filter)
  std::string decision_log;
  app.add_option("--algorithm", algorithm,
                 "filter (Algorithm 3) | greedy (1) | per-agent (2); default: the spec's (a "
                 "scenario: filter)")
      ->check(CLI::IsMember({"filter", "greedy", "per-agent"}));
  app.add_option("--decision-log", decision_log,
                 "append-only JSON lines, one per step, each written before its command; a log "
                 "that already has "
                 "lines is resumed from (default: none)")
      ->check(services::writable_file());
  std::uint32_t agent_lease_ms = 1000;
  services::add_number_option(app, "--agent-lease-ms", agent_lease_ms,
                              "an agent silent this long (and a lapsed liveliness lease) is lost: "
                              "fallback (default 1000)",
                              100u, 600000u);
  return services::run_process(app, argc, argv, [&] {
    auto log = services::make_logger("arbiter");
    services::log_startup(*log, "arbiter", common);
    log->info("decision log {}", decision_log.empty() ? "(none)" : decision_log);
    services::install_stop_handlers();
    const std::unique_ptr<sim::MissionModel> model = services::load_mission_of(
        common, algorithm.empty() ? std::nullopt : algorithm_from_string(algorithm));
    std::ofstream file;
    std::optional<services::DecisionLogState> resume;
    if (!decision_log.empty()) {
      // A log with lines: this arbiter replaces one that died; it continues that mission.
      std::string text;
      if (std::ifstream in(decision_log); in) {
        std::ostringstream all;
        all << in.rdbuf();
        text = all.str();
      }
      if (const std::size_t whole = services::complete_prefix(text); whole != text.size()) {
        // Cut off mid-line by the crash: that command was never published (the line comes first).
        log->warn("--decision-log {}: dropping a last line cut off mid-write ({} bytes)",
                  decision_log, text.size() - whole);
        std::filesystem::resize_file(decision_log, whole);
        text.resize(whole);
      }
      if (!text.empty()) {
        std::istringstream in(text);
        try {
          resume = services::read_decision_log(in, decision_log, model->num_joint_actions());
        } catch (const std::invalid_argument& e) {
          log->error("{}", e.what());
          return 2;
        }
        log->info("--decision-log {} has {} decisions: resuming", decision_log,
                  resume->decisions.size());
      }
      file.open(decision_log, std::ios::app);
      if (!file)
        throw std::runtime_error("--decision-log " + decision_log + ": cannot open for appending");
    }
    services::ArbiterOptions options;
    options.step_timeout = std::chrono::milliseconds(common.step_timeout_ms);
    options.seed = common.seed;
    options.scenario = common.model.empty() ? common.scenario : common.model;
    options.agent_lease = std::chrono::milliseconds(agent_lease_ms);
    auto transport = services::open_for("arbiter", common, model->identity());
    services::ArbiterService node(*model, options, *transport, file.is_open() ? &file : nullptr,
                                  resume ? &*resume : nullptr);
    if (resume) {
      // Every logged decision, parsed, and the log's text (~570 bytes a step) were freed into the
      // heap, not to the system: hand those pages back, or a restarted arbiter's RSS keeps them.
      resume.reset();
      malloc_trim(0);
    }
    const services::RunLoopOptions loop = services::loop_options(common, "arbiter");
    const int code = services::run_node(
        node, *transport, loop,
        [&](const services::NodeEvent& e) { services::log_events(*log, e); },
        services::g_stop_requested);
    const auto& s = node.summary();
    log->info("exit {}: outcome {}, {} steps, {} interventions, {} fallbacks", code, s.outcome,
              s.steps, s.interventions, s.fallbacks);
    services::arm_teardown_watchdog(code);  // the transport is deleted on return
    return code;
  });
}
