// The factored grid MPOMDP: prediction, the exact per-factor update (positions, habitability per
// cell, sample categorical), h, expected rewards, and the ground truth the simulator draws from.
#include "beliefguard/grid/grid_model.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "beliefguard/synthesis/factored_search.hpp"

namespace beliefguard::grid {
namespace {

// 5^12 joint actions: their index still fits the wire's 32 bits (the factored search never lists
// them; enumeration is for teams of a few).
constexpr std::size_t kMaxRobots = 12;

// Own conversions from the engine's bits, so a seed gives the same world on every standard library
// (std::uniform_*_distribution are implementation-defined).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

std::size_t uniform_index(std::mt19937_64& rng, std::size_t n) {
  assert(n > 0);
  const std::uint64_t bound = static_cast<std::uint64_t>(n);
  const std::uint64_t limit =
      std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % bound;
  std::uint64_t draw = rng();
  while (draw >= limit) draw = rng();
  return static_cast<std::size_t>(draw % bound);
}

bool is_probability(double p) { return p >= 0.0 && p <= 1.0; }

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("GridParams: " + what);
}

void validate(const GridParams& params) {
  const GridMap& map = params.map;
  require(!params.robots.empty(), "robots: at least one robot is needed");
  require(params.robots.size() <= kMaxRobots,
          "robots: at most " + std::to_string(kMaxRobots) + " robots (5^robots joint actions)");
  for (std::size_t i = 0; i < params.robots.size(); ++i) {
    const RobotSpec& r = params.robots[i];
    const std::string who = "robots[" + std::to_string(i) + "] (" + r.name + ")";
    require(r.start < map.num_cells(),
            who + ".start " + std::to_string(r.start) + " is off the map");
    require(!map.is_wall(r.start), who + ".start " + std::to_string(r.start) + " is a wall");
    if (r.sample_sensor) {
      const SampleSensor& s = *r.sample_sensor;
      require(std::isfinite(s.radius) && s.radius >= 0.0,
              who + ".sample_sensor.radius must be >= 0");
      require(is_probability(s.hit), who + ".sample_sensor.hit must be in [0, 1]");
      require(is_probability(s.false_alarm), who + ".sample_sensor.false_alarm must be in [0, 1]");
    }
    if (r.habitability_sensor) {
      const HabitabilitySensor& s = *r.habitability_sensor;
      require(std::isfinite(s.radius) && s.radius >= 0.0,
              who + ".habitability_sensor.radius must be >= 0");
      require(is_probability(s.accuracy), who + ".habitability_sensor.accuracy must be in [0, 1]");
    }
  }
  require(is_probability(params.position_accuracy), "position_accuracy must be in [0, 1]");
  require(is_probability(params.habitability_prior), "habitability_prior must be in [0, 1]");
  require(std::isfinite(params.safety_threshold), "safety_threshold must be finite");
  require(is_probability(params.world.habitable_fraction),
          "world.habitable_fraction must be in [0, 1]");
  const RewardWeights& w = params.rewards;
  for (const double v : {w.habitability_information, w.sample_information, w.carrier_sample,
                         w.carrier_progress, w.carrier_danger})
    require(std::isfinite(v), "reward weights must be finite");
}

// Binary entropy in bits; 0 at 0 and 1.
double entropy2(double p) {
  if (p <= 0.0 || p >= 1.0) return 0.0;
  return -(p * std::log2(p) + (1.0 - p) * std::log2(1.0 - p));
}

bool same_cells(const std::vector<Cell>& footprint, const std::vector<CellReading>& readings) {
  if (footprint.size() != readings.size()) return false;
  for (std::size_t j = 0; j < footprint.size(); ++j)
    if (footprint[j] != readings[j].cell) return false;
  return true;
}

}  // namespace

std::vector<std::size_t> GridParams::carriers() const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < robots.size(); ++i)
    if (robots[i].role == RobotRole::kCarrier) out.push_back(i);
  return out;
}

