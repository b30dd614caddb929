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
#include "beliefguard/grid/nominal_planner.hpp"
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
  grid::NominalPlannerOptions planner;  // the proposal every policy starts from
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
  double h_min = 0.0;                 // min_k h_k(b_t)
  bool proposed_admissible = false;   // the nominal proposal passes the barrier condition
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
/// gives the same world for every policy (motion and sensing draw from their own streams).
///
/// Step t: the posterior b_t (b_0 = the initial belief updated with the first observation, taken
/// at the start cells with every robot staying) → the nominal proposal → the decision: `nominal`
/// executes the proposal, `filter` is Algorithm 3 on it, `synthesize` Algorithm 1 (Algorithm 2
/// with several carriers; the filter then admits what Algorithm 2 admits) → true motion → sensing
/// → b_{t+1}. Every policy's step is judged by the same oracle, so the nominal's violations count.
/// The `paper` lookahead uses `predicted` at t = 0 (no decision has produced an observation yet).
/// The mission ends with failure as soon as a carrier stands on an uninhabitable cell, with
/// success when a carrier stands on the sample, with timeout after settings.step_limit steps.
/// A belief-safety violation is a step t ≥ 1 at which some carrier with h_k(b_0) ≥ 0 has
/// h_k(b_t) < −1e-12 (the tolerance absorbs rounding at h = 0).
/// Throws std::invalid_argument for bad settings (α0, fallback out of range) and
/// std::runtime_error if the model finds a true observation impossible (a model bug).
MissionResult run_mission(const grid::GridModel& model,
                          const MissionSettings& settings,
                          Policy policy,
                          std::uint64_t seed);

}  // namespace beliefguard::sim
