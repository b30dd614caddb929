// One closed-loop grid mission: the truth, the belief, the nominal planner and the decision rule,
// stepped by GridMission. Every policy is judged by the same oracle so their violations compare.
#include "beliefguard/sim/mission.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "beliefguard/synthesis/fallback_policy.hpp"

namespace beliefguard::sim {
namespace {

double min_of(const std::vector<double>& v) {
  double m = std::numeric_limits<double>::infinity();
  for (double x : v) m = std::min(m, x);
  return m;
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

Algorithm algorithm_for(Policy policy, std::size_t num_carriers) {
  if (policy == Policy::kFilter) return Algorithm::kFilter;
  return num_carriers > 1 ? Algorithm::kPerAgent : Algorithm::kGreedy;
}

Policy policy_for(Algorithm algorithm) {
  return algorithm == Algorithm::kFilter ? Policy::kFilter : Policy::kSynthesize;
}

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kSuccess:
      return "success";
    case Outcome::kFailure:
      return "failure";
    case Outcome::kTimeout:
      return "timeout";
    case Outcome::kCompleted:
      return "completed";
  }
  return "?";
}

std::optional<Outcome> outcome_from_string(std::string_view text) {
  for (Outcome o : {Outcome::kSuccess, Outcome::kFailure, Outcome::kTimeout, Outcome::kCompleted})
    if (text == to_string(o)) return o;
  return std::nullopt;
}

GridDecisionSettings decision_settings(const MissionSettings& settings) {
  return {settings.alpha0, settings.lookahead, settings.fallback, settings.search,
          settings.worst_case_joint_robots};
}

GridMission::GridMission(const grid::GridModel& model,
                         const MissionSettings& settings,
                         Policy policy,
                         std::uint64_t seed)
    : model_(model),
      settings_(settings),
      policy_(policy),
      planner_(model, settings.planner),
      truth_(model, seed) {
  (void)LinearClassK(settings.alpha0);  // throws std::invalid_argument outside (0, 1)
  (void)FallbackPolicy(settings.fallback, model.joint_actions().size());  // throws out of range
  check_search(model, settings.search);
  result_.world = truth_.world();
  result_.trajectory.push_back(truth_.positions());
  // b_0: the first observation, taken where the robots start; `stay` (joint action 0) predicts
  // exactly.
  std::optional<grid::GridBelief> first = model.update(model.initial_belief(), 0, truth_.sense());
  if (!first)
    throw std::runtime_error(
        "run_mission: the first true observation is impossible under the model");
  belief_ = std::move(*first);
  h_ = carrier_h(model, belief_);
  audit_.start(h_);
  result_.min_h = min_of(h_);
  result_.h_trace.push_back(min_of(h_));
  outcome_ = truth_.outcome();
}

StepRecord GridMission::decide(std::optional<std::size_t> proposal) {
  StepRecord record;
  record.step = step();
  record.positions = truth_.positions();
  record.h = h_;
  record.h_min = min_of(h_);
  record.proposed = proposal ? *proposal : planner_.propose(belief_);
  if (record.proposed >= model_.joint_actions().size())
    throw std::invalid_argument("step " + std::to_string(record.step) + ": proposal " +
                                std::to_string(record.proposed) + " is not a joint action");
  const GridDecisionSettings decision = decision_settings(settings_);
  // For the nominal this is only the judge: the same admissibility every policy faces.
  const Algorithm algorithm = algorithm_for(policy_, model_.params().carriers().size());
  GridStepDecision d = decide_grid_step(model_, decision, algorithm, belief_,
                                        previous_ ? &*previous_ : nullptr, record.proposed);
  record.taken = policy_ == Policy::kNominal ? record.proposed : d.report.action;
  record.feasible = d.report.feasible;
  record.proposed_admissible = d.report.candidate(record.proposed).admissible;
  decision_ = std::move(d);
  return record;
}

void GridMission::execute(StepRecord record, std::size_t taken) {
  if (!decision_) throw std::logic_error("GridMission::execute without decide");
  record.taken = taken;
  record.intervened = record.taken != record.proposed;
  record.constraint_violation = decision_->report.feasible && !decision_->admissible(record.taken);
  decision_.reset();
  result_.interventions += record.intervened ? 1 : 0;
  result_.infeasible_steps += record.feasible ? 0 : 1;
  result_.constraint_violations += record.constraint_violation ? 1 : 0;

  truth_.move(record.taken);
  grid::GridObservation z = truth_.sense();
  std::optional<grid::GridBelief> next = model_.update(belief_, record.taken, z);
  if (!next)
    throw std::runtime_error("run_mission: the true observation at step " +
                             std::to_string(record.step + 1) + " is impossible under the model");
  previous_ = grid::PreviousGridStep{std::move(belief_), std::move(z)};
  belief_ = std::move(*next);
  h_ = carrier_h(model_, belief_);
  audit_.judge(h_);
  result_.min_h = std::min(result_.min_h, min_of(h_));
  result_.h_trace.push_back(min_of(h_));
  result_.steps_taken.push_back(std::move(record));
  result_.trajectory.push_back(truth_.positions());
  outcome_ = truth_.outcome();
}

MissionResult GridMission::finish() && {
  result_.steps = result_.steps_taken.size();
  result_.outcome = outcome_.value_or(Outcome::kTimeout);
  result_.belief_safety_violations = audit_.violations();
  result_.final_belief = std::move(belief_);
  return std::move(result_);
}

MissionResult run_mission(const grid::GridModel& model,
                          const MissionSettings& settings,
                          Policy policy,
                          std::uint64_t seed) {
  GridMission mission(model, settings, policy, seed);
  while (!mission.over()) {
    StepRecord record = mission.decide(std::nullopt);
    const std::size_t taken = record.taken;
    mission.execute(std::move(record), taken);
  }
  return std::move(mission).finish();
}

MissionResult replay_mission(const grid::GridModel& model,
                             const MissionSettings& settings,
                             Policy policy,
                             std::uint64_t seed,
                             const std::vector<LoggedStep>& logged) {
  GridMission mission(model, settings, policy, seed);
  for (std::size_t t = 0; t < logged.size() && !mission.over(); ++t) {
    if (logged[t].commanded >= model.joint_actions().size())
      throw std::invalid_argument("replay_mission: step " + std::to_string(t) +
                                  " commands joint action " + std::to_string(logged[t].commanded) +
                                  ", out of range");
    mission.execute(mission.decide(logged[t].proposed), logged[t].commanded);
  }
  return std::move(mission).finish();
}

std::string mission_title(const std::string& scenario,
                          Policy policy,
                          std::uint64_t seed,
                          Lookahead lookahead) {
  return scenario + " · " + to_string(policy) + " · seed " + std::to_string(seed) +
         " · lookahead " + to_string(lookahead);
}

}  // namespace beliefguard::sim
