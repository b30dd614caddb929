// DecisionOracle for the grid: each carrier's barrier h_k(b) = P(carrier k's cell habitable) − 0.95
// under the predicted, worst-case or paper lookahead, so Algorithms 1–3 run on the grid unchanged.
#pragma once

#include <optional>
#include <vector>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/synthesis/factored_search.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard::grid {

/// For the paper lookahead: the belief before the latest update and the latest observation.
struct PreviousGridStep {
  GridBelief belief;
  GridObservation observation;
};

/// The most robots (carriers and the robots their worst case depends on) `worst_case` judges
/// jointly and exactly; beyond, a sound lower bound (GridOracle's constructor).
inline constexpr std::size_t kWorstCaseJointRobots = 6;

/// Every h_next value is computed in the constructor (decide() asks for all of them), so the
/// oracle is immutable afterwards and safe to share between threads.
class GridOracle final : public DecisionOracle {
 public:
  /// One constraint per carrier (Algorithm 2 with several carriers; one carrier = the team
  /// barrier). `model`, `belief`, `previous` must outlive the oracle; previous == nullptr before
  /// the first observation. Throws std::invalid_argument when a belief or the previous observation
  /// does not fit the model.
  ///
  /// `worst_case`: exact while the carriers and the other habitability-sensing robots that can read
  /// a cell a carrier may land on number at most `worst_case_joint_robots`. Beyond, each such robot
  /// counts exactly for its nearest carrier only (at most max(1, (joint − carriers) / carriers) per
  /// carrier) and is taken at every landing cell of every move for the others: a minimum over more
  /// observations, so h_next never exceeds the exact one and nothing the exact lookahead rejects is
  /// admitted.
  GridOracle(const GridModel& model,
             Lookahead lookahead,
             const GridBelief& belief,
             const PreviousGridStep* previous,
             std::size_t worst_case_joint_robots = kWorstCaseJointRobots);

  std::size_t num_actions() const override;
  std::size_t num_constraints() const override;
  std::string constraint_name(std::size_t k) const override;
  double reward(std::size_t a) const override;
  double utility_sign() const override { return 1.0; }
  /// h_k(b^t), or h_k(b^{t−1}) under the `paper` lookahead once there is a previous step.
  double h(std::size_t k) const override;
  /// predicted: depends on carrier k's move only (5 predictions, not 125). worst_case: exact
  /// minimum over every joint observation with positive likelihood (landing cells of the sensing
  /// robots, position readings, detections), without enumerating the joint observation space.
  /// paper: h_k(update(b^{t−1}, a, z^t)), nullopt when z^t is impossible under a.
  std::optional<double> h_next(std::size_t a, std::size_t k) const override;

  /// The structure decide_factored searches: each robot's share of the reward, each carrier's
  /// margin over the robots its h_next depends on, and (paper) the moves under which z^t is
  /// impossible, as constraints that cannot be judged.
  FactoredProblem factored(double alpha0) const;
  /// The robots h_next(·, k) depends on, ascending.
  const std::vector<std::size_t>& scope(std::size_t k) const { return key_robots_[k]; }

 private:
  void build_predicted(std::size_t k);
  void build_worst_case(std::size_t joint_robots);
  void build_paper();
  std::size_t key_of(std::size_t a, std::size_t k) const;

  const GridModel& model_;
  Lookahead lookahead_;
  const GridBelief& belief_;
  const PreviousGridStep* previous_;
  std::vector<std::size_t> carriers_;
  std::vector<std::vector<double>> robot_rewards_;  // [robot][move]
  std::vector<double> h_now_;
  // Per constraint: the robots whose moves h_next depends on (robot order), and h_next indexed
  // by their moves (mixed radix, first most significant): 5 entries for predicted and paper,
  // 5^(1 + the other habitability-sensing robots that can read a cell the carrier may land on)
  // for worst_case.
  std::vector<std::vector<std::size_t>> key_robots_;
  std::vector<std::vector<std::optional<double>>> table_;
  // paper: [robot][move] whether z^t is possible under the move (empty: every move is).
  std::vector<std::vector<bool>> possible_;
};

}  // namespace beliefguard::grid