GridWorld generate_world(const GridParams& params, std::uint64_t seed) {
  validate(params);
  const GridMap& map = params.map;
  std::mt19937_64 rng(seed);
  GridWorld world;
  world.habitable.assign(map.num_cells(), false);
  for (Cell c = 0; c < map.num_cells(); ++c)
    if (!map.is_wall(c)) world.habitable[c] = uniform01(rng) < params.world.habitable_fraction;
  for (const RobotSpec& r : params.robots) world.habitable[r.start] = true;

  const std::vector<std::size_t> carriers = params.carriers();
  const Cell home = params.robots[carriers.empty() ? 0 : carriers.front()].start;
  const std::vector<int> dist =
      map.distances_from(home, [&world](Cell c) { return static_cast<bool>(world.habitable[c]); });
  std::vector<Cell> candidates;
  for (Cell c = 0; c < map.num_cells(); ++c)
    if (dist[c] > 0) candidates.push_back(c);  // reachable over habitable cells, not home itself
  world.sample = candidates.empty() ? home : candidates[uniform_index(rng, candidates.size())];
  return world;
}

GridModel::GridModel(GridParams params) : params_(std::move(params)) {
  validate(params_);
  joint_actions_ = JointSpace(std::vector<std::size_t>(params_.robots.size(), kNumMoves));
  const std::size_t n = map().num_cells();
  sample_footprints_.resize(num_robots());
  habitability_footprints_.resize(num_robots());
  for (std::size_t i = 0; i < num_robots(); ++i) {
    const RobotSpec& r = params_.robots[i];
    if (r.sample_sensor) {
      sample_footprints_[i].resize(n);
      for (Cell c = 0; c < n; ++c)
        if (!map().is_wall(c)) sample_footprints_[i][c] = map().disk(c, r.sample_sensor->radius);
    }
    if (r.habitability_sensor) {
      habitability_footprints_[i].resize(n);
      for (Cell c = 0; c < n; ++c)
        if (!map().is_wall(c))
          habitability_footprints_[i][c] = map().disk(c, r.habitability_sensor->radius);
    }
  }
}

Move GridModel::move_of(std::size_t joint_action, std::size_t robot) const {
  if (joint_action >= joint_actions_.size() || robot >= num_robots())
    throw std::invalid_argument("GridModel::move_of: joint action or robot out of range");
  return static_cast<Move>(joint_actions_.component(joint_action, robot));
}

const std::vector<Cell>& GridModel::sample_footprint(std::size_t robot, Cell c) const {
  static const std::vector<Cell> kNone;
  assert(robot < num_robots() && c < map().num_cells());
  return sample_footprints_[robot].empty() ? kNone : sample_footprints_[robot][c];
}

const std::vector<Cell>& GridModel::habitability_footprint(std::size_t robot, Cell c) const {
  static const std::vector<Cell> kNone;
  assert(robot < num_robots() && c < map().num_cells());
  return habitability_footprints_[robot].empty() ? kNone : habitability_footprints_[robot][c];
}

GridBelief GridModel::initial_belief() const {
  const std::size_t n = map().num_cells();
  const auto size = static_cast<Eigen::Index>(n);
  GridBelief b;
  b.position.reserve(num_robots());
  for (const RobotSpec& r : params_.robots) {
    Eigen::VectorXd p = Eigen::VectorXd::Zero(size);
    p[r.start] = 1.0;
    b.position.push_back(std::move(p));
  }
  b.habitable = Eigen::VectorXd::Zero(size);
  b.sample = Eigen::VectorXd::Zero(size);
  std::size_t free = 0;
  for (Cell c = 0; c < n; ++c)
    if (!map().is_wall(c)) {
      b.habitable[c] = params_.habitability_prior;
      ++free;
    }
  for (const RobotSpec& r : params_.robots) b.habitable[r.start] = 1.0;
  const double uniform = 1.0 / static_cast<double>(free);  // free ≥ 1: the starts are free
  for (Cell c = 0; c < n; ++c)
    if (!map().is_wall(c)) b.sample[c] = uniform;
  return b;
}

void GridModel::predict_position(std::size_t robot,
                                 const Eigen::VectorXd& p,
                                 Move m,
                                 Eigen::VectorXd& out) const {
  const std::size_t n = map().num_cells();
  if (robot >= num_robots() || static_cast<std::size_t>(p.size()) != n)
    throw std::invalid_argument("GridModel::predict_position: robot or distribution size mismatch");
  out.setZero(p.size());
  for (Cell c = 0; c < n; ++c) {
    const double pc = p[c];
    if (pc == 0.0) continue;
    for (const CellProbability& e : map().motion(c, m)) out[e.cell] += pc * e.p;
  }
}

