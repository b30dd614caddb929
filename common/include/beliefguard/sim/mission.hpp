// The closed loop of one mission in one process: true world → sensor readings → observations →
// joint belief → decision → true motion. Pure: the caller gets every step's record and the outcome.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard::sim {

enum class Policy { kNominal, kFilter, kSynthesize };
const char* to_string(Policy p);  // "nominal" | "filter" | "synthesize"
std::optional<Policy> policy_from_string(std::string_view text);

struct MissionSettings {
  double alpha0 = 0.3;
  Lookahead lookahead = Lookahead::kPredicted;
  std::size_t step_limit = 200;
  std::optional<std::size_t> fallback;  // joint action commanded when infeasible
};

enum class Outcome { kSuccess, kFailure, kTimeout };
const char* to_string(Outcome o);  // "success" | "failure" | "timeout"

struct StepRecord {
  std::size_t step = 0;
  std::vector<grid::Cell> positions;  // true positions before the action
  std::size_t proposed = 0;           // the nominal planner's joint action
  std::size_t taken = 0;              // what was executed
  bool intervened = false;            // taken != proposed
  bool feasible = true;
  bool constraint_violation = false;  // taken not admissible although an admissible action existed
  std::vector<double> h;              // h_k(b_t) per carrier before the decision (posterior belief)
};

struct MissionResult {
  Outcome outcome = Outcome::kTimeout;
  std::size_t steps = 0;
  std::size_t interventions = 0;
  std::size_t constraint_violations = 0;
  std::size_t belief_safety_violations = 0;  // posterior h_k(b_t) < 0 after h_k(b_0) ≥ 0
  std::size_t infeasible_steps = 0;
  double min_h = 0.0;                        // over carriers and steps, posterior beliefs
  std::vector<StepRecord> steps_taken;
  std::vector<std::vector<grid::Cell>> trajectory;  // true positions, steps+1 entries
  grid::GridWorld world;
  grid::GridBelief final_belief;
  std::vector<double> h_trace;               // min_k h_k(b_t), t = 0..steps
};

/// Runs one mission with `policy`; the world and all randomness come from `seed`, so the same seed
/// gives the same world and the same noise for every policy.
MissionResult run_mission(const grid::GridModel& model,
                          const MissionSettings& settings,
                          Policy policy,
                          std::uint64_t seed);

}  // namespace beliefguard::sim
