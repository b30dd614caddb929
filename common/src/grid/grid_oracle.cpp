// GridOracle: h_k(b⁺) for every joint action under the three lookaheads, computed from the
// factors and only over the robots each value depends on (never 125 full predictions or updates).
#include "beliefguard/grid/grid_oracle.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace beliefguard::grid {
namespace {

using Mask = std::uint32_t;  // over a carrier reading's cells: at most 9 (r and its neighbours)

void check_belief(const GridModel& model, const GridBelief& b, const char* what) {
  const auto n = static_cast<Eigen::Index>(model.map().num_cells());
  bool ok =
      b.position.size() == model.num_robots() && b.habitable.size() == n && b.sample.size() == n;
  for (const Eigen::VectorXd& p : b.position) ok = ok && p.size() == n;
  if (!ok)
    throw std::invalid_argument(std::string("GridOracle: ") + what + " does not fit the model");
}

// Keeps the inclusion-maximal masks: covering more cells only lowers the worst case (each extra
// "uninhabitable" reading multiplies the odds by ≤ 1), so a subset mask is never the minimiser.
std::vector<Mask> maximal(std::vector<Mask> masks) {
  std::sort(masks.begin(), masks.end());
  masks.erase(std::unique(masks.begin(), masks.end()), masks.end());
  std::vector<Mask> out;
  for (const Mask m : masks) {
    bool dominated = false;
    for (const Mask o : masks)
      if (o != m && (o & m) == m) {
        dominated = true;
        break;
      }
    if (!dominated) out.push_back(m);
  }
  return out;
}

// min over readings with positive likelihood of P(H = 1 | readings), given the prior h and the
// product over the covering sensors of min(acc, 1−acc) (lo) and max(acc, 1−acc) (hi): each
// reading independently takes the value that favours "uninhabitable" most.
double habitable_min(double h, double lo, double hi) {
  if (h <= 0.0) return 0.0;
  if (h >= 1.0) return 1.0;  // every feasible reading leaves a certain cell certain
  return h * lo / (h * lo + (1.0 - h) * hi);
}

}  // namespace

GridOracle::GridOracle(const GridModel& model,
                       Lookahead lookahead,
                       const GridBelief& belief,
                       const PreviousGridStep* previous)
    : model_(model),
      lookahead_(lookahead),
      belief_(belief),
      previous_(previous),
      carriers_(model.params().carriers()) {
  check_belief(model_, belief_, "belief");
  rewards_ = model_.expected_rewards(belief_);
  const bool use_previous = lookahead_ == Lookahead::kPaper && previous_ != nullptr;
  if (use_previous) {
    check_belief(model_, previous_->belief, "previous belief");
    if (previous_->observation.robots.size() != model_.num_robots())
      throw std::invalid_argument("GridOracle: previous observation has " +
                                  std::to_string(previous_->observation.robots.size()) +
                                  " robots, expected " + std::to_string(model_.num_robots()));
  }
  const GridBelief& judged = use_previous ? previous_->belief : belief_;
  for (const std::size_t k : carriers_) h_now_.push_back(model_.h(judged, k));

  key_robots_.resize(carriers_.size());
  table_.resize(carriers_.size());
  if (use_previous) {
    build_paper();
    return;
  }
  for (std::size_t k = 0; k < carriers_.size(); ++k) {
    if (lookahead_ == Lookahead::kWorstCase)
      build_worst_case(k);
    else
      build_predicted(k);  // also `paper` before the first observation (docs/design.md §1)
  }
}

std::size_t GridOracle::num_actions() const { return model_.joint_actions().size(); }
std::size_t GridOracle::num_constraints() const { return carriers_.size(); }

std::string GridOracle::constraint_name(std::size_t k) const {
  assert(k < carriers_.size());
  const std::string& name = model_.params().robots[carriers_[k]].name;
  return name.empty() ? std::to_string(carriers_[k]) : name;
}

double GridOracle::reward(std::size_t a) const {
  assert(a < num_actions());
  return rewards_[static_cast<Eigen::Index>(a)];
}