GridBelief GridModel::predict(const GridBelief& b, std::size_t joint_action) const {
  if (b.position.size() != num_robots())
    throw std::invalid_argument("GridModel::predict: belief has " +
                                std::to_string(b.position.size()) + " position factors, expected " +
                                std::to_string(num_robots()));
  GridBelief out;
  out.position.resize(num_robots());
  for (std::size_t i = 0; i < num_robots(); ++i)
    predict_position(i, b.position[i], move_of(joint_action, i), out.position[i]);
  out.habitable = b.habitable;
  out.sample = b.sample;
  return out;
}

double GridModel::position_likelihood(Cell reading, Cell x) const {
  assert(reading < map().num_cells() && x < map().num_cells());
  const std::span<const Cell> around = map().neighbours(x);
  if (around.empty()) return reading == x ? 1.0 : 0.0;
  const double acc = params_.position_accuracy;
  double l = reading == x ? acc : 0.0;
  if (std::binary_search(around.begin(), around.end(), reading))
    l += (1.0 - acc) / static_cast<double>(around.size());
  return l;
}

bool GridModel::footprint_matches(std::size_t robot, Cell x, const RobotObservation& z) const {
  assert(robot < num_robots() && x < map().num_cells());
  return same_cells(sample_footprint(robot, x), z.sample) &&
         same_cells(habitability_footprint(robot, x), z.habitability);
}

std::optional<Eigen::VectorXd> GridModel::update_position(std::size_t robot,
                                                          const Eigen::VectorXd& predicted,
                                                          const RobotObservation& z) const {
  const std::size_t n = map().num_cells();
  if (robot >= num_robots() || static_cast<std::size_t>(predicted.size()) != n)
    throw std::invalid_argument("GridModel::update_position: robot or distribution size mismatch");
  if (z.position_reading >= n)
    throw std::invalid_argument("GridModel::update: position reading " +
                                std::to_string(z.position_reading) + " of robot " +
                                params_.robots[robot].name + " is off the map");
  const Cell r = z.position_reading;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(predicted.size());
  if (map().is_wall(r)) return std::nullopt;  // the sensor only ever reports free cells
  // L(r | x) > 0 only for x = r or x a neighbour of r (the relation is symmetric on free cells).
  double total = 0.0;
  auto consider = [&](Cell x) {
    const double prior = predicted[x];
    if (prior == 0.0 || !footprint_matches(robot, x, z)) return;
    const double w = prior * position_likelihood(r, x);
    out[x] = w;
    total += w;
  };
  consider(r);
  for (const Cell x : map().neighbours(r)) consider(x);
  if (!(total > 0.0)) return std::nullopt;
  out /= total;
  return out;
}

std::optional<Eigen::VectorXd> GridModel::update_habitability(const Eigen::VectorXd& habitable,
                                                              const GridObservation& z) const {
  const std::size_t n = map().num_cells();
  if (static_cast<std::size_t>(habitable.size()) != n || z.robots.size() != num_robots())
    throw std::invalid_argument("GridModel::update_habitability: size mismatch");
  Eigen::VectorXd out = habitable;
  // Readings of one cell are independent given H_c, so applying them one at a time, each
  // normalised, is Bayes' rule on that cell's Bernoulli.
  for (std::size_t i = 0; i < num_robots(); ++i) {
    const RobotObservation& o = z.robots[i];
    if (o.habitability.empty()) continue;
    const std::optional<HabitabilitySensor>& sensor = params_.robots[i].habitability_sensor;
    if (!sensor)
      throw std::invalid_argument("GridModel::update: robot " + params_.robots[i].name +
                                  " has no habitability sensor but reports habitability");
    const double acc = sensor->accuracy;
    for (const CellReading& reading : o.habitability) {
      if (reading.cell >= n)
        throw std::invalid_argument("GridModel::update: habitability reading of cell " +
                                    std::to_string(reading.cell) + " is off the map");
      const double l1 = reading.positive ? acc : 1.0 - acc;  // L(reading | habitable)
      const double l0 = reading.positive ? 1.0 - acc : acc;  // L(reading | uninhabitable)
      const double h = out[reading.cell];
      const double evidence = h * l1 + (1.0 - h) * l0;
      if (!(evidence > 0.0)) return std::nullopt;
      out[reading.cell] = h * l1 / evidence;
    }
  }
  return out;
}

