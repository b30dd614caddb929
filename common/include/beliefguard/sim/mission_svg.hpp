// The picture of one mission (the paper's figures 3–4) as SVG text: the map shaded by the final
// P(uninhabitable), the true sample, the carriers' trajectories and, at every intervention, the
// nominal move (blue) and the executed one (orange); beside it h(b_t) against the 0 line.
#pragma once

#include <string>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/sim/mission.hpp"

namespace beliefguard::sim {

struct MissionSvgOptions {
  int cell_pixels = 36;  // side of one grid cell
  std::string title;     // drawn above the map (e.g. "subt-12x12 · filter · seed 7")
};

/// A standalone SVG document (UTF-8). `result` must come from run_mission on `model`.
std::string mission_svg(const grid::GridModel& model,
                        const MissionResult& result,
                        const MissionSvgOptions& options = {});

}  // namespace beliefguard::sim
