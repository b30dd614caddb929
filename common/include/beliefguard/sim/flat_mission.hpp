// One flat-model mission (a .pomdp or .dpomdp file with its safety spec), step by step: the truth
// drawn from the model, the nominal proposal, the decision and the realised h. `shield
// --closed-loop`, the world process and the arbiter all take their step from here, so they live the
// same mission.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "beliefguard/model/mpomdp.hpp"
#include "beliefguard/synthesis/flat_oracle.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard::sim {

/// What decides a flat step: the spec's constraints for the algorithm (constraints_for), α, the
/// lookahead and the fallback.
struct FlatDecisionSettings {
  std::vector<NamedBarrier> constraints;
  Algorithm algorithm = Algorithm::kGreedy;
  Lookahead lookahead = Lookahead::kPredicted;
  double alpha0 = 0.3;
  std::optional<std::size_t> fallback;
};

/// The true state and every draw of a flat mission: q^0 ~ p0, then per executed joint action
/// q' ~ T(q, a, ·) and z ~ O(q', a, ·), all from one mt19937_64 seeded with `seed`.
class FlatTruth {
 public:
  /// `model` must outlive the truth.
  FlatTruth(const Mpomdp& model, std::uint64_t seed);
  std::size_t state() const { return state_; }
  /// Executes joint action `a`; returns the joint observation drawn at the successor state.
  std::size_t step(std::size_t a);

 private:
  std::size_t draw(const std::vector<double>& weights);
  const Mpomdp* model_;
  std::mt19937_64 rng_;
  std::size_t state_ = 0;
};

/// The myopic nominal planner: argmax_a r(b, a) as utilities, ties to the lowest joint index.
std::size_t myopic_action(const Mpomdp& model, const Belief& b);

/// h_k(b) per constraint, and their minimum (+∞ without constraints).
std::vector<double> constraint_h(const std::vector<NamedBarrier>& constraints, const Belief& b);
double min_h(const std::vector<double>& h);

/// Decides at `b` for `nominal` (nullopt: Algorithm 1/2 without one). `previous` (paper lookahead):
/// b^{t−1} and z^t, nullptr at the first decision. Throws std::invalid_argument as decide() does.
DecisionReport decide_flat_step(const Mpomdp& model,
                                const FlatDecisionSettings& settings,
                                const Belief& b,
                                const PreviousStep* previous,
                                std::optional<std::size_t> nominal);

}  // namespace beliefguard::sim
