#include "evaluate_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/model/diagnostic.hpp"
#include "beliefguard/sim/evaluation.hpp"
#include "commands.hpp"
#include "json_out.hpp"

namespace beliefguard::cli {
namespace {

std::string cell(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string rate(double r, const sim::Interval& ci) {
  return cell(100.0 * r, 1) + "% [" + cell(100.0 * ci.low, 1) + "," + cell(100.0 * ci.high, 1) +
         "]";
}

void print_table(std::ostream& out, const std::vector<sim::PolicySummary>& summaries) {
  out << std::left << std::setw(11) << "policy" << std::setw(7) << "worlds" << std::setw(20)
      << "success [95% CI]" << std::setw(20) << "failure [95% CI]" << std::setw(20)
      << "timeout [95% CI]" << std::setw(8) << "steps" << std::setw(8) << "interv." << std::setw(10)
      << "min h" << std::setw(11) << "constraint" << std::setw(14) << "belief-safety"
      << std::setw(16) << "(feasible runs)"
      << "infeasible\n";
  for (const sim::PolicySummary& p : summaries) {
    out << std::left << std::setw(11) << sim::to_string(p.policy) << std::setw(7) << p.worlds
        << std::setw(20) << rate(p.success_rate(), p.success_ci) << std::setw(20)
        << rate(p.failure_rate(), p.failure_ci) << std::setw(20)
        << rate(p.timeout_rate(), p.timeout_ci) << std::setw(8) << cell(p.mean_steps_to_success, 1)
        << std::setw(8) << cell(p.interventions_per_mission, 2) << std::setw(10) << cell(p.min_h, 4)
        << std::setw(11) << p.constraint_violations << std::setw(14) << p.belief_safety_violations
        << std::setw(16) << p.belief_safety_violations_when_feasible << p.infeasible_steps << '\n';
  }
  out << "(steps = mean steps to success; interv. = interventions per mission; constraint / "
         "belief-safety "
         "violations and infeasible steps are totals over all worlds; '(feasible runs)' counts "
         "belief-safety "
         "violations only in missions where every step had an admissible action, Theorem 1's "
         "premise)\n";
}

std::string json_line(const sim::PolicySummary& p) {
  return services::json_line(
      {{"policy", sim::to_string(p.policy)},
       {"worlds", p.worlds},
       {"success_rate", p.success_rate()},
       {"failure_rate", p.failure_rate()},
       {"timeout_rate", p.timeout_rate()},
       {"constraint_violations", p.constraint_violations},
       {"belief_safety_violations", p.belief_safety_violations},
       {"infeasible_steps", p.infeasible_steps},
       {"mean_steps_to_success", p.mean_steps_to_success},
       {"interventions_per_mission", p.interventions_per_mission},
       {"min_h", p.min_h},
       {"lookahead", to_string(p.lookahead)},
       {"success_ci", {p.success_ci.low, p.success_ci.high}},
       {"failure_ci", {p.failure_ci.low, p.failure_ci.high}},
       {"timeout_ci", {p.timeout_ci.low, p.timeout_ci.high}},
       {"belief_safety_violations_when_feasible", p.belief_safety_violations_when_feasible}});
}

}  // namespace

int run_evaluate(const EvaluateOptions& options, std::ostream& out, std::ostream& err) {
  GridScenario scenario;
  try {
    scenario = load_scenario(options.scenario);
  } catch (const InputError& e) {
    err << e.what() << '\n';
    return kExitBadInput;
  }
  sim::EvaluationOptions eval;
  eval.worlds = options.worlds;
  eval.seed = options.seed;
  eval.jobs = options.jobs;
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  if (eval.jobs > kJobsPerCore * cores) {
    eval.jobs = kJobsPerCore * cores;
    err << "evaluate: --jobs " << options.jobs << " capped at " << eval.jobs << " (" << kJobsPerCore
        << " per core, " << cores << (cores == 1 ? " core" : " cores")
        << "): more threads only add memory, the results do not depend on it\n";
  }
  eval.settings = scenario.mission;
  if (options.lookahead) {
    const std::optional<Lookahead> l = lookahead_from_string(*options.lookahead);
    if (!l) {
      err << "--lookahead: error: unknown lookahead '" << *options.lookahead
          << "' (predicted | worst_case | paper)\n";
      return kExitBadInput;
    }
    eval.settings.lookahead = *l;
  }
  if (options.policies) {
    eval.policies.clear();
    std::stringstream list(*options.policies);
    for (std::string name; std::getline(list, name, ',');) {
      const std::optional<sim::Policy> p = sim::policy_from_string(name);
      if (!p) {
        err << "--policies: error: unknown policy '" << name
            << "' (nominal | filter | synthesize)\n";
        return kExitBadInput;
      }
      eval.policies.push_back(*p);
    }
    if (eval.policies.empty()) {
      err << "--policies: error: no policy given\n";
      return kExitBadInput;
    }
  }
  const bool bar = options.progress && ::isatty(STDERR_FILENO) != 0;
  if (bar) {
    eval.progress = [&err](std::size_t done, std::size_t total) {
      const std::size_t width = 40, filled = width * done / total;
      err << "\r[" << std::string(filled, '#') << std::string(width - filled, ' ') << "] " << done
          << "/" << total << std::flush;
      if (done == total) err << '\n';
    };
  }
  std::vector<sim::PolicySummary> summaries;
  try {
    const grid::GridModel model(scenario.params);
    eval.settings.search = search_from_string(options.search).value_or(Search::kFactored);
    sim::check_search(model, eval.settings.search);
    summaries = sim::evaluate(model, eval);
  } catch (const std::invalid_argument& e) {
    err << options.scenario << ": error: " << e.what() << '\n';
    return kExitBadInput;
  }

  if (options.json) {
    for (const sim::PolicySummary& p : summaries) out << json_line(p) << '\n';
  } else {
    out << "scenario " << scenario.name << " (" << options.scenario << "), " << options.worlds
        << " worlds per policy, seed " << options.seed << ", lookahead "
        << to_string(eval.settings.lookahead) << ", alpha " << eval.settings.alpha0 << "\n\n";
    print_table(out, summaries);
  }
  if (options.out_dir) {
    std::error_code ec;
    std::filesystem::create_directories(*options.out_dir, ec);
    const std::string title = "beliefguard evaluate: " + scenario.name + ", " +
                              std::to_string(options.worlds) + " worlds, seed " +
                              std::to_string(options.seed) + ", lookahead " +
                              to_string(eval.settings.lookahead);
    const std::filesystem::path dir(*options.out_dir);
    std::ofstream md(dir / "evaluation.md"), svg(dir / "h_distribution.svg");
    md << sim::evaluation_markdown(summaries, title);
    svg << sim::evaluation_svg(summaries, title);
    md.close();
    svg.close();
    if (ec || !md || !svg) {
      err << *options.out_dir << ": error: cannot write the report ("
          << (ec ? ec.message() : "write failed") << ")\n";
      return kExitFailure;
    }
    if (!options.json)
      out << "\nwrote " << (dir / "evaluation.md").string() << " and "
          << (dir / "h_distribution.svg").string() << '\n';
  }
  return kExitOk;
}

}  // namespace beliefguard::cli
