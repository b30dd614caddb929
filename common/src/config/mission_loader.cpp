// One loader for a mission's files, and the identity every process announces.
#include "beliefguard/config/mission_loader.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "beliefguard/config/safety_spec.hpp"
#include "beliefguard/config/scenario.hpp"
#include "beliefguard/io/model_loader.hpp"
#include "beliefguard/sim/flat_mission_model.hpp"
#include "beliefguard/sim/grid_mission_model.hpp"

namespace beliefguard {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(path, {}, "cannot read the file");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::unique_ptr<sim::MissionModel> load_grid(const MissionFiles& files) {
  GridScenario scenario = load_scenario(files.scenario);
  if (files.lookahead) scenario.mission.lookahead = *files.lookahead;
  if (files.search) scenario.mission.search = *files.search;
  const std::uint64_t identity = sim::mission_identity({read_file(files.scenario)});
  try {
    return std::make_unique<sim::GridMissionModel>(std::move(scenario.params), scenario.mission,
                                                   files.algorithm.value_or(Algorithm::kFilter),
                                                   identity);
  } catch (const std::invalid_argument& e) {
    throw_input_error(files.scenario, {}, e.what());
  }
}

std::unique_ptr<sim::MissionModel> load_flat(const MissionFiles& files,
                                             std::vector<Diagnostic>* warnings) {
  if (files.spec.empty())
    throw_input_error(files.model, {}, "a model needs its safety spec (--spec FILE)");
  if (!files.steps || *files.steps == 0)
    throw_input_error(
        files.model, {},
        "a flat model has no terminal states: give the mission's length (--steps N ≥ 1)");
  LoadedModel loaded = load_model(files.model);
  if (warnings) warnings->insert(warnings->end(), loaded.warnings.begin(), loaded.warnings.end());
  if (loaded.model.num_states() > kMaxFlatStates)
    throw_input_error(files.model, {},
                      std::to_string(loaded.model.num_states()) +
                          " states: a replica's belief sample holds at most " +
                          std::to_string(kMaxFlatStates));
  const SafetySpec spec = load_safety_spec(files.spec, loaded.model);
  sim::FlatDecisionSettings settings;
  settings.algorithm = files.algorithm.value_or(spec.algorithm);
  settings.lookahead = files.lookahead.value_or(spec.lookahead);
  settings.alpha0 = spec.alpha0;
  settings.fallback = spec.fallback;
  settings.constraints = constraints_for(spec, settings.algorithm, files.spec);
  const std::uint64_t identity =
      sim::mission_identity({read_file(files.model), read_file(files.spec)});
  try {
    return std::make_unique<sim::FlatMissionModel>(std::move(loaded.model), std::move(settings),
                                                   *files.steps, identity);
  } catch (const std::invalid_argument& e) {
    throw_input_error(files.spec, {}, e.what());
  }
}

}  // namespace

std::unique_ptr<sim::MissionModel> load_mission(const MissionFiles& files,
                                                std::vector<Diagnostic>* warnings) {
  if (!files.scenario.empty() && !files.model.empty())
    throw_input_error(files.model, {}, "give either a scenario or a model, not both");
  if (!files.scenario.empty()) return load_grid(files);
  if (files.model.empty())
    throw_input_error("", {}, "no mission: give a scenario (--scenario) or a model (--model)");
  return load_flat(files, warnings);
}

}  // namespace beliefguard
