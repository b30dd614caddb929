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
#include "beliefguard/sim/belief_safety_audit.hpp"
#include "beliefguard/sim/grid_step.hpp"
#include "beliefguard/sim/grid_truth.hpp"
#include "beliefguard/sim/outcome.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard::sim {

enum class Policy { kNominal, kFilter, kSynthesize };
const char* to_string(Policy p);  // "nominal" | "filter" | "synthesize"
std::optional<Policy> policy_from_string(std::string_view text);

/// The algorithm a policy decides (or, for the nominal, is judged) with: filter is Algorithm 3;
/// nominal and synthesize are Algorithm 1 with one carrier, Algorithm 2 with several.
Algorithm algorithm_for(Policy policy, std::size_t num_carriers);
/// The policy whose missions an arbiter running `algorithm` lives (greedy and per-agent:
/// synthesize).
Policy policy_for(Algorithm algorithm);

struct MissionSettings {
  double alpha0 = 0.3;
  Lookahead lookahead = Lookahead::kPredicted;
  std::size_t step_limit = 200;
  std::optional<std::size_t> fallback;  // joint action commanded when infeasible
  grid::NominalPlannerOptions planner;  // the proposal every policy starts from
  Search search = Search::kFactored;    // how each decision is found (the same either way)
  // worst_case: exact up to this many robots judged jointly, a sound bound beyond (GridOracle)
  std::size_t worst_case_joint_robots = grid::kWorstCaseJointRobots;
};

/// The settings every grid decision of the mission is taken with.
GridDecisionSettings decision_settings(const MissionSettings& settings);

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
  double min_h = 0.0;  // over carriers and steps, posterior beliefs
  std::vector<StepRecord> steps_taken;
  std::vector<std::vector<grid::Cell>> trajectory;  // true positions, steps+1 entries
  grid::GridWorld world;
  grid::GridBelief final_belief;
  std::vector<double> h_trace;  // min_k h_k(b_t), t = 0..steps
};

/// One grid mission, step by step: the truth (GridTruth), b_t, the nominal proposal, the decision
/// and the audit. run_mission drives it with its policy; the log replay drives it with the commands
/// a distributed run logged, so both give the same MissionResult for the same mission.
///
/// Step t: the posterior b_t (b_0 = the initial belief updated with the first observation, taken
/// at the start cells with every robot staying) → the nominal proposal → the decision: `nominal`
/// executes the proposal, `filter` is Algorithm 3 on it, `synthesize` Algorithm 1 (Algorithm 2
/// with several carriers; the filter then admits what Algorithm 2 admits) → true motion → sensing
/// → b_{t+1}. Every policy's step is judged by the same oracle, so the nominal's violations count.
/// The `paper` lookahead uses `predicted` at t = 0 (no decision has produced an observation yet).
/// The mission ends with failure as soon as a carrier stands on an uninhabitable cell, with
/// success when a carrier stands on the sample, with timeout after settings.step_limit steps.
/// Belief safety is BeliefSafetyAudit's count over b_1, b_2, ….
class GridMission {
 public:
  /// Throws std::invalid_argument for bad settings (α0, fallback out of range) and
  /// std::runtime_error if the model finds the first true observation impossible (a model bug).
  GridMission(const grid::GridModel& model,
              const MissionSettings& settings,
              Policy policy,
              std::uint64_t seed);

  bool over() const {
    return outcome_.has_value() || result_.steps_taken.size() >= settings_.step_limit;
  }
  std::size_t step() const { return result_.steps_taken.size(); }
  const grid::GridBelief& belief() const { return belief_; }

  /// Decides the open step at b_t on `proposal` (nullopt: the nominal planner's): the record with
  /// the proposal, the policy's action and its judgement. Call once per step, then execute().
  /// Throws std::invalid_argument when the proposal is not a joint action.
  StepRecord decide(std::optional<std::size_t> proposal);
  /// Executes `taken` for the record decide() returned (the policy's action, or another one a
  /// distributed arbiter commanded instead, e.g. a fallback): true motion, sensing, b_{t+1}, audit.
  /// Throws std::runtime_error if the model finds the true observation impossible.
  void execute(StepRecord record, std::size_t taken);
  /// The mission so far, with its outcome (timeout while neither success nor failure happened).
  MissionResult finish() &&;

 private:
  const grid::GridModel& model_;
  MissionSettings settings_;
  Policy policy_;
  grid::NominalPlanner planner_;
  GridTruth truth_;
  grid::GridBelief belief_;
  std::optional<grid::PreviousGridStep> previous_;
  BeliefSafetyAudit audit_;
  std::vector<double> h_;
  std::optional<GridStepDecision> decision_;  // of the decided, not yet executed step
  std::optional<Outcome> outcome_;
  MissionResult result_;
};

/// Runs one mission with `policy`; the world and all randomness come from `seed`, so the same seed
/// gives the same world for every policy (motion and sensing draw from their own streams).
MissionResult run_mission(const grid::GridModel& model,
                          const MissionSettings& settings,
                          Policy policy,
                          std::uint64_t seed);

/// One step as a distributed run's decision log holds it.
struct LoggedStep {
  std::optional<std::size_t> proposed;  // nullopt: no proposal arrived (a fallback)
  std::size_t commanded = 0;
};

/// The mission a distributed run lived, from its seed and its logged steps (in step order): each
/// step is decided again on the logged proposal (the nominal planner's where none was logged) and
/// the logged command is executed, so a run that commanded what `policy` decides replays to exactly
/// run_mission's result. Throws std::invalid_argument for a joint action out of range.
MissionResult replay_mission(const grid::GridModel& model,
                             const MissionSettings& settings,
                             Policy policy,
                             std::uint64_t seed,
                             const std::vector<LoggedStep>& logged);

/// The picture's title for a mission: "<scenario> · <policy> · seed <s> · lookahead <l>".
std::string mission_title(const std::string& scenario,
                          Policy policy,
                          std::uint64_t seed,
                          Lookahead lookahead);

}  // namespace beliefguard::sim
