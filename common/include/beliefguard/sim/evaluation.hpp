// Monte Carlo evaluation of the case study: K seeded worlds, the same worlds for every policy,
// success/failure/timeout rates with 95% Wilson intervals, safety counters and the distribution of
// h(b_t) over time. Deterministic for a given seed whatever the number of worker threads.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/sim/mission.hpp"

namespace beliefguard::sim {

struct Interval {
  double low = 0.0;
  double high = 0.0;
};

/// Wilson score interval for k successes in n trials (95% for z = 1.96); [0, 1] when n = 0.
Interval wilson_interval(std::size_t k, std::size_t n, double z = 1.96);

/// The seed of world i of an evaluation seeded with `seed` (SplitMix64 of seed and i).
std::uint64_t world_seed(std::uint64_t seed, std::size_t i);

/// What one mission contributes (MissionResult without the per-step records).
struct MissionSummary {
  std::uint64_t seed = 0;
  Outcome outcome = Outcome::kTimeout;
  std::size_t steps = 0;
  std::size_t interventions = 0;
  std::size_t constraint_violations = 0;
  std::size_t belief_safety_violations = 0;
  std::size_t infeasible_steps = 0;
  double min_h = 0.0;
  std::vector<double> h_trace;  // min over carriers of h_k(b_t), t = 0..steps
};

struct PolicySummary {
  Policy policy = Policy::kNominal;
  Lookahead lookahead = Lookahead::kPredicted;
  std::size_t worlds = 0;
  std::size_t successes = 0, failures = 0, timeouts = 0;
  Interval success_ci, failure_ci, timeout_ci;
  double mean_steps_to_success = 0.0;  // NaN when no mission succeeded
  double interventions_per_mission = 0.0;
  double min_h = 0.0;                     // over every world and step
  std::size_t constraint_violations = 0;  // totals over all worlds
  std::size_t belief_safety_violations = 0;
  std::size_t infeasible_steps = 0;
  /// Belief-safety violations in missions where every step was feasible (Theorem 1's premise).
  std::size_t belief_safety_violations_when_feasible = 0;
  std::size_t feasible_missions = 0;  // missions with no infeasible step
  /// False once some step had more than PolicyAccumulator::kExactValues values: its 10/50/90%
  /// quantiles then come from a histogram (min and max stay exact).
  bool quantiles_exact = true;
  /// Per step t: min, 10%, 50%, 90% and max of h(b_t) over the missions still running at t.
  std::vector<std::array<double, 5>> h_quantiles;
  std::vector<std::size_t> running;  // missions still running at each t
  std::vector<double> unsafe_share;  // share of the running missions with h(b_t) < 0, per t

  double success_rate() const {
    return worlds ? static_cast<double>(successes) / static_cast<double>(worlds) : 0.0;
  }
  double failure_rate() const {
    return worlds ? static_cast<double>(failures) / static_cast<double>(worlds) : 0.0;
  }
  double timeout_rate() const {
    return worlds ? static_cast<double>(timeouts) / static_cast<double>(worlds) : 0.0;
  }
};

/// One policy's missions folded in world order into what PolicySummary reports, in memory that does
/// not grow with the number of missions: per step, up to kExactValues values of h(b_t) are kept
/// (exact quantiles, as a sort of all of them gives); past that the step's values go into a
/// histogram of kBins bins over [kLow, kHigh] (a grid h = δ − P(unsafe) lies within), quantiles
/// interpolated within a bin (error ≤ (kHigh − kLow) / kBins).
class PolicyAccumulator {
 public:
  static constexpr std::size_t kExactValues = 20000;
  static constexpr std::size_t kBins = 16384;
  static constexpr double kLow = -1.0, kHigh = 1.0;

  void add(const MissionSummary& m);
  PolicySummary summary(Policy policy, Lookahead lookahead) const;

 private:
  struct Step {
    std::size_t running = 0, unsafe = 0;
    double min = 0.0, max = 0.0;
    std::vector<double> values;         // while running ≤ kExactValues
    std::vector<std::uint32_t> counts;  // kBins, once past it
  };
  std::array<double, 5> quantiles(const Step& s) const;

  PolicySummary totals_ = with_no_mission();  // the counters; summary() derives the rest
  double steps_to_success_ = 0.0, interventions_ = 0.0;
  std::vector<Step> steps_;
  static PolicySummary with_no_mission() {
    PolicySummary p;
    p.min_h = std::numeric_limits<double>::infinity();
    return p;
  }
};

struct EvaluationOptions {
  std::size_t worlds = 100;
  std::uint64_t seed = 1;
  std::size_t jobs = 1;  // worker threads; results do not depend on it
  std::vector<Policy> policies{Policy::kNominal, Policy::kFilter, Policy::kSynthesize};
  MissionSettings settings;
  /// Called after each finished mission with (done, total), from worker threads, one call at a
  /// time.
  std::function<void(std::size_t, std::size_t)> progress;
};

/// Runs every (policy, world) mission and summarises per policy, in `options.policies` order. The
/// worlds run in chunks, each folded into its policy's PolicyAccumulator in world order: memory is
/// bounded whatever `worlds`, and the result does not depend on `jobs`. Throws
/// std::invalid_argument for worlds == 0 or jobs == 0.
std::vector<PolicySummary> evaluate(const grid::GridModel& model, const EvaluationOptions& options);

/// The table as Markdown (one row per policy).
std::string evaluation_markdown(const std::vector<PolicySummary>& summaries,
                                const std::string& title);
/// A plot of the h(b_t) distribution over time per policy (median line, 10–90% band, the 0 line;
/// the minimum faintly, clipped to the plot) above a panel with the share of running missions with
/// h(b_t) < 0.
std::string evaluation_svg(const std::vector<PolicySummary>& summaries, const std::string& title);

}  // namespace beliefguard::sim