std::optional<Eigen::VectorXd> GridModel::update_sample(const Eigen::VectorXd& sample,
                                                        const GridObservation& z) const {
  const std::size_t n = map().num_cells();
  if (static_cast<std::size_t>(sample.size()) != n || z.robots.size() != num_robots())
    throw std::invalid_argument("GridModel::update_sample: size mismatch");
  // s'(c') ∝ s(c')·Π_readings L(reading | S = c'). Every reading not on c' sees "absent", so
  // the product is A·Π_{readings on c'} L_present/L_absent with A the all-absent product; zero
  // absent factors are counted instead of multiplied so the division never meets a zero.
  // ratio_[c'] holds Π_{on c'} L_present / Π_{nonzero absent on c'}; zeros_[c'] the zero count.
  std::vector<std::pair<Cell, double>> present;  // (cell, L_present)
  std::vector<std::pair<Cell, double>> absent;   // (cell, L_absent)
  std::size_t zero_absent = 0;
  for (std::size_t i = 0; i < num_robots(); ++i) {
    const RobotObservation& o = z.robots[i];
    if (o.sample.empty()) continue;
    const std::optional<SampleSensor>& sensor = params_.robots[i].sample_sensor;
    if (!sensor)
      throw std::invalid_argument("GridModel::update: robot " + params_.robots[i].name +
                                  " has no sample sensor but reports the sample");
    for (const CellReading& reading : o.sample) {
      if (reading.cell >= n)
        throw std::invalid_argument("GridModel::update: sample reading of cell " +
                                    std::to_string(reading.cell) + " is off the map");
      const double lp = reading.positive ? sensor->hit : 1.0 - sensor->hit;
      const double la = reading.positive ? sensor->false_alarm : 1.0 - sensor->false_alarm;
      present.emplace_back(reading.cell, lp);
      absent.emplace_back(reading.cell, la);
      if (la == 0.0) ++zero_absent;
    }
  }
  // no reading on c'
  Eigen::VectorXd weight = Eigen::VectorXd::Constant(sample.size(), zero_absent == 0 ? 1.0 : 0.0);
  if (!present.empty()) {
    // Group the readings by cell (several robots may read one cell).
    std::vector<std::size_t> order(present.size());
    for (std::size_t j = 0; j < order.size(); ++j) order[j] = j;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return present[a].first < present[b].first; });
    for (std::size_t g = 0; g < order.size();) {
      const Cell c = present[order[g]].first;
      double ratio = 1.0;
      std::size_t zeros = 0;
      std::size_t e = g;
      for (; e < order.size() && present[order[e]].first == c; ++e) {
        ratio *= present[order[e]].second;
        const double la = absent[order[e]].second;
        if (la == 0.0)
          ++zeros;
        else
          ratio /= la;
      }
      weight[c] = zeros == zero_absent ? ratio : 0.0;
      g = e;
    }
  }
  Eigen::VectorXd out = sample.cwiseProduct(weight);
  const double total = out.sum();
  if (!(total > 0.0)) return std::nullopt;
  out /= total;
  return out;
}

std::optional<GridBelief> GridModel::update(const GridBelief& b,
                                            std::size_t joint_action,
                                            const GridObservation& z) const {
  if (z.robots.size() != num_robots())
    throw std::invalid_argument("GridModel::update: observation has " +
                                std::to_string(z.robots.size()) + " robots, expected " +
                                std::to_string(num_robots()));
  if (joint_action >= joint_actions_.size())
    throw std::invalid_argument("GridModel::update: joint action " + std::to_string(joint_action) +
                                " out of range");
  for (std::size_t i = 0; i < num_robots(); ++i) {
    const RobotSpec& robot = params_.robots[i];
    if ((!robot.sample_sensor && !z.robots[i].sample.empty()) ||
        (!robot.habitability_sensor && !z.robots[i].habitability.empty()))
      throw std::invalid_argument("GridModel::update: robot " + robot.name +
                                  " reports readings of a sensor it does not have");
  }
  GridBelief post;
  post.position.resize(num_robots());
  Eigen::VectorXd predicted;
  for (std::size_t i = 0; i < num_robots(); ++i) {
    if (i >= b.position.size())
      throw std::invalid_argument("GridModel::update: belief has too few position factors");
    predict_position(i, b.position[i], move_of(joint_action, i), predicted);
    std::optional<Eigen::VectorXd> p = update_position(i, predicted, z.robots[i]);
    if (!p) return std::nullopt;
    post.position[i] = std::move(*p);
  }
  std::optional<Eigen::VectorXd> hab = update_habitability(b.habitable, z);
  if (!hab) return std::nullopt;
  std::optional<Eigen::VectorXd> sample = update_sample(b.sample, z);
  if (!sample) return std::nullopt;
  post.habitable = std::move(*hab);
  post.sample = std::move(*sample);
  return post;
}

