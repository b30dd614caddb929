// Scenario files (YAML) of the grid case study: the map as ASCII art, robots and their sensors,
// noise, priors, reward weights, the safety threshold, α, lookahead, step limit and fallback.
#pragma once

#include <string>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/sim/mission.hpp"

namespace beliefguard {

struct GridScenario {
  std::string name;
  grid::GridParams params;
  sim::MissionSettings mission;
};

/// Throws InputError `FILE:LINE:COL: error: …` naming the key for every bad value.
GridScenario parse_scenario(const std::string& text, const std::string& file);
GridScenario load_scenario(const std::string& path);

}  // namespace beliefguard
