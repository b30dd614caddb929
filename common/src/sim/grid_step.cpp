// The grid's decision step: one oracle, one algorithm choice.
#include "beliefguard/sim/grid_step.hpp"

#include <algorithm>

#include "beliefguard/synthesis/all_constraints_oracle.hpp"

namespace beliefguard::sim {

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
  const grid::GridOracle oracle(model, settings.lookahead, b, previous);
  DecisionOptions options;
  options.alpha0 = settings.alpha0;
  options.fallback = settings.fallback;
  options.algorithm = algorithm;
  GridStepDecision out;
  if (algorithm == Algorithm::kFilter && model.params().carriers().size() > 1) {
    const AllConstraintsOracle all(oracle, settings.alpha0);
    out.report = decide(all, options, proposed);
  } else {
    out.report = decide(oracle, options, proposed);
  }
  out.h = carrier_h(model, b);
  out.h_min = out.h.empty() ? 0.0 : *std::min_element(out.h.begin(), out.h.end());
  return out;
}

}  // namespace beliefguard::sim
