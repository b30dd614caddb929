// DecisionOracle for the grid: each carrier's barrier h_k(b) = P(carrier k's cell habitable) − 0.95
// under the predicted, worst-case or paper lookahead, so Algorithms 1–3 run on the grid unchanged.
#pragma once

#include <optional>
#include <vector>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard::grid {

/// For the paper lookahead: the belief before the latest update and the latest observation.
struct PreviousGridStep {
  GridBelief belief;
  GridObservation observation;
};

class GridOracle final : public DecisionOracle {
 public:
  /// One constraint per carrier (Algorithm 2 with several carriers; one carrier = the team barrier).
  /// `model`, `belief`, `previous` must outlive the oracle; previous == nullptr before the first observation.
  GridOracle(const GridModel& model, Lookahead lookahead, const GridBelief& belief, const PreviousGridStep* previous);

  std::size_t num_actions() const override;
  std::size_t num_constraints() const override;
  std::string constraint_name(std::size_t k) const override;
  double reward(std::size_t a) const override;
  double utility_sign() const override { return 1.0; }
  double h(std::size_t k) const override;
  /// predicted: depends on carrier k's move only (5 predictions, not 125). worst_case: exact minimum
  /// over every joint observation with positive likelihood (landing cells of the sensing robots,
  /// position readings, detections), without enumerating the joint observation space. paper:
  /// h_k(update(b^{t−1}, a, z^t)), nullopt when z^t is impossible under a.
  std::optional<double> h_next(std::size_t a, std::size_t k) const override;

 private:
  const GridModel& model_;
  Lookahead lookahead_;
  const GridBelief& belief_;
  const PreviousGridStep* previous_;
  std::vector<std::size_t> carriers_;
  Eigen::VectorXd rewards_;
  std::vector<double> h_now_;
  mutable std::vector<std::optional<std::vector<std::optional<double>>>> cache_;  // per joint action
};

}  // namespace beliefguard::grid
