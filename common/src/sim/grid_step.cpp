// The grid's decision step: one oracle, one algorithm choice.
#include "beliefguard/sim/grid_step.hpp"

#include <algorithm>

#include "beliefguard/synthesis/all_constraints_oracle.hpp"

namespace beliefguard::sim {

bool GridStepDecision::admissible(std::size_t a) const {
  if (!problem) return report.candidate(a).admissible;  // enumeration judged every one
  return is_admissible(*problem, a);
}

void check_search(const grid::GridModel& model, Search search) {
  const std::size_t n = model.joint_actions().size();
  if (search == Search::kEnumerate && n > kMaxEnumerated)
    throw std::invalid_argument("search enumerate judges every joint action, at most " +
                                std::to_string(kMaxEnumerated) + "; this scenario's " +
                                std::to_string(model.num_robots()) + " robots have " +
                                std::to_string(n) + ": use search factored");
}

std::vector<double> carrier_h(const grid::GridModel& model, const grid::GridBelief& b) {
  std::vector<double> out;
  for (std::size_t k : model.params().carriers()) out.push_back(model.h(b, k));
  return out;
}

GridStepDecision decide_grid_step(const grid::GridModel& model,
                                  const GridDecisionSettings& settings,
                                  Algorithm algorithm,
                                  const grid::GridBelief& b,
                                  const grid::PreviousGridStep* previous,
                                  std::size_t proposed) {
  check_search(model, settings.search);
  const grid::GridOracle oracle(model, settings.lookahead, b, previous,
                                settings.worst_case_joint_robots);
  DecisionOptions options;
  options.alpha0 = settings.alpha0;
  options.fallback = settings.fallback;
  options.algorithm = algorithm;
  const AllConstraintsOracle all(oracle, settings.alpha0);
  // Algorithm 3 against several carriers judges their conjunction: the same admissible set and
  // margin the factored problem's constraints give.
  const bool conjunction = algorithm == Algorithm::kFilter && model.params().carriers().size() > 1;
  const DecisionOracle& judge = conjunction ? static_cast<const DecisionOracle&>(all) : oracle;
  GridStepDecision out;
  if (settings.search == Search::kFactored) {
    out.problem = oracle.factored(settings.alpha0);
    out.report = decide_factored(judge, *out.problem, options, proposed);
  } else {
    out.report = decide(judge, options, proposed);
  }
  out.h = carrier_h(model, b);
  out.h_min = out.h.empty() ? 0.0 : *std::min_element(out.h.begin(), out.h.end());
  return out;
}

std::optional<std::size_t> most_rewarding_unsafe(const grid::GridModel& model,
                                                 const GridDecisionSettings& settings,
                                                 const grid::GridBelief& b) {
  check_search(model, settings.search);
  const grid::GridOracle oracle(model, settings.lookahead, b, nullptr,
                                settings.worst_case_joint_robots);
  if (settings.search == Search::kFactored)
    return most_rewarding_inadmissible(oracle.factored(settings.alpha0));
  // Every carrier's constraint: the admissible set of Algorithms 2 and 3, and of 1 (one carrier).
  DecisionOptions options;
  options.alpha0 = settings.alpha0;
  options.algorithm = Algorithm::kPerAgent;
  return most_rewarding_inadmissible(decide(oracle, options, std::nullopt));
}

}  // namespace beliefguard::sim
