// `beliefguard simulate`: loads a scenario, runs one mission with the chosen policy and prints it,
// as JSON lines (the contract other tools read) or as a summary for people.
#include "simulate_command.hpp"

#include <fstream>
#include <iomanip>
#include <ostream>
#include <stdexcept>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/model/diagnostic.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/sim/mission_svg.hpp"
#include "commands.hpp"
#include "json_out.hpp"

namespace beliefguard::cli {
namespace {

// "east,stay,north": one move per robot, the scenario's fallback syntax.
std::string joint_name(const grid::GridModel& model, std::size_t joint) {
  std::string out;
  for (std::size_t i = 0; i < model.num_robots(); ++i) {
    if (i > 0) out += ',';
    out += grid::to_string(model.move_of(joint, i));
  }
  return out;
}

std::string step_line(const grid::GridModel& model, const sim::StepRecord& s) {
  const grid::GridParams& params = model.params();
  // Map frame: x the column, y the row from the top (north) as the art is drawn.
  ordered_json positions = ordered_json::object();
  for (std::size_t i = 0; i < model.num_robots(); ++i)
    positions[params.robots[i].name] = {model.map().x(s.positions[i]),
                                        model.map().y(s.positions[i])};
  ordered_json h = ordered_json::object();
  const std::vector<std::size_t> carriers = params.carriers();
  for (std::size_t k = 0; k < carriers.size() && k < s.h.size(); ++k)
    h[params.robots[carriers[k]].name] = s.h[k];
  return services::json_line({{"step", s.step},
                              {"positions", positions},
                              {"proposed", joint_name(model, s.proposed)},
                              {"taken", joint_name(model, s.taken)},
                              {"proposed_index", s.proposed},
                              {"taken_index", s.taken},
                              {"h", h},
                              {"intervened", s.intervened},
                              {"proposed_admissible", s.proposed_admissible},
                              {"feasible", s.feasible},
                              {"constraint_violation", s.constraint_violation}});
}

std::string final_line(const sim::MissionResult& r) {
  return services::json_line({{"outcome", sim::to_string(r.outcome)},
                              {"steps", r.steps},
                              {"interventions", r.interventions},
                              {"constraint_violations", r.constraint_violations},
                              {"belief_safety_violations", r.belief_safety_violations},
                              {"infeasible_steps", r.infeasible_steps}});
}

std::string cell_text(const grid::GridMap& map, grid::Cell c) {
  return "(" + std::to_string(map.x(c)) + ", " + std::to_string(map.y(c)) + ")";
}

void print_summary(std::ostream& out,
                   const GridScenario& scenario,
                   const std::string& file,
                   const grid::GridModel& model,
                   const sim::MissionSettings& settings,
                   sim::Policy policy,
                   std::uint64_t seed,
                   const sim::MissionResult& r) {
  const grid::GridMap& map = model.map();
  out << "scenario " << scenario.name << " (" << file << "), " << map.width() << "x" << map.height()
      << ", " << model.num_robots() << " robots\n"
      << "policy " << sim::to_string(policy) << ", seed " << seed << ", lookahead "
      << to_string(settings.lookahead) << ", alpha " << settings.alpha0 << ", step limit "
      << settings.step_limit << "\n\n";
  out << "outcome:                  " << sim::to_string(r.outcome) << " after " << r.steps
      << " steps\n"
      << "sample at:                " << cell_text(map, r.world.sample) << "\n";
  for (std::size_t k : model.params().carriers())
    out << "final cell of " << std::left << std::setw(12) << model.params().robots[k].name
        << std::right << cell_text(map, r.trajectory.back()[k])
        << (r.world.habitable[r.trajectory.back()[k]] ? "" : " (uninhabitable)") << "\n";
  out << "interventions:            " << r.interventions << "\n"
      << "constraint violations:    " << r.constraint_violations << "\n"
      << "belief-safety violations: " << r.belief_safety_violations << "\n"
      << "infeasible steps:         " << r.infeasible_steps << "\n"
      << "min h(b_t):               " << std::fixed << std::setprecision(4) << r.min_h
      << std::defaultfloat << std::setprecision(6) << "\n";
  std::size_t shown = 0;
  constexpr std::size_t kShown = 20;
  for (const sim::StepRecord& s : r.steps_taken) {
    if (!s.intervened && s.feasible && !s.constraint_violation) continue;
    if (shown == 0) out << "\nstep  h(b_t)     proposed -> taken\n";
    if (++shown > kShown) continue;
    out << std::setw(4) << s.step << "  " << std::fixed << std::setprecision(4) << std::setw(8)
        << s.h_min << std::defaultfloat << std::setprecision(6) << "   "
        << joint_name(model, s.proposed) << " -> " << joint_name(model, s.taken)
        << (s.feasible ? "" : "  (infeasible: fallback)")
        << (s.constraint_violation ? "  (violates the barrier condition)" : "") << "\n";
  }
  if (shown > kShown) out << "... and " << shown - kShown << " more (--json has every step)\n";
}

}  // namespace

int run_simulate(const SimulateOptions& options, std::ostream& out, std::ostream& err) {
  const std::optional<sim::Policy> policy = sim::policy_from_string(options.policy);
  if (!policy) {
    err << "--policy: error: unknown policy '" << options.policy
        << "' (nominal | filter | synthesize)\n";
    return kExitBadInput;
  }
  GridScenario scenario;
  try {
    scenario = load_scenario(options.scenario);
  } catch (const InputError& e) {
    err << e.what() << '\n';
    return kExitBadInput;
  }
  sim::MissionSettings settings = scenario.mission;
  if (options.lookahead) {
    const std::optional<Lookahead> l = lookahead_from_string(*options.lookahead);
    if (!l) {
      err << "--lookahead: error: unknown lookahead '" << *options.lookahead
          << "' (predicted | worst_case | paper)\n";
      return kExitBadInput;
    }
    settings.lookahead = *l;
  }
  if (options.step_limit) {
    if (*options.step_limit == 0) {
      err << "--step-limit: error: must be at least 1\n";
      return kExitBadInput;
    }
    settings.step_limit = *options.step_limit;
  }

  settings.search = search_from_string(options.search).value_or(Search::kFactored);
  std::optional<grid::GridModel> model;
  try {
    model.emplace(scenario.params);
    sim::check_search(*model, settings.search);
  } catch (const std::invalid_argument& e) {
    err << options.scenario << ": error: " << e.what() << '\n';
    return kExitBadInput;
  }
  const sim::MissionResult result = sim::run_mission(*model, settings, *policy, options.seed);

  if (options.svg) {
    sim::MissionSvgOptions picture;
    picture.title = sim::mission_title(scenario.name, *policy, options.seed, settings.lookahead);
    std::ofstream file(*options.svg, std::ios::binary);
    file << sim::mission_svg(*model, result, picture);
    file.close();
    if (!file) {
      err << *options.svg << ": error: cannot write the SVG\n";
      return kExitBadInput;
    }
  }

  if (options.json) {
    for (const sim::StepRecord& s : result.steps_taken) out << step_line(*model, s) << '\n';
    out << final_line(result) << '\n';
  } else {
    print_summary(out, scenario, options.scenario, *model, settings, *policy, options.seed, result);
    if (options.svg) out << "\npicture: " << *options.svg << "\n";
  }
  return kExitOk;
}

}  // namespace beliefguard::cli
