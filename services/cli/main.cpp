// `beliefguard`: the command line over the library — check a model, filter a trace, shield a
// trace or a closed loop with the DTBF algorithms. Exit codes: 0 ok, 2 bad input, 3 impossible
// observation.
#include <arpa/inet.h>

#include <CLI/CLI.hpp>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "decision_log_check.hpp"
#include "evaluate_command.hpp"
#include "keys_command.hpp"
#include "option_checks.hpp"
#include "run_command.hpp"
#include "simulate_command.hpp"
#include "watch_command.hpp"

namespace {
namespace services = beliefguard::services;
using namespace beliefguard::cli;
using services::add_answer_in_option;
using services::add_number_option;
using services::add_search_option;
using services::readable_file;
using services::writable_dir;
using services::writable_file;

// A subcommand and what it runs once its options are parsed (they live as long as the action).
struct Subcommand {
  CLI::App* app;
  std::function<int()> run;
};

// What `--dds` of run and soak takes, with what "mixed" puts where.
std::string deployments_help() {
  std::string help = services::one_of(services::deployment_names());
  if (const auto mixed = services::find_deployment("mixed"))
    help += " (mixed: agents on " + mixed->agents + ", the rest on " + mixed->services + ")";
  return help;
}

Subcommand add_check_model(CLI::App& app) {
  auto options = std::make_shared<CheckModelOptions>();
  CheckModelOptions& check = *options;
  CLI::App* check_cmd =
      app.add_subcommand("check-model", "Load a .pomdp or .dpomdp file and summarise it");
  check_cmd->add_option("FILE", check.file, "model file (.pomdp, .POMDP, .dpomdp)")
      ->required()
      ->check(readable_file());
  check_cmd->add_flag("--json", check.json, "one JSON object instead of text");
  check_cmd->add_flag("--states", check.states,
                      "also list every state's index and name (what a safety spec's states: "
                      "names: an index, a name, a range 0..63 or a pattern like u0*_g*)");
  return {check_cmd, [options] { return run_check_model(*options, std::cout, std::cerr); }};
}

Subcommand add_filter(CLI::App& app) {
  auto options = std::make_shared<FilterOptions>();
  FilterOptions& filter = *options;
  CLI::App* filter_cmd = app.add_subcommand("filter",
                                            "Run the joint-belief filter (eq. 1) over a trace of "
                                            "'ACTION OBSERVATION' lines; JSON lines out");
  filter_cmd->add_option("FILE", filter.file, "model file")->required()->check(readable_file());
  filter_cmd->add_option("--trace", filter.trace, "trace file (default: standard input)")
      ->check(readable_file());
  return {filter_cmd, [options] { return run_filter(*options, std::cin, std::cout, std::cerr); }};
}

Subcommand add_shield(CLI::App& app) {
  auto options = std::make_shared<ShieldOptions>();
  ShieldOptions& shield = *options;
  auto format = std::make_shared<std::string>("json");
  auto closed_loop = std::make_shared<std::size_t>(0);
  CLI::App* shield_cmd =
      app.add_subcommand("shield",
                         "Decide a safe joint action at every step of a trace ('EXECUTED "
                         "OBSERVATION [NOMINAL]' lines) "
                         "or of a simulated closed loop, with Algorithm 1, 2 or 3");
  shield_cmd->add_option("FILE", shield.file, "model file")->required()->check(readable_file());
  shield_cmd->add_option("--spec", shield.spec, "safety spec (YAML)")
      ->required()
      ->check(readable_file());
  shield_cmd->add_option("--algorithm", shield.algorithm,
                         "greedy | per-agent | filter (overrides the spec)");
  shield_cmd->add_option("--lookahead", shield.lookahead,
                         "predicted | worst_case | paper (overrides the spec)");
  add_search_option(*shield_cmd, shield.search);
  CLI::Option* trace_opt =
      shield_cmd->add_option("--trace", shield.trace, "trace file (default: standard input)")
          ->check(readable_file());
  shield_cmd->add_option("--format", *format, "json (one line per decision) | table (for people)")
      ->check(CLI::IsMember({"json", "table"}));
  CLI::Option* loop_opt = add_number_option(
      *shield_cmd, "--closed-loop", *closed_loop,
      "instead of a trace: simulate N steps, drawing the true state and observations from the "
      "model; "
      "the nominal is the myopic reward-maximising action, executed unchecked in a comparison run",
      std::size_t{1}, std::size_t{1000000});
  loop_opt->excludes(trace_opt);
  add_number_option(*shield_cmd, "--seed", shield.seed, "seed of the closed loop (default 1)")
      ->needs(loop_opt);
  CLI::Option* online_opt = shield_cmd->add_flag(
      "--online", shield.online,
      "in a live loop, on standard input: per step, a NOMINAL line (filter only), the decision "
      "printed at once, then an 'EXECUTED OBSERVATION' line");
  online_opt->excludes(trace_opt)->excludes(loop_opt);
  auto on_error = std::make_shared<std::string>("stop");
  shield_cmd
      ->add_option("--on-error", *on_error,
                   "a malformed or impossible online line: stop (exit 2 or 3) | skip (report it, "
                   "read again)")
      ->check(CLI::IsMember({"stop", "skip"}))
      ->needs(online_opt);
  return {shield_cmd, [options, format, closed_loop, loop_opt, on_error] {
            options->format = *format == "table" ? OutputFormat::kTable : OutputFormat::kJson;
            options->skip_bad_lines = *on_error == "skip";
            if (*loop_opt) options->closed_loop_steps = *closed_loop;
            return run_shield(*options, std::cin, std::cout, std::cerr);
          }};
}

Subcommand add_evaluate(CLI::App& app) {
  auto options = std::make_shared<EvaluateOptions>();
  EvaluateOptions& evaluate = *options;
  evaluate.jobs = std::max(1u, std::thread::hardware_concurrency());
  CLI::App* evaluate_cmd = app.add_subcommand(
      "evaluate",
      "Monte Carlo evaluation of the grid case study: K seeded worlds per policy (the same worlds "
      "for each), "
      "rates with 95% intervals, safety counters; deterministic for a seed whatever --jobs");
  evaluate_cmd
      ->add_option("--scenario", evaluate.scenario,
                   "scenario file (YAML), e.g. deploy/scenarios/subt-12x12.yaml")
      ->required()
      ->check(readable_file());
  add_number_option(*evaluate_cmd, "--worlds", evaluate.worlds, "worlds per policy (default 100)",
                    std::size_t{1}, std::size_t{10000000});
  add_number_option(*evaluate_cmd, "--seed", evaluate.seed, "evaluation seed (default 1)");
  add_number_option(*evaluate_cmd, "--jobs", evaluate.jobs,
                    "worker threads (default: the number of cores; at most " +
                        std::to_string(kJobsPerCore) + " per core)",
                    std::size_t{1}, std::size_t{1024});
  evaluate_cmd->add_flag("--json", evaluate.json, "one JSON line per policy instead of the table");
  evaluate_cmd
      ->add_option("--out", evaluate.out_dir,
                   "write evaluation.md and h_distribution.svg into this folder")
      ->check(writable_dir());
  evaluate_cmd->add_option("--lookahead", evaluate.lookahead,
                           "predicted | worst_case | paper (overrides the scenario)");
  add_search_option(*evaluate_cmd, evaluate.search);
  evaluate_cmd->add_option("--policies", evaluate.policies,
                           "comma-separated subset of nominal,filter,synthesize");
  evaluate_cmd->add_flag("!--no-progress", evaluate.progress, "no progress bar on stderr");
  return {evaluate_cmd, [options] { return run_evaluate(*options, std::cout, std::cerr); }};
}

Subcommand add_simulate(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  SimulateOptions& simulate = *options;
  CLI::App* simulate_cmd =
      app.add_subcommand("simulate",
                         "One closed-loop mission of the grid case study: true world, sensing, "
                         "joint belief, decision, true motion");
  simulate_cmd
      ->add_option("--scenario", simulate.scenario,
                   "scenario file (YAML), e.g. deploy/scenarios/subt-12x12.yaml")
      ->required()
      ->check(readable_file());
  add_number_option(*simulate_cmd, "--seed", simulate.seed, "world and noise seed (default 1)");
  simulate_cmd
      ->add_option("--policy", simulate.policy, "nominal | filter | synthesize (default filter)")
      ->check(CLI::IsMember({"nominal", "filter", "synthesize"}));
  simulate_cmd
      ->add_option("--svg", simulate.svg,
                   "write the mission picture (map, trajectory, interventions, h) here")
      ->check(writable_file());
  simulate_cmd->add_flag("--json", simulate.json,
                         "one JSON line per step and a final summary line");
  simulate_cmd->add_option("--lookahead", simulate.lookahead,
                           "predicted | worst_case | paper (overrides the scenario)");
  add_search_option(*simulate_cmd, simulate.search);
  add_number_option(*simulate_cmd, "--step-limit", simulate.step_limit,
                    "steps before timeout (overrides the scenario)", std::size_t{1},
                    std::size_t{1000000});
  return {simulate_cmd, [options] { return run_simulate(*options, std::cout, std::cerr); }};
}

// --secure and --namespace of run and soak (a secure mission's namespace is its keyring's: keys
// --namespace).
void add_secure_option(CLI::App& cmd, RunOptions& o) {
  cmd.add_option("--secure", o.secure,
                 "DDS Security: every process with its identity from this keyring folder "
                 "(`beliefguard keys`, with the mission's --namespace)")
      ->check(CLI::ExistingDirectory);
  services::add_namespace_option(cmd, o.ros_namespace);
}

Subcommand add_keys(CLI::App& app) {
  auto options = std::make_shared<KeysOptions>();
  KeysOptions& keys = *options;
  CLI::App* keys_cmd = app.add_subcommand(
      "keys",
      "Make a mission's DDS Security material: a CA, one identity per process (one certificate "
      "per vendor), the governance document and each identity's permissions, signed");
  CLI::Option* scenario =
      keys_cmd->add_option("--scenario", keys.scenario, "grid scenario file (its robots)")
          ->check(services::readable_file());
  CLI::Option* model =
      keys_cmd->add_option("--model", keys.model, "a .pomdp or .dpomdp model (its agents)")
          ->check(services::readable_file());
  scenario->excludes(model);
  keys_cmd->add_option("--out", keys.out_dir, "the keyring folder")
      ->required()
      ->check(services::writable_dir());
  add_number_option(*keys_cmd, "--days", keys.days, "validity from now (default 365)", 1u, 36500u);
  add_number_option(*keys_cmd, "--replicas", keys.replicas,
                    "belief replica identities belief-0 … (default 4; run --replicas at most this)",
                    1u, 16u);
  keys_cmd->add_flag("--force", keys.force, "replace a keyring already in --out");
  services::add_namespace_option(*keys_cmd, keys.ros_namespace);
  return {keys_cmd, [options] { return run_keys(*options, std::cout, std::cerr); }};
}

Subcommand add_run(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  RunOptions& run = *options;
  CLI::App* run_cmd = app.add_subcommand(
      "run",
      "The distributed mission: world, agents, belief replicas, planner and arbiter as separate "
      "processes over "
      "DDS on loopback; the outcome, logs, decision log and mission picture in --out");
  CLI::Option* run_scenario =
      run_cmd
          ->add_option("--scenario", run.scenario,
                       "grid scenario file (default deploy/scenarios/subt-12x12.yaml)")
          ->check(readable_file());
  CLI::Option* run_model =
      run_cmd
          ->add_option("--model", run.model, "a .pomdp or .dpomdp model (with --spec and --steps)")
          ->check(readable_file());
  run_scenario->excludes(run_model);
  run_cmd->add_option("--spec", run.spec, "the model's safety spec (YAML)")
      ->needs(run_model)
      ->check(readable_file());
  add_number_option(*run_cmd, "--steps", run.steps,
                    "the mission's length (a flat model has no terminal states)", std::size_t{1},
                    std::size_t{100000000})
      ->needs(run_model);
  add_number_option(*run_cmd, "--seed", run.seed, "world and noise seed (default 1)");
  run_cmd->add_option("--dds", run.dds, deployments_help())
      ->check(CLI::IsMember(services::deployment_names()));
  add_number_option(*run_cmd, "--replicas", run.replicas,
                    "belief replicas (default 2: one owner, one hot standby)", 1u, 16u);
  add_number_option(*run_cmd, "--domain", run.domain, "DDS domain id (default 0)", 0u, 232u);
  run_cmd
      ->add_option("--out", run.out_dir,
                   "folder for logs, decisions.jsonl, mission.svg (default beliefguard-run)")
      ->check(writable_dir());
  run_cmd->add_flag("--json", run.json,
                    "a final JSON line with the outcome and every process's exit");
  run_cmd
      ->add_option_function<std::string>(
          "--world", [options](const std::string& w) { options->world_external = w == "external"; },
          "sim (default): the simulated world; external: the robots keep the truth and sense, the "
          "world process keeps the step clock only (a --model mission, idl/beliefguard/AGENT.md)")
      ->check(CLI::IsMember({"sim", "external"}));
  run_cmd->add_flag(
      "--external-agents", run.external_agents,
      "start no agent process: other nodes play the agents (idl/beliefguard/AGENT.md)");
  run_cmd
      ->add_option_function<std::string>(
          "--planner",
          [options](const std::string& p) { options->external_planner = p == "external"; },
          "nominal (default): the nominal planner proposes; external: it stays silent and a node "
          "of "
          "yours publishes the proposals (README, ROS 2)")
      ->check(CLI::IsMember({"nominal", "external"}));
  run_cmd
      ->add_option("--algorithm", run.algorithm,
                   "filter | greedy | per-agent (default: the spec's; a scenario: filter)")
      ->check(CLI::IsMember({"filter", "greedy", "per-agent"}));
  add_search_option(*run_cmd, run.search);
  add_answer_in_option(*run_cmd, run.answer_in);
  add_number_option(*run_cmd, "--step-timeout-ms", run.step_timeout_ms,
                    "deadline of a step's inputs (default 5000)", 1u, 3600000u);
  auto start_timeout = std::make_shared<std::uint32_t>(30000);
  CLI::Option* start_timeout_opt = add_number_option(
      *run_cmd, "--start-timeout-ms", *start_timeout,
      "the world's deadline for every process to come up (default 30000, 120000 with --secure)", 1u,
      3600000u);
  add_number_option(*run_cmd, "--timeout", run.timeout_s,
                    "seconds before everything is stopped (default 600)", 1u, 86400u);
  run_cmd
      ->add_option("--qos-dir", run.qos_dir,
                   "folder of fastdds.xml and cyclonedds.xml (default deploy/qos)")
      ->check(CLI::ExistingDirectory);
  run_cmd->add_option("--fault", run.faults,
                      "inject a fault, in order: kill|restart|start:PROCESS@step=N|@after=MS (e.g. "
                      "kill:belief-0@step=20); "
                      "repeatable");
  run_cmd
      ->add_option("--placement", run.placement,
                   "file of PROCESS NAMESPACE lines: each process in its host's network "
                   "namespace (deploy/netns)")
      ->check(readable_file());
  run_cmd
      ->add_option("--peers", run.peers,
                   "unicast discovery on these hosts' IPv4 addresses, A,B,… (no multicast)")
      ->check(CLI::Validator(
          [](std::string& list) {
            std::stringstream s(list);
            for (std::string peer; std::getline(s, peer, ',');) {
              in_addr a{};
              if (inet_pton(AF_INET, peer.c_str(), &a) != 1)
                return "'" + peer + "' is not an IPv4 address (expected e.g. 10.77.0.10)";
            }
            return std::string();
          },
          "A,B,…"));
  add_secure_option(*run_cmd, run);
  return {run_cmd, [options, start_timeout, start_timeout_opt] {
            if (*start_timeout_opt) options->start_timeout_ms = *start_timeout;
            return run_run(*options, std::cout, std::cerr);
          }};
}

Subcommand add_check_log(CLI::App& app) {
  auto options = std::make_shared<CheckLogOptions>();
  CheckLogOptions& check_log = *options;
  CLI::App* check_log_cmd =
      app.add_subcommand("check-log",
                         "Audit a mission's decision log: every step decided once, every command "
                         "checked (or a fallback with its "
                         "reason), replicas agreeing, and every joint action the robots executed "
                         "among the checked ones");
  check_log_cmd
      ->add_option("PATH", check_log.path, "decisions.jsonl, or a `beliefguard run --out` folder")
      ->required();
  check_log_cmd
      ->add_option("--executed", check_log.executed,
                   "the world's executed log (default: executed.txt beside the decision log)")
      ->check(readable_file());
  check_log_cmd->add_flag("--json", check_log.json,
                          "one JSON object with the figures and every problem");
  return {check_log_cmd, [options] { return run_check_log(*options, std::cout, std::cerr); }};
}

Subcommand add_watch(CLI::App& app) {
  auto options = std::make_shared<WatchOptions>();
  WatchOptions& watch = *options;
  CLI::App* watch_cmd = app.add_subcommand("watch",
                                           "Follow the belief replicas' digests on the status "
                                           "topic (a read-only DDS participant) and report any "
                                           "step where replicas diverge");
  watch_cmd->add_option("--dds", watch.dds, services::one_of(services::vendor_names()))
      ->check(CLI::IsMember(services::vendor_names()));
  add_number_option(*watch_cmd, "--domain", watch.domain, "DDS domain id (default 0)", 0u, 232u);
  watch_cmd->add_option("--qos", watch.qos, "QoS file (default deploy/qos/<vendor>.xml)")
      ->check(readable_file());
  watch_cmd->add_flag("--loopback", watch.loopback,
                      "pin discovery and data to 127.0.0.1 (as `beliefguard run` does)");
  add_number_option(*watch_cmd, "--seconds", watch.seconds,
                    "watch at most this long (it stops 2 s after the mission's end either way)", 1u,
                    86400u);
  watch_cmd->add_flag("--json", watch.json, "JSON lines: each divergence, then a summary");
  watch_cmd
      ->add_option("--secure", watch.secure,
                   "listen to a secure mission as its `watch` identity (the keyring folder)")
      ->check(CLI::ExistingDirectory);
  services::add_namespace_option(*watch_cmd, watch.ros_namespace);
  return {watch_cmd, [options] { return run_watch(*options, std::cout, std::cerr); }};
}

Subcommand add_soak(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  RunOptions& soak = *options;
  auto minutes = std::make_shared<std::uint32_t>(10);
  soak.soak = true;
  // With the soak scenario, seed 4: the filter holds the robots back for the whole step limit.
  soak.seed = 4;
  soak.random_faults = 12;
  soak.out_dir = "beliefguard-soak";
  CLI::App* soak_cmd = app.add_subcommand("soak",
                                          "A long distributed mission (default 10 000 steps or 10 "
                                          "minutes, whichever first) with random kill -9 / "
                                          "restart faults drawn from a seed; reports steps, faults "
                                          "survived, commands without a check, memory");
  soak_cmd
      ->add_option("--scenario", soak.scenario,
                   "scenario file (default deploy/scenarios/soak-12x12.yaml)")
      ->check(readable_file());
  add_number_option(*soak_cmd, "--seed", soak.seed, "world and noise seed (default 4)");
  add_number_option(*soak_cmd, "--fault-seed", soak.fault_seed,
                    "seed of the fault plan (default 1)");
  add_number_option(*soak_cmd, "--faults", soak.random_faults, "kill/restart pairs (default 12)",
                    0u, 1000u);
  add_number_option(*soak_cmd, "--minutes", *minutes, "time bound (default 10)", 1u, 1440u);
  soak_cmd->add_option("--dds", soak.dds, deployments_help())
      ->check(CLI::IsMember(services::deployment_names()));
  add_number_option(*soak_cmd, "--replicas", soak.replicas, "belief replicas (default 2)", 1u, 16u);
  add_number_option(*soak_cmd, "--domain", soak.domain, "DDS domain id (default 0)", 0u, 232u);
  soak_cmd
      ->add_option("--out", soak.out_dir,
                   "folder for logs and decisions.jsonl (default beliefguard-soak)")
      ->check(writable_dir());
  add_number_option(*soak_cmd, "--step-timeout-ms", soak.step_timeout_ms,
                    "deadline of a step's inputs (default 5000)", 1u, 3600000u);
  soak_cmd->add_option("--fault", soak.faults,
                       "an extra fault before the random ones (as for run); repeatable");
  soak_cmd->add_flag("--json", soak.json,
                     "a final JSON line (as run's, with memory and fault figures)");
  add_secure_option(*soak_cmd, soak);
  return {soak_cmd, [options, minutes] {
            options->stop_after_s = *minutes * 60;
            options->timeout_s = options->stop_after_s + 120;
            return run_run(*options, std::cout, std::cerr);
          }};
}

}  // namespace

// Only the option set-up can throw past run_process, and only on a programming error.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app{
      "beliefguard: safe joint actions for multi-robot POMDPs via discrete-time barrier functions"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("beliefguard 0.1.0"));
  const std::vector<Subcommand> commands = {
      add_check_model(app), add_filter(app), add_shield(app),    add_evaluate(app),
      add_simulate(app),    add_run(app),    add_check_log(app), add_watch(app),
      add_soak(app),        add_keys(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    (void)app.exit(e);
    return kExitBadInput;
  }

  try {
    for (const Subcommand& c : commands)
      if (*c.app) return c.run();
  } catch (const std::exception& e) {
    std::cerr << "beliefguard: internal error: " << e.what() << '\n';
    return kExitFailure;
  }
  return kExitFailure;
}
