// The case study's MPOMDP (paper §V, docs/design.md §2) kept factored: per-robot position
// distributions, a Bernoulli per cell for habitability and a categorical for the sample. Detections
// are reported in the map frame, so every factor updates exactly and the joint belief is never
// formed.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "beliefguard/grid/grid_map.hpp"
#include "beliefguard/model/joint_space.hpp"

namespace beliefguard::grid {

/// Detects the sample in every free cell of its footprint: P(positive | sample there) = hit,
/// P(positive | sample elsewhere) = false_alarm.
struct SampleSensor {
  double radius = 2.0;
  double hit = 0.9;
  double false_alarm = 0.05;
};

/// Reads habitable / uninhabitable for every free cell of its footprint, correct w.p. accuracy.
struct HabitabilitySensor {
  double radius = 1.0;
  double accuracy = 0.95;
};

/// Scouts explore; carriers (Segways) are safety-constrained and succeed on the sample cell.
enum class RobotRole { kScout, kCarrier };

struct RobotSpec {
  std::string name;
  RobotRole role = RobotRole::kScout;
  Cell start = 0;
  std::optional<SampleSensor> sample_sensor;
  std::optional<HabitabilitySensor> habitability_sensor;
};

/// Weights of the expected immediate reward r(b, a) (docs/design.md §2): information gain for
/// scouts; for carriers attraction to likely sample cells, progress toward the most likely one, and
/// a large cost on likely uninhabitable cells.
struct RewardWeights {
  double habitability_information = 1.0;  // scouts: Σ entropy of habitability in the footprint
  double sample_information = 4.0;        // scouts: Σ entropy of "sample here" in the footprint
  double carrier_sample = 50.0;           // carriers: P(on the sample cell) after the move
  double carrier_progress = 2.0;  // carriers: −E[path length to the most likely sample cell]
  double carrier_danger = 100.0;  // carriers: P(on an uninhabitable cell) after the move
};

/// How ground-truth worlds are drawn (a scenario setting; the belief never sees it).
struct WorldGeneration {
  double habitable_fraction = 0.8;  // each free cell habitable independently with this probability
};

struct GridParams {
  GridMap map{1, 1, {false}, 0.9};
  std::vector<RobotSpec> robots;   // agent order; every robot has the five moves
  double position_accuracy = 0.8;  // position sensor: true cell, else a uniform neighbour
  // belief prior of every free cell except start cells (known habitable)
  double habitability_prior = 0.5;
  double safety_threshold = 0.95;  // h_k(b) = P(carrier k's cell habitable) − threshold
  RewardWeights rewards;
  WorldGeneration world;

  /// Robot indices of the carriers, in order.
  std::vector<std::size_t> carriers() const;
};

/// The ground truth the world simulator keeps.
struct GridWorld {
  std::vector<bool> habitable;  // per cell (walls: false)
  Cell sample = 0;
};

/// Draws a world: habitability per free cell, start cells habitable, the sample on a habitable
/// cell reachable from the first carrier's start over habitable cells. Deterministic in `seed`.
GridWorld generate_world(const GridParams& params, std::uint64_t seed);

/// One map-frame reading of one cell.
struct CellReading {
  Cell cell = 0;
  bool positive = false;  // sample: "seen here"; habitability: "habitable"
};

struct RobotObservation {
  Cell position_reading = 0;
  std::vector<CellReading> sample;  // one per cell of the sample sensor's footprint, sorted by cell
  // one per cell of the habitability sensor's footprint, sorted by cell
  std::vector<CellReading> habitability;
};

/// z^t: every robot's local observation, in robot order.
struct GridObservation {
  std::vector<RobotObservation> robots;
};

/// The factored joint belief.
struct GridBelief {
  std::vector<Eigen::VectorXd> position;  // per robot, over cells
  Eigen::VectorXd habitable;              // P(cell habitable)
  Eigen::VectorXd sample;                 // P(sample in cell), sums to 1
};

/// The cells where p is not 0, ascending: a position belief's support.
std::vector<Cell> nonzero_cells(const Eigen::VectorXd& p);

/// GridModel::predict_position over the support of p only, so a step on a large map does not scan
/// it: the same sums in the same order (cells ascending, then their motion outcomes), so the same
/// values. A position belief covers a few cells; the map has thousands. Reused across calls.
class SparsePrediction {
 public:
  explicit SparsePrediction(std::size_t num_cells) : value_(num_cells, 0.0), touched_(num_cells) {}

