// The flat mission's truth and decision step.
#include "beliefguard/sim/flat_mission.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "beliefguard/belief/belief_filter.hpp"

namespace beliefguard::sim {

FlatTruth::FlatTruth(const Mpomdp& model, std::uint64_t seed) : model_(&model), rng_(seed) {
  state_ = draw(std::vector<double>(model.start.data(), model.start.data() + model.start.size()));
}

std::size_t FlatTruth::draw(const std::vector<double>& weights) {
  std::discrete_distribution<std::size_t> d(weights.begin(), weights.end());
  return d(rng_);
}

std::size_t FlatTruth::step(std::size_t a) {
  const Mpomdp& m = *model_;
  std::vector<double> row(m.num_states(), 0.0);
  for (TransitionMatrix::InnerIterator it(m.transitions[a], static_cast<Eigen::Index>(state_)); it;
       ++it)
    row[static_cast<std::size_t>(it.col())] = it.value();
  state_ = draw(row);
  const ObservationMatrix& o = m.observations[a];
  std::vector<double> zrow(m.num_joint_observations(), 0.0);
  for (Eigen::Index z = 0; z < o.outerSize(); ++z)
    zrow[static_cast<std::size_t>(z)] = o.coeff(static_cast<Eigen::Index>(state_), z);
  return draw(zrow);
}

std::size_t myopic_action(const Mpomdp& model, const Belief& b) {
  const Eigen::VectorXd r = expected_rewards(model, b) * model.utility_sign();
  Eigen::Index best = 0;
  for (Eigen::Index a = 1; a < r.size(); ++a)
    if (r[a] > r[best] + kTieTolerance * std::max(1.0, std::abs(r[best]))) best = a;
  return static_cast<std::size_t>(best);
}

std::vector<double> constraint_h(const std::vector<NamedBarrier>& constraints, const Belief& b) {
  std::vector<double> out;
  out.reserve(constraints.size());
  for (const NamedBarrier& c : constraints) out.push_back(c.barrier.evaluate(b));
  return out;
}

double min_h(const std::vector<double>& h) {
  double m = std::numeric_limits<double>::infinity();
  for (double v : h) m = std::min(m, v);
  return m;
}

DecisionReport decide_flat_step(const Mpomdp& model,
                                const FlatDecisionSettings& settings,
                                const Belief& b,
                                const PreviousStep* previous,
                                std::optional<std::size_t> nominal) {
  const FlatOracle oracle(model, settings.constraints, settings.lookahead, b, previous);
  DecisionOptions options;
  options.algorithm = settings.algorithm;
  options.alpha0 = settings.alpha0;
  options.fallback = settings.fallback;
  return decide(oracle, options, nominal);
}

}  // namespace beliefguard::sim
