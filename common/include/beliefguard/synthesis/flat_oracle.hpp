// DecisionOracle for flat MPOMDPs: evaluates barriers on the predicted, worst-case or
// paper-style next belief with the sparse filter.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "beliefguard/barrier/barrier.hpp"
#include "beliefguard/belief/belief_filter.hpp"
#include "beliefguard/model/mpomdp.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard {

struct NamedBarrier {
  std::string name;  // agent name under per-agent; empty for the team barrier
  Barrier barrier;
};

/// What the decision at step t knows of the past: for the `paper` lookahead, the belief before
/// the latest update and the latest joint observation (absent at the first decision).
struct PreviousStep {
  Belief belief;
  std::size_t observation = 0;
};

/// worst_case considers the observations with P(z|b,a) above this.
inline constexpr double kWorstCaseMinLikelihood = 1e-15;

class FlatOracle final : public DecisionOracle {
 public:
  /// `model`, `belief` and `previous` must outlive the oracle.
  FlatOracle(const Mpomdp& model,
             std::vector<NamedBarrier> constraints,
             Lookahead lookahead,
             const Belief& belief,
             const PreviousStep* previous);

  std::size_t num_actions() const override;
  std::size_t num_constraints() const override;
  std::string constraint_name(std::size_t k) const override;
  double reward(std::size_t a) const override;
  double utility_sign() const override;
  double h(std::size_t k) const override;
  std::optional<double> h_next(std::size_t a, std::size_t k) const override;

 private:
  const std::vector<std::optional<double>>& next_values(std::size_t a) const;

  const Mpomdp& model_;
  std::vector<NamedBarrier> constraints_;
  Lookahead lookahead_;
  const Belief& belief_;
  const PreviousStep* previous_;  // null: no observation yet (paper falls back to predicted)
  Eigen::VectorXd rewards_;
  std::vector<double> h_now_;
  // Lazily filled per action: h_k(b⁺) for every k.
  mutable std::vector<std::optional<std::vector<std::optional<double>>>> cache_;
  mutable Belief scratch_predicted_;
  mutable Belief scratch_updated_;
};

}  // namespace beliefguard