double GridOracle::h(std::size_t k) const {
  assert(k < h_now_.size());
  return h_now_[k];
}

std::optional<double> GridOracle::h_next(std::size_t a, std::size_t k) const {
  assert(a < num_actions() && k < table_.size());
  return table_[k][key_of(a, k)];
}

std::size_t GridOracle::key_of(std::size_t a, std::size_t k) const {
  std::size_t key = 0;
  for (const std::size_t robot : key_robots_[k])
    key = key * kNumMoves + model_.joint_actions().component(a, robot);
  return key;
}

void GridOracle::build_predicted(std::size_t k) {
  // h_k(Tᵀ_a b) = Σ_x (Tᵀ_{m_k} p_k)(x)·habitable(x): only carrier k's own move matters.
  const std::size_t robot = carriers_[k];
  key_robots_[k] = {robot};
  table_[k].resize(kNumMoves);
  Eigen::VectorXd predicted;
  for (std::size_t m = 0; m < kNumMoves; ++m) {
    model_.predict_position(robot, belief_.position[robot], static_cast<Move>(m), predicted);
    table_[k][m] = predicted.dot(belief_.habitable) - model_.params().safety_threshold;
  }
}

void GridOracle::build_paper() {
  // update(b^{t−1}, a, z^t) factor by factor: habitability and sample do not depend on a; a
  // robot's position factor depends on its own move only. So 5 updates per robot, not 5^n.
  const GridBelief& before = previous_->belief;
  const GridObservation& z = previous_->observation;
  const std::size_t n = model_.num_robots();
  const std::optional<Eigen::VectorXd> hab = model_.update_habitability(before.habitable, z);
  const bool static_ok = hab.has_value() && model_.update_sample(before.sample, z).has_value();
  std::vector<std::vector<std::optional<Eigen::VectorXd>>> posterior(n);
  Eigen::VectorXd predicted;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t m = 0; m < kNumMoves; ++m) {
      model_.predict_position(i, before.position[i], static_cast<Move>(m), predicted);
      posterior[i].push_back(model_.update_position(i, predicted, z.robots[i]));
    }
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  const JointSpace& joint = model_.joint_actions();
  for (std::size_t k = 0; k < carriers_.size(); ++k) {
    key_robots_[k] = all;  // key = joint action
    table_[k].assign(joint.size(), std::nullopt);
    if (!static_ok) continue;
    std::vector<std::optional<double>> own(kNumMoves);
    for (std::size_t m = 0; m < kNumMoves; ++m)
      if (const auto& p = posterior[carriers_[k]][m])
        own[m] = p->dot(*hab) - model_.params().safety_threshold;
    for (std::size_t a = 0; a < joint.size(); ++a) {
      bool possible = true;
      for (std::size_t i = 0; i < n && possible; ++i)
        possible = posterior[i][joint.component(a, i)].has_value();
      if (possible) table_[k][a] = own[joint.component(a, carriers_[k])];
    }
  }
}