double GridModel::habitable_probability(const GridBelief& b, std::size_t robot) const {
  if (robot >= b.position.size() || b.position[robot].size() != b.habitable.size())
    throw std::invalid_argument("GridModel::habitable_probability: robot or belief size mismatch");
  return b.position[robot].dot(b.habitable);
}

double GridModel::h(const GridBelief& b, std::size_t robot) const {
  return habitable_probability(b, robot) - params_.safety_threshold;
}

std::vector<Cell> nonzero_cells(const Eigen::VectorXd& p) {
  std::vector<Cell> cells;
  for (Eigen::Index c = 0; c < p.size(); ++c)
    if (p[c] != 0.0) cells.push_back(static_cast<Cell>(c));
  return cells;
}

const std::vector<Cell>& SparsePrediction::predict(const GridMap& map,
                                                   const std::vector<Cell>& support,
                                                   const Eigen::VectorXd& p,
                                                   Move m) {
  for (const Cell c : reached_) {
    value_[c] = 0.0;
    touched_[c] = 0;
  }
  reached_.clear();
  for (const Cell c : support)
    for (const CellProbability& e : map.motion(c, m)) {
      value_[e.cell] += p[c] * e.p;
      if (!touched_[e.cell]) {
        touched_[e.cell] = 1;
        reached_.push_back(e.cell);
      }
    }
  std::sort(reached_.begin(), reached_.end());
  return reached_;
}

std::vector<std::vector<double>> GridModel::robot_rewards(const GridBelief& b) const {
  const std::size_t n = map().num_cells();
  bool fits = b.position.size() == num_robots() &&
              static_cast<std::size_t>(b.habitable.size()) == n &&
              static_cast<std::size_t>(b.sample.size()) == n;
  for (const Eigen::VectorXd& p : b.position)
    fits = fits && static_cast<std::size_t>(p.size()) == n;
  if (!fits) throw std::invalid_argument("GridModel::robot_rewards: belief size mismatch");
  const RewardWeights& w = params_.rewards;

  // Per-cell terms shared by every robot and move, computed where a footprint first reads them.
  constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> hab_entropy(n, kUnknown);
  std::vector<double> sample_entropy(n, kUnknown);
  const auto entropy_at = [](std::vector<double>& memo, const Eigen::VectorXd& p, Cell c) {
    if (std::isnan(memo[c])) memo[c] = entropy2(p[c]);
    return memo[c];
  };
  std::vector<int> dist;
  Cell best = 0;
  if (!params_.carriers().empty()) {
    for (Cell c = 1; c < n; ++c)
      if (b.sample[c] > b.sample[best]) best = c;  // strict: ties keep the lowest index
    dist = map().distances_from(best, [this](Cell c) { return !map().is_wall(c); });
  }
  const double unreachable = static_cast<double>(n);

  // value[i][m]: robot i's share of r(b, a) when it makes move m.
  std::vector<std::vector<double>> value(num_robots(), std::vector<double>(kNumMoves));
  SparsePrediction predicted(n);
  for (std::size_t i = 0; i < num_robots(); ++i) {
    const RobotSpec& robot = params_.robots[i];
    const std::vector<Cell> support = nonzero_cells(b.position[i]);
    // What the robot reads from a cell, summed once per cell: the moves' landing cells overlap
    // (a few dozen cells; a wider belief's beyond kReadMemo are summed each time).
    constexpr std::size_t kReadMemo = 64;
    std::vector<std::pair<Cell, double>> read_at;
    const auto info_at = [&](Cell x) {
      for (const auto& [cell, info] : read_at)
        if (cell == x) return info;
      double info = 0.0;
      if (robot.habitability_sensor)
        for (const Cell c : habitability_footprint(i, x))
          info += w.habitability_information * entropy_at(hab_entropy, b.habitable, c);
      if (robot.sample_sensor)
        for (const Cell c : sample_footprint(i, x))
          info += w.sample_information * entropy_at(sample_entropy, b.sample, c);
      if (read_at.size() < kReadMemo) read_at.emplace_back(x, info);
      return info;
    };
    for (std::size_t mi = 0; mi < kNumMoves; ++mi) {
      double v = 0.0;
      for (const Cell x : predicted.predict(map(), support, b.position[i], static_cast<Move>(mi))) {
        const double p = predicted.value(x);
        if (p == 0.0) continue;
        if (robot.role == RobotRole::kCarrier) {
          const double d = dist[x] < 0 ? unreachable : static_cast<double>(dist[x]);
          v += p * (w.carrier_sample * b.sample[x] - w.carrier_danger * (1.0 - b.habitable[x]) -
                    w.carrier_progress * d);
        } else {
          v += p * info_at(x);
        }
      }
      value[i][mi] = v;
    }
  }
  return value;
}

