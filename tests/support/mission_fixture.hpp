// A grid scenario as the services hold it (sim::GridMissionModel), for tests that build the
// services in one process; and the helpers their assertions share.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/grid_mission_model.hpp"
#include "beliefguard/transport/messages.hpp"

namespace beliefguard::testing {

/// The scenario's mission with `algorithm`; its identity is a digest of the scenario's name (the
/// in-memory endpoints of these tests filter no mission).
inline std::unique_ptr<sim::GridMissionModel> grid_mission(
    const GridScenario& sc, Algorithm algorithm = Algorithm::kFilter) {
  return std::make_unique<sim::GridMissionModel>(sc.params, sc.mission, algorithm,
                                                 sim::mission_identity({sc.name}));
}

/// A file of the repository (unquoted).
inline std::string repo_path(const std::string& relative) {
  return (std::filesystem::path(BELIEFGUARD_TEST_DATA_DIR).parent_path().parent_path() / relative)
      .string();
}

/// The arbiter's command of a step in which every agent takes its first action (joint action 0; the
/// grid: every robot stays).
inline transport::CommandMsg stay_command(std::uint32_t step) {
  transport::CommandMsg c;
  c.step = step;
  c.proposed = 0;
  c.h = 0.1;
  c.margin = 0.1;
  c.reason = "ok";
  return c;
}

/// The world's clock opening step `t` of `mission`.
inline transport::ClockMsg clock_step(std::uint64_t mission, std::uint32_t t) {
  transport::ClockMsg c;
  c.mission = mission;
  c.event = transport::ClockEvent::kStep;
  c.step = t;
  return c;
}

/// The world's clock ending `mission` after `steps` steps.
inline transport::ClockMsg clock_end(std::uint64_t mission,
                                     std::uint32_t steps,
                                     transport::ClockOutcome outcome) {
  transport::ClockMsg c;
  c.mission = mission;
  c.event = transport::ClockEvent::kEnd;
  c.step = steps;
  c.outcome = outcome;
  return c;
}

/// A grid belief's wire values.
inline std::vector<double> values_of(const grid::GridBelief& b) {
  return sim::GridMissionModel::wrap(b)->values();
}

}  // namespace beliefguard::testing
