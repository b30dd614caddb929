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

/// Not thread-safe: h_next() fills per-action caches and scratch vectors on first use.
class FlatOracle final : public DecisionOracle {
 public:
  /// `model`, `belief` and `previous` must outlive the oracle. Throws std::invalid_argument when
  /// a belief's size is not |Q|, a barrier uses a state ≥ |Q| or the previous observation is
  /// out of range. r(b^t, ·) = Rᵀ b^t and h_k at the judged belief are computed here, once.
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
  /// h_k(b^t), or h_k(b^{t−1}) under the `paper` lookahead once there is a previous step.
  double h(std::size_t k) const override;
  /// predicted: h_k(Tᵀ_a b); worst_case: min over z with P(z|b,a) > kWorstCaseMinLikelihood of
  /// h_k(update(b,a,z)) (nullopt if no z is that likely); paper: h_k(update(b^{t−1}, a, z^t)),
  /// nullopt when z^t is impossible under a. All constraints of `a` are computed together on first
  /// use.
  std::optional<double> h_next(std::size_t a, std::size_t k) const override;

 private:
  const std::vector<std::optional<double>>& next_values(std::size_t a) const;
  void evaluate_worst_case(std::size_t a, std::vector<std::optional<double>>& out) const;
  bool uses_previous() const { return lookahead_ == Lookahead::kPaper && previous_ != nullptr; }

  const Mpomdp& model_;
  std::vector<NamedBarrier> constraints_;
  Lookahead lookahead_;
  const Belief& belief_;
  const PreviousStep* previous_;  // null: no observation yet (paper falls back to predicted)
  Eigen::VectorXd rewards_;
  std::vector<double> h_now_;
  // worst_case: column j is the 0/1 indicator of atom j's state set (|Q| × all atoms);
  // constraint k's atoms are columns atom_offset_[k] … atom_offset_[k+1]−1.
  Eigen::MatrixXd atom_indicator_;
  std::vector<std::size_t> atom_offset_;
  // Lazily filled per action: h_k(b⁺) for every k.
  mutable std::vector<std::optional<std::vector<std::optional<double>>>> cache_;
  mutable Belief scratch_predicted_;
  mutable Belief scratch_updated_;
  mutable Eigen::VectorXd scratch_likelihoods_;      // P(z|b,a) (|Z|)
  mutable Eigen::MatrixXd scratch_weighted_;         // pred ⊙ indicator (|Q| × all atoms)
  mutable Eigen::MatrixXd scratch_masses_;           // Oᵀ(pred ⊙ 1_S) (|Z| × all atoms)
  mutable std::vector<double> scratch_atom_masses_;  // one z's posterior masses, one constraint
};

}  // namespace beliefguard