Eigen::VectorXd GridModel::expected_rewards(const GridBelief& b) const {
  const std::vector<std::vector<double>> value = robot_rewards(b);
  Eigen::VectorXd rewards(static_cast<Eigen::Index>(joint_actions_.size()));
  for (std::size_t a = 0; a < joint_actions_.size(); ++a)
    rewards[static_cast<Eigen::Index>(a)] = joint_reward(value, joint_actions_, a);
  return rewards;
}

std::vector<Cell> GridModel::move(const std::vector<Cell>& positions,
                                  std::size_t joint_action,
                                  std::mt19937_64& rng) const {
  if (positions.size() != num_robots() || joint_action >= joint_actions_.size())
    throw std::invalid_argument("GridModel::move: positions or joint action out of range");
  std::vector<Cell> out(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (positions[i] >= map().num_cells() || map().is_wall(positions[i]))
      throw std::invalid_argument("GridModel::move: robot " + params_.robots[i].name +
                                  " is not on a free cell");
    const std::span<const CellProbability> outcomes =
        map().motion(positions[i], move_of(joint_action, i));
    const double u = uniform01(rng);
    double cumulative = 0.0;
    out[i] = outcomes.back().cell;  // rounding of the cumulative sum cannot fall off the end
    for (const CellProbability& e : outcomes) {
      cumulative += e.p;
      if (u < cumulative) {
        out[i] = e.cell;
        break;
      }
    }
  }
  return out;
}

GridObservation GridModel::sense(const std::vector<Cell>& positions,
                                 const GridWorld& world,
                                 std::mt19937_64& rng) const {
  const std::size_t n = map().num_cells();
  if (positions.size() != num_robots() || world.habitable.size() != n || world.sample >= n)
    throw std::invalid_argument("GridModel::sense: positions or world do not fit the map");
  GridObservation z;
  z.robots.resize(num_robots());
  for (std::size_t i = 0; i < num_robots(); ++i) {
    const Cell x = positions[i];
    if (x >= n || map().is_wall(x))
      throw std::invalid_argument("GridModel::sense: robot " + params_.robots[i].name +
                                  " is not on a free cell");
    RobotObservation& o = z.robots[i];
    const std::span<const Cell> around = map().neighbours(x);
    o.position_reading = x;
    if (uniform01(rng) >= params_.position_accuracy && !around.empty())
      o.position_reading = around[uniform_index(rng, around.size())];
    if (const auto& s = params_.robots[i].sample_sensor) {
      for (const Cell c : sample_footprint(i, x)) {
        const double p_positive = c == world.sample ? s->hit : s->false_alarm;
        o.sample.push_back({c, uniform01(rng) < p_positive});
      }
    }
    if (const auto& s = params_.robots[i].habitability_sensor) {
      for (const Cell c : habitability_footprint(i, x)) {
        const bool correct = uniform01(rng) < s->accuracy;
        const bool truth = world.habitable[c];
        o.habitability.push_back({c, correct ? truth : !truth});
      }
    }
  }
  return z;
}

}  // namespace beliefguard::grid