  /// The cells, ascending, that a cell of `support` (nonzero_cells(p)) can reach under `m`;
  /// value() holds the prediction there, and 0 everywhere else.
  const std::vector<Cell>& predict(const GridMap& map,
                                   const std::vector<Cell>& support,
                                   const Eigen::VectorXd& p,
                                   Move m);
  const std::vector<Cell>& reached() const { return reached_; }
  double value(Cell c) const { return value_[c]; }

 private:
  std::vector<double> value_;  // 0 off reached_
  std::vector<char> touched_;
  std::vector<Cell> reached_;
};

class GridModel {
 public:
  /// Validates the parameters (std::invalid_argument naming the field).
  explicit GridModel(GridParams params);

  const GridParams& params() const { return params_; }
  const GridMap& map() const { return params_.map; }
  std::size_t num_robots() const { return params_.robots.size(); }
  /// 5^robots joint actions, first robot most significant.
  const JointSpace& joint_actions() const { return joint_actions_; }
  Move move_of(std::size_t joint_action, std::size_t robot) const;

  GridBelief initial_belief() const;

  /// Tᵀ_m p for one robot's position distribution.
  void predict_position(std::size_t robot,
                        const Eigen::VectorXd& p,
                        Move m,
                        Eigen::VectorXd& out) const;
  /// The prediction step of every factor (habitability and sample are static).
  GridBelief predict(const GridBelief& b, std::size_t joint_action) const;
  /// Eq. (1) per factor. Returns nullopt for an impossible observation (a position reading or a
  /// footprint inconsistent with every cell the robot can be in, or a zero-likelihood detection).
  std::optional<GridBelief> update(const GridBelief& b,
                                   std::size_t joint_action,
                                   const GridObservation& z) const;

  /// The factors of update() one at a time (the oracle's lookaheads reuse them). Each returns the
  /// factor's posterior normalised by its own likelihood, nullopt when that likelihood is zero.
  /// Position: p'(x) ∝ predicted(x)·L(reading | x)·[the robot's footprints at x are the cells its
  /// readings name] (a footprint is a function of the position, so the product stays exact).
  std::optional<Eigen::VectorXd> update_position(std::size_t robot,
                                                 const Eigen::VectorXd& predicted,
                                                 const RobotObservation& z) const;
  std::optional<Eigen::VectorXd> update_habitability(const Eigen::VectorXd& habitable,
                                                     const GridObservation& z) const;
  std::optional<Eigen::VectorXd> update_sample(const Eigen::VectorXd& sample,
                                               const GridObservation& z) const;
  /// The position sensor's L(reading | true cell x).
  double position_likelihood(Cell reading, Cell x) const;
  /// Whether a robot standing on x would report readings on exactly the cells `z` names.
  bool footprint_matches(std::size_t robot, Cell x, const RobotObservation& z) const;

  /// P(carrier robot's cell habitable) = Σ_c p(c) P(habitable c), and h = that − threshold.
  double habitable_probability(const GridBelief& b, std::size_t robot) const;
  double h(const GridBelief& b, std::size_t robot) const;

  /// [robot][move]: the robot's share of r(b, a); r(b, a) is their joint_reward()
  /// (factored_search.hpp), summed in robot order.
  std::vector<std::vector<double>> robot_rewards(const GridBelief& b) const;
  /// r(b, a) for every joint action (|A| = 5^robots): joint_reward() of robot_rewards().
  Eigen::VectorXd expected_rewards(const GridBelief& b) const;

  /// Ground truth: one step of true motion and the observation it produces.
  std::vector<Cell> move(const std::vector<Cell>& positions,
                         std::size_t joint_action,
                         std::mt19937_64& rng) const;
  GridObservation sense(const std::vector<Cell>& positions,
                        const GridWorld& world,
                        std::mt19937_64& rng) const;

  /// Footprint cells of a robot's sensors when it stands on `c` (cached).
  const std::vector<Cell>& sample_footprint(std::size_t robot, Cell c) const;
  const std::vector<Cell>& habitability_footprint(std::size_t robot, Cell c) const;

 private:
  GridParams params_;
  JointSpace joint_actions_;
  std::vector<std::vector<std::vector<Cell>>> sample_footprints_;        // [robot][cell]
  std::vector<std::vector<std::vector<Cell>>> habitability_footprints_;  // [robot][cell]
};

}  // namespace beliefguard::grid