void GridOracle::build_worst_case(std::size_t k) {
  // h_k(update(b, a, z)) = Σ_x w(x)·hab_post(x) − threshold, where w is carrier k's position
  // posterior (a function of its reading r and, if it senses, of its footprint) and hab_post(x)
  // depends only on the readings of x — which exist only where a habitability footprint covers x.
  // Every joint z with positive likelihood is a choice of: carrier k's (r, footprint); a landing
  // cell in the predicted support of each other habitability-sensing robot (its footprint is in
  // z; some position reading is consistent with it); the habitability readings, independent per
  // cell. The other parts of z (other position readings, sample detections) do not enter h_k and
  // always have some positive-likelihood value. For fixed footprints the minimum separates per
  // cell: each covering sensor reads the value that lowers the posterior most.
  const GridParams& params = model_.params();
  const GridMap& map = model_.map();
  const std::size_t carrier = carriers_[k];
  const double threshold = params.safety_threshold;

  std::vector<std::size_t> sensing;  // other robots with a habitability sensor
  for (std::size_t i = 0; i < model_.num_robots(); ++i)
    if (i != carrier && params.robots[i].habitability_sensor) sensing.push_back(i);
  std::vector<std::size_t>& key_robots = key_robots_[k];
  key_robots = sensing;
  key_robots.insert(std::lower_bound(key_robots.begin(), key_robots.end(), carrier), carrier);
  const std::size_t carrier_slot = static_cast<std::size_t>(
      std::find(key_robots.begin(), key_robots.end(), carrier) - key_robots.begin());

  // Per sensing robot: the odds factors of its worst reading, and its landing cells per move.
  const std::size_t s = sensing.size();
  std::vector<double> lo(s);
  std::vector<double> hi(s);
  std::vector<std::array<std::vector<Cell>, kNumMoves>> landing(s);
  Eigen::VectorXd predicted;
  for (std::size_t j = 0; j < s; ++j) {
    const double acc = params.robots[sensing[j]].habitability_sensor->accuracy;
    lo[j] = std::min(acc, 1.0 - acc);
    hi[j] = std::max(acc, 1.0 - acc);
    for (std::size_t m = 0; m < kNumMoves; ++m) {
      model_.predict_position(sensing[j], belief_.position[sensing[j]], static_cast<Move>(m),
                              predicted);
      for (Cell c = 0; c < map.num_cells(); ++c)
        if (predicted[c] > 0.0) landing[j][m].push_back(c);
    }
  }
  double own_lo = 1.0;
  double own_hi = 1.0;
  if (const auto& sensor = params.robots[carrier].habitability_sensor) {
    own_lo = std::min(sensor->accuracy, 1.0 - sensor->accuracy);
    own_hi = std::max(sensor->accuracy, 1.0 - sensor->accuracy);
  }

  std::size_t others = 1;  // mixed radix over the sensing robots' moves
  for (std::size_t j = 0; j < s; ++j) others *= kNumMoves;
  std::size_t table_size = others * kNumMoves;
  table_[k].assign(table_size, std::nullopt);

  // Per carrier move, per (reading, footprint) class: minimise over the sensing robots' moves.
  const std::vector<std::size_t> radices(key_robots.size(), kNumMoves);
  const JointSpace keys(radices);
  std::vector<std::size_t> parts(key_robots.size());
  std::vector<char> seen(map.num_cells(), 0);
  std::vector<Cell> readings;
  std::vector<Cell> cells;
  std::vector<double> w;
  std::vector<std::vector<Mask>> masks(s * kNumMoves);
  std::vector<double> worst(others);
  std::vector<std::size_t> pick(s);

  for (std::size_t mk = 0; mk < kNumMoves; ++mk) {
    model_.predict_position(carrier, belief_.position[carrier], static_cast<Move>(mk), predicted);
    // Readings with positive predicted likelihood: a support cell or one of its neighbours.
    readings.clear();
    for (Cell x = 0; x < map.num_cells(); ++x) {
      if (!(predicted[x] > 0.0)) continue;
      auto mark = [&](Cell r) {
        if (!seen[r]) {
          seen[r] = 1;
          readings.push_back(r);
        }
      };
      mark(x);
      for (const Cell nb : map.neighbours(x)) mark(nb);
    }
    for (const Cell r : readings) seen[r] = 0;
    std::fill(worst.begin(), worst.end(), std::numeric_limits<double>::infinity());

    for (const Cell r : readings) {
      // Candidate carrier cells for this reading, then one class per distinct footprint.
      std::vector<Cell> candidates;
      auto consider = [&](Cell x) {
        if (predicted[x] > 0.0 && model_.position_likelihood(r, x) > 0.0) candidates.push_back(x);
      };
      consider(r);
      for (const Cell nb : map.neighbours(r)) consider(nb);
      std::vector<char> used(candidates.size(), 0);
      for (std::size_t first = 0; first < candidates.size(); ++first) {
        if (used[first]) continue;
        const Cell rep = candidates[first];
        cells.clear();
        w.clear();
        double total = 0.0;
        for (std::size_t c = first; c < candidates.size(); ++c) {
          const Cell x = candidates[c];
          if (used[c] ||
              model_.sample_footprint(carrier, x) != model_.sample_footprint(carrier, rep) ||
              model_.habitability_footprint(carrier, x) !=
                  model_.habitability_footprint(carrier, rep))
            continue;
          used[c] = 1;
          const double p = predicted[x] * model_.position_likelihood(r, x);
          cells.push_back(x);
          w.push_back(p);
          total += p;
        }
        assert(total > 0.0 && cells.size() <= 32);
        double base = 0.0;
        bool uncertain = false;
        for (std::size_t c = 0; c < cells.size(); ++c) {
          w[c] /= total;
          const double hab = belief_.habitable[cells[c]];
          base += w[c] * hab;
          uncertain = uncertain || (hab > 0.0 && hab < 1.0);
        }
        // Cells the carrier's own habitability sensor reads (the same for the whole class).
        Mask own = 0;
        const std::vector<Cell>& own_fp = model_.habitability_footprint(carrier, rep);
        for (std::size_t c = 0; c < cells.size(); ++c)
          if (std::binary_search(own_fp.begin(), own_fp.end(), cells[c])) own |= Mask{1} << c;

        auto value = [&](const std::vector<Mask>& chosen) {
          double v = 0.0;
          for (std::size_t c = 0; c < cells.size(); ++c) {
            const Mask bit = Mask{1} << c;
            double l = (own & bit) ? own_lo : 1.0;
            double hgh = (own & bit) ? own_hi : 1.0;
            for (std::size_t j = 0; j < s; ++j)
              if (chosen[j] & bit) {
                l *= lo[j];
                hgh *= hi[j];
              }
            v += w[c] * habitable_min(belief_.habitable[cells[c]], l, hgh);
          }
          return v;
        };

        if (!uncertain || s == 0) {
          // Nothing to lower (or only the carrier's own, fixed, coverage).
          const double v = uncertain ? value(std::vector<Mask>(s, 0)) : base;
          for (double& x : worst) x = std::min(x, v);
          continue;
        }
        for (std::size_t j = 0; j < s; ++j)
          for (std::size_t m = 0; m < kNumMoves; ++m) {
            std::vector<Mask> found;
            found.reserve(landing[j][m].size());
            for (const Cell l : landing[j][m]) {
              const std::vector<Cell>& fp = model_.habitability_footprint(sensing[j], l);
              Mask mask = 0;
              for (std::size_t c = 0; c < cells.size(); ++c)
                if (std::binary_search(fp.begin(), fp.end(), cells[c])) mask |= Mask{1} << c;
              found.push_back(mask);
            }
            masks[j * kNumMoves + m] = maximal(std::move(found));
          }
        std::vector<Mask> chosen(s);
        for (std::size_t o = 0; o < others; ++o) {
          // o: the sensing robots' moves, first most significant.
          std::size_t rest = o;
          for (std::size_t j = s; j-- > 0;) {
            pick[j] = rest % kNumMoves;
            rest /= kNumMoves;
          }
          // Odometer over one maximal mask per sensing robot.
          std::vector<std::size_t> at(s, 0);
          double best = std::numeric_limits<double>::infinity();
          for (;;) {
            for (std::size_t j = 0; j < s; ++j) chosen[j] = masks[j * kNumMoves + pick[j]][at[j]];
            best = std::min(best, value(chosen));
            std::size_t j = s;
            while (j-- > 0) {
              if (++at[j] < masks[j * kNumMoves + pick[j]].size()) break;
              at[j] = 0;
            }
            if (j == static_cast<std::size_t>(-1)) break;
          }
          worst[o] = std::min(worst[o], best);
        }
      }
    }

    for (std::size_t o = 0; o < others; ++o) {
      if (worst[o] == std::numeric_limits<double>::infinity()) continue;  // no feasible z
      std::size_t rest = o;
      std::size_t slot = key_robots.size();
      while (slot-- > 0) {
        if (slot == carrier_slot) {
          parts[slot] = mk;
          continue;
        }
        parts[slot] = rest % kNumMoves;
        rest /= kNumMoves;
      }
      table_[k][keys.compose(parts)] = worst[o] - threshold;
    }
  }
}

}  // namespace beliefguard::grid
