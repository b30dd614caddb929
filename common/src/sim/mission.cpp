// One closed-loop mission: the world simulator, the belief, the nominal planner and the decision
// rule in one loop. Every policy is judged by the same oracle so their violations are comparable.
#include "beliefguard/sim/mission.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "beliefguard/synthesis/all_constraints_oracle.hpp"
#include "beliefguard/grid/grid_oracle.hpp"

namespace beliefguard::sim {
namespace {

// Rounding at h = 0 must not count as leaving the safe set.
constexpr double kSafetyTolerance = 1e-12;

// Independent, reproducible streams from one seed (splitmix64 finaliser over seed and stream id).
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::vector<double> carrier_h(const grid::GridModel& model, const grid::GridBelief& b) {
  std::vector<double> out;
  for (std::size_t k : model.params().carriers()) out.push_back(model.h(b, k));
  return out;
}

double min_of(const std::vector<double>& v) {
  double m = std::numeric_limits<double>::infinity();
  for (double x : v) m = std::min(m, x);
  return m;
}

std::optional<Outcome> outcome_at(const grid::GridModel& model,
                                  const grid::GridWorld& world,
                                  const std::vector<grid::Cell>& positions) {
  const std::vector<std::size_t> carriers = model.params().carriers();
  // Failure first: a carrier lost in a hole is not redeemed by another reaching the sample.
  for (std::size_t k : carriers)
    if (!world.habitable[positions[k]]) return Outcome::kFailure;
  for (std::size_t k : carriers)
    if (positions[k] == world.sample) return Outcome::kSuccess;
  return std::nullopt;
}

}  // namespace

const char* to_string(Policy p) {
  switch (p) {
    case Policy::kNominal:
      return "nominal";
    case Policy::kFilter:
      return "filter";
    case Policy::kSynthesize:
      return "synthesize";
  }
  return "?";
}

std::optional<Policy> policy_from_string(std::string_view text) {
  for (Policy p : {Policy::kNominal, Policy::kFilter, Policy::kSynthesize})
    if (text == to_string(p)) return p;
  return std::nullopt;
}

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kSuccess:
      return "success";
    case Outcome::kFailure:
      return "failure";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "?";
}

MissionResult run_mission(const grid::GridModel& model,
                          const MissionSettings& settings,
                          Policy policy,
                          std::uint64_t seed) {
  (void)LinearClassK(settings.alpha0);  // throws std::invalid_argument outside (0, 1)
  const std::size_t num_actions = model.joint_actions().size();
  if (settings.fallback && *settings.fallback >= num_actions)
    throw std::invalid_argument("run_mission: fallback action " + std::to_string(*settings.fallback) +
                                " out of range (" + std::to_string(num_actions) + " joint actions)");
  const grid::NominalPlanner planner(model, settings.planner);
  const std::size_t num_carriers = model.params().carriers().size();
  const bool several = num_carriers > 1;

  MissionResult result;
  result.world = grid::generate_world(model.params(), seed);
  std::mt19937_64 motion_rng(derive_seed(seed, 1));
  std::mt19937_64 sensing_rng(derive_seed(seed, 2));

  std::vector<grid::Cell> positions;
  for (const grid::RobotSpec& r : model.params().robots) positions.push_back(r.start);
  result.trajectory.push_back(positions);

  // b_0: the first observation, taken where the robots start; `stay` predicts exactly.
  const std::size_t all_stay = 0;
  std::optional<grid::GridBelief> first =
      model.update(model.initial_belief(), all_stay, model.sense(positions, result.world, sensing_rng));
  if (!first) throw std::runtime_error("run_mission: the first true observation is impossible under the model");
  grid::GridBelief belief = std::move(*first);
  std::optional<grid::PreviousGridStep> previous;

  std::vector<double> h = carrier_h(model, belief);
  std::vector<bool> safe_at_start;
  for (double v : h) safe_at_start.push_back(v >= 0.0);
  result.min_h = min_of(h);
  result.h_trace.push_back(min_of(h));

  DecisionOptions options;
  options.alpha0 = settings.alpha0;
  options.fallback = settings.fallback;

  std::optional<Outcome> outcome = outcome_at(model, result.world, positions);
  for (std::size_t t = 0; !outcome && t < settings.step_limit; ++t) {
    StepRecord record;
    record.step = t;
    record.positions = positions;
    record.h = h;
    record.h_min = min_of(h);
    record.proposed = planner.propose(belief);

    const grid::GridOracle oracle(model, settings.lookahead, belief, previous ? &*previous : nullptr);
    DecisionReport report;
    switch (policy) {
      case Policy::kNominal:
      case Policy::kSynthesize:
        // For the nominal this is only the judge: the same admissibility every policy faces.
        options.algorithm = several ? Algorithm::kPerAgent : Algorithm::kGreedy;
        report = decide(oracle, options, record.proposed);
        break;
      case Policy::kFilter:
        options.algorithm = Algorithm::kFilter;
        if (several) {
          const AllConstraintsOracle all(oracle, settings.alpha0);
          report = decide(all, options, record.proposed);
        } else {
          report = decide(oracle, options, record.proposed);
        }
        break;
    }
    record.taken = policy == Policy::kNominal ? record.proposed : report.action;
    record.intervened = record.taken != record.proposed;
    record.feasible = report.feasible;
    record.proposed_admissible = report.candidates[record.proposed].admissible;
    record.constraint_violation = report.feasible && !report.candidates[record.taken].admissible;

    result.interventions += record.intervened ? 1 : 0;
    result.infeasible_steps += record.feasible ? 0 : 1;
    result.constraint_violations += record.constraint_violation ? 1 : 0;

    positions = model.move(positions, record.taken, motion_rng);
    const grid::GridObservation z = model.sense(positions, result.world, sensing_rng);
    std::optional<grid::GridBelief> next = model.update(belief, record.taken, z);
    if (!next)
      throw std::runtime_error("run_mission: the true observation at step " + std::to_string(t + 1) +
                               " is impossible under the model");
    previous = grid::PreviousGridStep{std::move(belief), z};
    belief = std::move(*next);

    h = carrier_h(model, belief);
    bool violated = false;
    for (std::size_t k = 0; k < h.size(); ++k)
      violated = violated || (safe_at_start[k] && h[k] < -kSafetyTolerance);
    result.belief_safety_violations += violated ? 1 : 0;
    result.min_h = std::min(result.min_h, min_of(h));
    result.h_trace.push_back(min_of(h));

    result.steps_taken.push_back(std::move(record));
    result.trajectory.push_back(positions);
    outcome = outcome_at(model, result.world, positions);
  }
  result.steps = result.steps_taken.size();
  result.outcome = outcome.value_or(Outcome::kTimeout);
  result.final_belief = std::move(belief);
  return result;
}

}  // namespace beliefguard::sim
