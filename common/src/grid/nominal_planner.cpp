// The nominal planner: breadth-first paths on the map, believed positions taken as the most likely
// cell (perfect motion), one target per robot. Every choice breaks ties by distance, then by the
// lowest cell index and the move order north, south, east, west, so the plan is deterministic.
#include "beliefguard/grid/nominal_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>

namespace beliefguard::grid {
namespace {

constexpr Move kMoves[] = {Move::kNorth, Move::kSouth, Move::kEast, Move::kWest};

Cell most_likely(const Eigen::VectorXd& p) {
  Eigen::Index best = 0;
  p.maxCoeff(&best);  // first maximum: the lowest index
  return static_cast<Cell>(best);
}

double binary_entropy(double p) {
  if (!(p > 0.0 && p < 1.0)) return 0.0;
  return -(p * std::log2(p) + (1.0 - p) * std::log2(1.0 - p));
}

// The first move (in kMoves order) from `from` that shortens its distance to `to` over free cells;
// stay when already there or when `to` is unreachable. The search from `to` stops once it reaches
// `from`: breadth first, every cell one step nearer has its distance by then.
Move step_toward(const GridMap& map, Cell to, Cell from) {
  if (from == to || map.is_wall(to)) return Move::kStay;
  std::vector<int> dist(map.num_cells(), -1);
  std::vector<Cell> queue{to};
  dist[to] = 0;
  for (std::size_t head = 0; head < queue.size() && dist[from] < 0; ++head) {
    const Cell c = queue[head];
    for (Move m : kMoves) {
      const Cell n = map.target(c, m);
      if (n == c || dist[n] >= 0) continue;
      dist[n] = dist[c] + 1;
      queue.push_back(n);
    }
  }
  if (dist[from] <= 0) return Move::kStay;
  for (Move m : kMoves) {
    const Cell n = map.target(from, m);
    if (n != from && dist[n] == dist[from] - 1) return m;
  }
  return Move::kStay;
}

// The 3×3 block around c (free cells), c first, then the 4-neighbours, then the diagonals: the
// cells where a move aimed at c can land. The free 4-neighbours are the neighbours one step away.
template <typename Visit>
void for_each_landing_cell(const GridMap& map, Cell c, Visit visit) {
  visit(c);
  for (Move m : kMoves)
    if (const Cell n = map.target(c, m); n != c) visit(n);
  for (Cell n : map.neighbours(c))
    if (map.x(n) != map.x(c) && map.y(n) != map.y(c)) visit(n);
}

std::vector<Cell> landing_ring(const GridMap& map, Cell c) {
  std::vector<Cell> out;
  for_each_landing_cell(map, c, [&](Cell l) { out.push_back(l); });
  return out;
}

// The cell a carrier at the origin of `dist` heads for: the most likely reachable sample cell,
// nearest among equals.
std::optional<Cell> sample_target(const GridBelief& b, const std::vector<int>& dist) {
  std::optional<Cell> target;
  for (Cell c = 0; c < dist.size(); ++c) {
    if (dist[c] < 0) continue;
    if (!target || b.sample[c] > b.sample[*target] ||
        (b.sample[c] == b.sample[*target] && dist[c] < dist[*target]))
      target = c;
  }
  return target;
}

// Among the shortest paths from `pos` to `target` (`dist` from pos), the one whose landing cells
// are least likely uninhabitable: still optimal under perfect motion, and it spares the filter
// needless vetoes. The path leaves out pos and ends at target.
std::vector<Cell> least_risk_path(
    const GridMap& map, const GridBelief& b, Cell pos, Cell target, const std::vector<int>& dist) {
  // risk[c]: the least summed ring risk of a shortest path from pos to c, layer by layer of
  // distance (a layer reads only the one before), up to the target's: no cell further is on a
  // shortest path to it.
  const int last = dist[target];
  std::vector<std::uint32_t> layer_start(static_cast<std::size_t>(last) + 2, 0);
  for (const int d : dist)
    if (d >= 0 && d <= last) ++layer_start[static_cast<std::size_t>(d) + 1];
  for (std::size_t d = 1; d < layer_start.size(); ++d) layer_start[d] += layer_start[d - 1];
  std::vector<Cell> order(layer_start.back());
  for (Cell c = 0; c < dist.size(); ++c)
    if (dist[c] >= 0 && dist[c] <= last)
      order[layer_start[static_cast<std::size_t>(dist[c])]++] = c;
  std::vector<double> risk(dist.size(), std::numeric_limits<double>::infinity());
  for (Cell c : order) {
    if (c == pos) {
      risk[c] = 0.0;
      continue;
    }
    double ring = 0.0;
    for_each_landing_cell(map, c, [&](Cell l) { ring += 1.0 - b.habitable[l]; });
    for (Move m : kMoves) {
      const Cell prev = map.target(c, m);
      if (prev != c && dist[prev] == dist[c] - 1) risk[c] = std::min(risk[c], risk[prev] + ring);
    }
  }
  std::vector<Cell> path{target};
  for (Cell cur = target; dist[cur] > 1;) {
    std::optional<Cell> best;
    for (Move m : kMoves) {
      const Cell prev = map.target(cur, m);
      if (prev != cur && dist[prev] == dist[cur] - 1 && (!best || risk[prev] < risk[*best]))
        best = prev;
    }
    cur = *best;  // a breadth-first distance always has a predecessor
    path.push_back(cur);
  }
  std::reverse(path.begin(), path.end());
  return path;
}

// The move from `from` onto the neighbouring cell `to`.
Move move_onto(const GridMap& map, Cell from, Cell to) {
  for (Move m : kMoves)
    if (map.target(from, m) == to) return m;
  return Move::kStay;
}

}  // namespace

NominalPlanner::NominalPlanner(const GridModel& model, NominalPlannerOptions options)
    : model_(model), options_(options) {
  if (!(options_.passable_probability >= 0.0 && options_.passable_probability <= 1.0))
    throw std::invalid_argument("NominalPlanner: passable_probability must be in [0, 1]");
  if (!(options_.sample_confidence >= 0.0 && options_.sample_confidence <= 1.0))
    throw std::invalid_argument("NominalPlanner: sample_confidence must be in [0, 1]");
  if (!(options_.distance_cost >= 0.0) || !std::isfinite(options_.distance_cost))
    throw std::invalid_argument("NominalPlanner: distance_cost must be finite and >= 0");
  if (!(options_.known_margin >= 0.0 && options_.known_margin < 0.5))
    throw std::invalid_argument("NominalPlanner: known_margin must be in [0, 0.5)");
  for (const RobotSpec& r : model_.params().robots) {
    const double habitability_info =
        r.habitability_sensor ? std::abs(2.0 * r.habitability_sensor->accuracy - 1.0) : -1.0;
    const double sample_info =
        r.sample_sensor ? r.sample_sensor->hit - r.sample_sensor->false_alarm : -1.0;
    tasks_.push_back(habitability_info > sample_info ? ScoutTask::kScoutPath
                                                     : ScoutTask::kExploreSample);
  }
}

NominalPlan NominalPlanner::plan(const GridBelief& b) const {
  const std::size_t n = model_.num_robots();
  NominalPlan plan;
  plan.believed.resize(n);
  plan.targets.resize(n);
  plan.carrier_paths.resize(n);
  std::vector<Move> moves(n, Move::kStay);
  for (std::size_t i = 0; i < n; ++i) {
    plan.believed[i] = most_likely(b.position[i]);
    plan.targets[i] = plan.believed[i];
  }
  plan_carriers(b, plan, moves);
  std::vector<bool> taken(model_.map().num_cells(), false);  // one robot per target
  plan_path_scouts(b, plan, moves, taken);
  plan_sample_explorers(b, plan, moves, taken);
  std::vector<std::size_t> parts(n);
  for (std::size_t i = 0; i < n; ++i) parts[i] = static_cast<std::size_t>(moves[i]);
  plan.joint_action = model_.joint_actions().compose(parts);
  return plan;
}

// Carriers: the least risky shortest path over passable cells to the most likely reachable sample
// cell, once that cell is likely enough to be worth the trip.
void NominalPlanner::plan_carriers(const GridBelief& b,
                                   NominalPlan& plan,
                                   std::vector<Move>& moves) const {
  const GridMap& map = model_.map();
  const auto passable = [&](Cell c) { return b.habitable[c] >= options_.passable_probability; };
  for (std::size_t k : model_.params().carriers()) {
    const Cell pos = plan.believed[k];
    const std::vector<int> dist = map.distances_from(pos, passable);
    const std::optional<Cell> target = sample_target(b, dist);
    if (!target || b.sample[*target] < options_.sample_confidence || *target == pos) continue;
    std::vector<Cell> path = least_risk_path(map, b, pos, *target, dist);
    moves[k] = move_onto(map, pos, path.front());
    plan.targets[k] = *target;
    plan.carrier_paths[k] = std::move(path);
  }
}

// Path scouts: the first cell of unknown habitability where a carrier's next moves can land, else
// the unknown cell nearest to the carrier, so the known-safe region grows around it. Path scout j
// serves carrier j mod #carriers first, and avoids what the path scouts before it will read, so a
// team's scouts spread over the ground ahead of every carrier.
void NominalPlanner::plan_path_scouts(const GridBelief& b,
                                      NominalPlan& plan,
                                      std::vector<Move>& moves,
                                      std::vector<bool>& taken) const {
  const GridMap& map = model_.map();
  const std::size_t n = model_.num_robots();
  const auto any_cell = [](Cell) { return true; };
  std::vector<bool> covered(map.num_cells(), false);  // read by an earlier path scout's target
  const auto open = [&](Cell c) {
    return !taken[c] && !covered[c] && b.habitable[c] > options_.known_margin &&
           b.habitable[c] < 1.0 - options_.known_margin;
  };
  const std::vector<std::size_t> carriers = model_.params().carriers();
  std::size_t served = 0;  // path scouts planned so far
  for (std::size_t i = 0; i < n; ++i) {
    if (model_.params().robots[i].role != RobotRole::kScout || tasks_[i] != ScoutTask::kScoutPath)
      continue;
    std::optional<Cell> target;
    for (std::size_t t = 0; t < carriers.size() && !target; ++t)
      for (Cell p : plan.carrier_paths[carriers[(served + t) % carriers.size()]]) {
        const std::vector<Cell> ring = landing_ring(map, p);
        if (const auto it = std::find_if(ring.begin(), ring.end(), open); it != ring.end()) {
          target = *it;
          break;
        }
      }
    if (!target && !carriers.empty()) {
      const std::vector<int> from_carrier =
          map.distances_from(plan.believed[carriers[served % carriers.size()]], any_cell);
      for (Cell c = 0; c < map.num_cells(); ++c)
        if (from_carrier[c] >= 0 && open(c) && (!target || from_carrier[c] < from_carrier[*target]))
          target = c;
    }
    ++served;
    if (!target) continue;
    taken[*target] = true;
    for (const Cell c : model_.habitability_footprint(i, *target)) covered[c] = true;
    plan.targets[i] = *target;
    const std::vector<Cell>& sensed = model_.habitability_footprint(i, plan.believed[i]);
    if (std::find(sensed.begin(), sensed.end(), *target) != sensed.end()) continue;  // sensing it
    moves[i] = step_toward(map, *target, plan.believed[i]);
  }
}

// Sample explorers: the footprint whose "sample in here" is most uncertain (binary entropy of its
// mass, leaving out what the explorers before it will read), less a cost per step of distance.
void NominalPlanner::plan_sample_explorers(const GridBelief& b,
                                           NominalPlan& plan,
                                           std::vector<Move>& moves,
                                           std::vector<bool>& taken) const {
  const GridMap& map = model_.map();
  const auto any_cell = [](Cell) { return true; };
  std::vector<bool> covered(map.num_cells(), false);  // read at an earlier explorer's target
  for (std::size_t i = 0; i < model_.num_robots(); ++i) {
    const RobotSpec& robot = model_.params().robots[i];
    if (robot.role != RobotRole::kScout || tasks_[i] != ScoutTask::kExploreSample ||
        !robot.sample_sensor)
      continue;
    const std::vector<int> dist = map.distances_from(plan.believed[i], any_cell);
    std::optional<Cell> target;
    double best = -std::numeric_limits<double>::infinity();
    for (Cell c = 0; c < map.num_cells(); ++c) {
      if (dist[c] < 0 || taken[c]) continue;
      double mass = 0.0;
      for (Cell f : model_.sample_footprint(i, c))
        if (!covered[f]) mass += b.sample[f];
      const double score = binary_entropy(std::min(mass, 1.0)) - options_.distance_cost * dist[c];
      if (!target || score > best || (score == best && dist[c] < dist[*target])) {
        target = c;
        best = score;
      }
    }
    if (!target) continue;
    taken[*target] = true;
    for (const Cell f : model_.sample_footprint(i, *target)) covered[f] = true;
    plan.targets[i] = *target;
    moves[i] = step_toward(map, *target, plan.believed[i]);
  }
}

}  // namespace beliefguard::grid
