// GridOracle: h_k(b⁺) for every joint action under the three lookaheads, computed from the
// factors and only over the robots each value depends on (never 125 full predictions or updates).
#include "beliefguard/grid/grid_oracle.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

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

/// The odds factors of a sensor's reading that favours "uninhabitable" most: min(acc, 1−acc) and
/// max(acc, 1−acc). A robot without the sensor reads nothing: 1 and 1.
struct WorstReading {
  double lo = 1.0;
  double hi = 1.0;
};

WorstReading worst_reading(const std::optional<HabitabilitySensor>& sensor) {
  if (!sensor) return {};
  return {std::min(sensor->accuracy, 1.0 - sensor->accuracy),
          std::max(sensor->accuracy, 1.0 - sensor->accuracy)};
}

/// The cells carrier k may be in after one position reading, grouped by footprint: the cells
/// consistent with the reading whose sample and habitability footprints agree, with the carrier's
/// posterior weights over them (every cell of a class gives the same observation but for the
/// habitability readings).
struct CarrierClass {
  std::vector<Cell> cells;  // at most 9 (the reading and its neighbours)
  std::vector<double> w;    // normalised
  Mask own = 0;             // the cells the carrier's own habitability sensor reads
  bool uncertain = false;   // some cell's habitability is neither 0 nor 1
  double base = 0.0;        // Σ w·hab: the value when no reading changes it
};

/// Carrier k's worst case under the `worst_case` lookahead: every joint observation with positive
/// likelihood is a choice of the carrier's (reading, footprint class), a landing cell in the
/// predicted support of each other habitability-sensing robot, and the habitability readings,
/// independent per cell. The other parts of z (other position readings, sample detections) do not
/// enter h_k and always have some positive-likelihood value. For fixed footprints the minimum
/// separates per cell: each covering sensor reads the value that lowers the posterior most.
class WorstCase {
 public:
  WorstCase(const GridModel& model, const GridBelief& belief, std::size_t carrier)
      : model_(model),
        map_(model.map()),
        belief_(belief),
        carrier_(carrier),
        own_reading_(worst_reading(model.params().robots[carrier].habitability_sensor)),
        carrier_support_(nonzero_cells(belief.position[carrier])),
        predicted_(model.map().num_cells()) {
    const std::vector<char> reach = uncertain_reach();
    for (std::size_t i = 0; i < model_.num_robots(); ++i) {
      const auto& sensor = model_.params().robots[i].habitability_sensor;
      if (i == carrier || !sensor) continue;
      std::array<std::vector<Cell>, kNumMoves> landing;
      bool relevant = false;
      const std::vector<Cell> from = nonzero_cells(belief_.position[i]);
      for (std::size_t m = 0; m < kNumMoves; ++m) {
        for (const Cell c :
             predicted_.predict(map_, from, belief_.position[i], static_cast<Move>(m))) {
          if (!(predicted_.value(c) > 0.0)) continue;
          landing[m].push_back(c);
          for (const Cell f : model_.habitability_footprint(i, c)) relevant = relevant || reach[f];
        }
      }
      // A robot that cannot read a cell of uncertain habitability the carrier may be on leaves
      // every posterior the carrier's h sums unchanged: h_next does not depend on its move.
      if (!relevant) continue;
      relevant_.push_back(i);
      landing_.push_back(std::move(landing));
    }
    keep(relevant_);
    seen_.assign(map_.num_cells(), 0);
  }

  /// The other habitability-sensing robots whose readings can move h, ascending.
  const std::vector<std::size_t>& relevant() const { return relevant_; }

  /// Judges h exactly in the moves of `exact` (ascending, some of relevant()); every other relevant
  /// robot is taken at every landing cell of every move it has, whatever its move: a minimum over
  /// more observations, so never above the exact h (sound).
  void keep(const std::vector<std::size_t>& exact) {
    sensing_ = exact;
    reading_.clear();
    member_landing_.clear();
    exact_members_.clear();
    // Every relevant robot is a member, in robot order, so the products of value() multiply in
    // one order whatever is exact: the bound's values are the exact ones' where they coincide.
    for (std::size_t at = 0; at < relevant_.size(); ++at) {
      const std::size_t i = relevant_[at];
      const bool judged_exactly = std::binary_search(exact.begin(), exact.end(), i);
      if (judged_exactly) exact_members_.push_back(at);
      reading_.push_back(worst_reading(model_.params().robots[i].habitability_sensor));
      std::array<std::vector<Cell>, kNumMoves> landing = landing_[at];
      if (!judged_exactly) {
        std::vector<Cell> any;  // every move's landing cells
        for (const std::vector<Cell>& l : landing) any.insert(any.end(), l.begin(), l.end());
        std::sort(any.begin(), any.end());
        any.erase(std::unique(any.begin(), any.end()), any.end());
        landing.fill(any);
      }
      member_landing_.push_back(std::move(landing));
    }
    others_ = 1;
    for (std::size_t j = 0; j < sensing_.size(); ++j) others_ *= kNumMoves;
    masks_.assign(relevant_.size() * kNumMoves, {});
    chosen_.assign(relevant_.size(), 0);
    pick_.assign(relevant_.size(), 0);
  }

  bool is_exact(std::size_t j) const {
    return std::binary_search(exact_members_.begin(), exact_members_.end(), j);
  }

  /// The robots h is judged exactly in, ascending.
  const std::vector<std::size_t>& sensing() const { return sensing_; }
  /// Joint moves of the sensing robots (mixed radix, the first most significant).
  std::size_t others() const { return others_; }

  /// worst[o] for carrier move `move`: min over positive-likelihood z of Σ_x w(x)·hab_post(x),
  /// o the sensing robots' moves; infinity where no z is feasible.
  void minimise(Move move, std::vector<double>& worst) {
    predicted_.predict(map_, carrier_support_, belief_.position[carrier_], move);
    std::fill(worst.begin(), worst.end(), std::numeric_limits<double>::infinity());
    for (const Cell r : possible_readings())
      for (const CarrierClass& cls : classes(r)) lower(cls, worst);
  }

 private:
  /// The cells of uncertain habitability (neither 0 nor 1) the carrier may be on after any move:
  /// only readings of these enter value().
  std::vector<char> uncertain_reach() {
    std::vector<char> reach(map_.num_cells(), 0);
    for (std::size_t m = 0; m < kNumMoves; ++m)
      for (const Cell c : predicted_.predict(map_, carrier_support_, belief_.position[carrier_],
                                             static_cast<Move>(m))) {
        const double hab = belief_.habitable[c];
        if (predicted_.value(c) > 0.0 && hab > 0.0 && hab < 1.0) reach[c] = 1;
      }
    return reach;
  }

  /// Position readings with positive predicted likelihood: a support cell or one of its
  /// neighbours.
  std::vector<Cell> possible_readings() {
    std::vector<Cell> readings;
    auto mark = [&](Cell r) {
      if (!seen_[r]) {
        seen_[r] = 1;
        readings.push_back(r);
      }
    };
    for (const Cell x : predicted_.reached()) {
      if (!(predicted_.value(x) > 0.0)) continue;
      mark(x);
      for (const Cell nb : map_.neighbours(x)) mark(nb);
    }
    for (const Cell r : readings) seen_[r] = 0;
    return readings;
  }

  std::vector<CarrierClass> classes(Cell r) const {
    std::vector<Cell> candidates;
    auto consider = [&](Cell x) {
      if (predicted_.value(x) > 0.0 && model_.position_likelihood(r, x) > 0.0)
        candidates.push_back(x);
    };
    consider(r);
    for (const Cell nb : map_.neighbours(r)) consider(nb);
    std::vector<CarrierClass> out;
    std::vector<char> used(candidates.size(), 0);
    for (std::size_t first = 0; first < candidates.size(); ++first) {
      if (used[first]) continue;
      const Cell rep = candidates[first];
      const auto& sample_fp = model_.sample_footprint(carrier_, rep);
      const auto& own_fp = model_.habitability_footprint(carrier_, rep);
      CarrierClass& cls = out.emplace_back();
      double total = 0.0;
      for (std::size_t c = first; c < candidates.size(); ++c) {
        const Cell x = candidates[c];
        if (used[c] || model_.sample_footprint(carrier_, x) != sample_fp ||
            model_.habitability_footprint(carrier_, x) != own_fp)
          continue;
        used[c] = 1;
        cls.cells.push_back(x);
        cls.w.push_back(predicted_.value(x) * model_.position_likelihood(r, x));
        total += cls.w.back();
      }
      assert(total > 0.0 && cls.cells.size() <= 32);
      for (std::size_t c = 0; c < cls.cells.size(); ++c) {
        cls.w[c] /= total;
        const double hab = belief_.habitable[cls.cells[c]];
        cls.base += cls.w[c] * hab;
        cls.uncertain = cls.uncertain || (hab > 0.0 && hab < 1.0);
        if (std::binary_search(own_fp.begin(), own_fp.end(), cls.cells[c])) cls.own |= Mask{1} << c;
      }
    }
    return out;
  }

  /// Σ_x w(x)·min hab_post(x) when sensing robot j's footprint covers the class cells chosen_[j].
  double value(const CarrierClass& cls) const {
    double v = 0.0;
    for (std::size_t c = 0; c < cls.cells.size(); ++c) {
      const Mask bit = Mask{1} << c;
      double lo = (cls.own & bit) ? own_reading_.lo : 1.0;
      double hi = (cls.own & bit) ? own_reading_.hi : 1.0;
      for (std::size_t j = 0; j < relevant_.size(); ++j)
        if (chosen_[j] & bit) {
          lo *= reading_[j].lo;
          hi *= reading_[j].hi;
        }
      v += cls.w[c] * habitable_min(belief_.habitable[cls.cells[c]], lo, hi);
    }
    return v;
  }

  /// masks_[j·5 + m]: the inclusion-maximal sets of class cells member j's footprint covers
  /// from a landing cell of move m (a member taken at every landing cell: move 0 stands for all).
  void coverage(const CarrierClass& cls) {
    for (std::size_t j = 0; j < relevant_.size(); ++j)
      for (std::size_t m = 0; m < (is_exact(j) ? kNumMoves : 1); ++m) {
        std::vector<Mask> found;
        found.reserve(member_landing_[j][m].size());
        for (const Cell l : member_landing_[j][m]) {
          const std::vector<Cell>& fp = model_.habitability_footprint(relevant_[j], l);
          Mask mask = 0;
          for (std::size_t c = 0; c < cls.cells.size(); ++c)
            if (std::binary_search(fp.begin(), fp.end(), cls.cells[c])) mask |= Mask{1} << c;
          found.push_back(mask);
        }
        masks_[j * kNumMoves + m] = maximal(std::move(found));
      }
  }

  /// Lowers worst[o] to this class's minimum over the sensing robots' footprints under moves o.
  void lower(const CarrierClass& cls, std::vector<double>& worst) {
    const std::size_t s = relevant_.size();
    if (!cls.uncertain || s == 0) {
      // Nothing to lower (or only the carrier's own, fixed, coverage).
      std::fill(chosen_.begin(), chosen_.end(), Mask{0});
      const double v = cls.uncertain ? value(cls) : cls.base;
      for (double& x : worst) x = std::min(x, v);
      return;
    }
    coverage(cls);
    for (std::size_t o = 0; o < others_; ++o) {
      std::size_t rest = o;  // the exact members' moves; the others stand at move 0
      for (std::size_t e = exact_members_.size(); e-- > 0;) {
        pick_[exact_members_[e]] = rest % kNumMoves;
        rest /= kNumMoves;
      }
      // Odometer over one maximal mask per sensing robot.
      std::vector<std::size_t> at(s, 0);
      double best = std::numeric_limits<double>::infinity();
      for (;;) {
        for (std::size_t j = 0; j < s; ++j) chosen_[j] = masks_[j * kNumMoves + pick_[j]][at[j]];
        best = std::min(best, value(cls));
        std::size_t j = s;
        while (j-- > 0) {
          if (++at[j] < masks_[j * kNumMoves + pick_[j]].size()) break;
          at[j] = 0;
        }
        if (j == static_cast<std::size_t>(-1)) break;
      }
      worst[o] = std::min(worst[o], best);
    }
  }

  const GridModel& model_;
  const GridMap& map_;
  const GridBelief& belief_;
  const std::size_t carrier_;
  const WorstReading own_reading_;
  std::vector<std::size_t> relevant_;
  std::vector<std::array<std::vector<Cell>, kNumMoves>> landing_;  // per relevant robot, per move
  std::vector<std::size_t> sensing_;                               // judged exactly in their moves
  std::vector<std::size_t> exact_members_;                         // their indices in relevant_
  std::vector<WorstReading> reading_;                              // per relevant robot
  // per relevant robot, per move (one taken at every landing cell: each move's are all of them)
  std::vector<std::array<std::vector<Cell>, kNumMoves>> member_landing_;
  std::size_t others_ = 1;
  std::vector<Cell> carrier_support_;
  SparsePrediction predicted_;  // the carrier's, under the move being minimised (and scratch)
  std::vector<std::vector<Mask>> masks_;
  std::vector<Mask> chosen_;
  std::vector<std::size_t> pick_;
  std::vector<char> seen_;
};

/// Carrier `carrier`'s h_next under `worst_case`, keyed by its scope (the robots of h_next).
struct WorstCaseTable {
  std::vector<std::size_t> key_robots;
  std::vector<std::optional<double>> h_next;
};

WorstCaseTable worst_case_table(WorstCase& worst_case, std::size_t carrier, double threshold) {
  // h_k(update(b, a, z)) = Σ_x w(x)·hab_post(x) − threshold, where w is carrier k's position
  // posterior (a function of its reading r and, if it senses, of its footprint) and hab_post(x)
  // depends only on the readings of x — which exist only where a habitability footprint covers x.
  // So the key is the carrier's move and the other habitability-sensing robots' moves.
  WorstCaseTable out;
  std::vector<std::size_t>& key_robots = out.key_robots;
  key_robots = worst_case.sensing();
  key_robots.insert(std::lower_bound(key_robots.begin(), key_robots.end(), carrier), carrier);
  const auto carrier_slot = static_cast<std::size_t>(
      std::find(key_robots.begin(), key_robots.end(), carrier) - key_robots.begin());

  const std::size_t others = worst_case.others();
  out.h_next.assign(others * kNumMoves, std::nullopt);
  const JointSpace keys(std::vector<std::size_t>(key_robots.size(), kNumMoves));
  std::vector<std::size_t> parts(key_robots.size());
  std::vector<double> worst(others);
  for (std::size_t mk = 0; mk < kNumMoves; ++mk) {
    worst_case.minimise(static_cast<Move>(mk), worst);
    for (std::size_t o = 0; o < others; ++o) {
      if (worst[o] == std::numeric_limits<double>::infinity()) continue;  // no feasible z
      std::size_t rest = o;  // the sensing robots' moves, first most significant
      for (std::size_t slot = key_robots.size(); slot-- > 0;) {
        if (slot == carrier_slot) {
          parts[slot] = mk;
          continue;
        }
        parts[slot] = rest % kNumMoves;
        rest /= kNumMoves;
      }
      out.h_next[keys.compose(parts)] = worst[o] - threshold;
    }
  }
  return out;
}

Cell believed_cell(const Eigen::VectorXd& p) {
  Eigen::Index best = 0;
  p.maxCoeff(&best);  // first maximum: the lowest index
  return static_cast<Cell>(best);
}

/// Per carrier, the relevant robots its worst case is exact in: all of them while the carriers and
/// every relevant robot number at most `joint_robots`. Beyond that the constraints would span the
/// whole team (seven scouts near three carriers: 5^10 joint moves to judge and count), so each
/// relevant robot is kept by its nearest carrier only (believed cells, Chebyshev distance, the
/// lower carrier on ties), at most max(1, (joint_robots − carriers) / carriers) per carrier,
/// nearest first; the others are judged at every landing cell (WorstCase::keep: sound).
std::vector<std::vector<std::size_t>> exact_robots(const GridModel& model,
                                                   const GridBelief& b,
                                                   const std::vector<std::size_t>& carriers,
                                                   const std::vector<WorstCase>& cases,
                                                   std::size_t joint_robots) {
  std::vector<std::vector<std::size_t>> exact;
  std::vector<std::size_t> involved = carriers;
  for (const WorstCase& c : cases) {
    exact.push_back(c.relevant());
    involved.insert(involved.end(), c.relevant().begin(), c.relevant().end());
  }
  std::sort(involved.begin(), involved.end());
  involved.erase(std::unique(involved.begin(), involved.end()), involved.end());
  if (involved.size() <= joint_robots) return exact;

  const GridMap& map = model.map();
  const auto distance = [&](std::size_t i, std::size_t j) {
    const Cell x = believed_cell(b.position[i]), y = believed_cell(b.position[j]);
    return std::max(std::abs(map.x(x) - map.x(y)), std::abs(map.y(x) - map.y(y)));
  };
  const std::size_t per =
      std::max<std::size_t>(1, (joint_robots - std::min(joint_robots, carriers.size())) /
                                   std::max<std::size_t>(1, carriers.size()));
  for (std::size_t k = 0; k < carriers.size(); ++k) {
    std::vector<std::size_t> mine;
    for (const std::size_t i : cases[k].relevant()) {
      std::size_t nearest = k;
      for (std::size_t other = 0; other < carriers.size(); ++other) {
        const auto& rel = cases[other].relevant();
        if (!std::binary_search(rel.begin(), rel.end(), i)) continue;
        const int d = distance(i, carriers[other]), best = distance(i, carriers[nearest]);
        if (d < best || (d == best && other < nearest)) nearest = other;
      }
      if (nearest == k) mine.push_back(i);
    }
    std::stable_sort(mine.begin(), mine.end(), [&](std::size_t x, std::size_t y) {
      return distance(x, carriers[k]) < distance(y, carriers[k]);
    });
    if (mine.size() > per) mine.resize(per);
    std::sort(mine.begin(), mine.end());
    exact[k] = std::move(mine);
  }
  return exact;
}

}  // namespace

GridOracle::GridOracle(const GridModel& model,
                       Lookahead lookahead,
                       const GridBelief& belief,
                       const PreviousGridStep* previous,
                       std::size_t worst_case_joint_robots)
    : model_(model),
      lookahead_(lookahead),
      belief_(belief),
      previous_(previous),
      carriers_(model.params().carriers()) {
  check_belief(model_, belief_, "belief");
  robot_rewards_ = model_.robot_rewards(belief_);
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
  if (lookahead_ == Lookahead::kWorstCase) {
    build_worst_case(worst_case_joint_robots);
    return;
  }
  for (std::size_t k = 0; k < carriers_.size(); ++k)
    build_predicted(k);  // also `paper` before the first observation (docs/design.md §1)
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
  return joint_reward(robot_rewards_, model_.joint_actions(), a);
}

double GridOracle::h(std::size_t k) const {
  assert(k < h_now_.size());
  return h_now_[k];
}

std::optional<double> GridOracle::h_next(std::size_t a, std::size_t k) const {
  assert(a < num_actions() && k < table_.size());
  for (std::size_t i = 0; i < possible_.size(); ++i)
    if (!possible_[i][model_.joint_actions().component(a, i)]) return std::nullopt;
  return table_[k][key_of(a, k)];
}

FactoredProblem GridOracle::factored(double alpha0) const {
  const LinearClassK alpha(alpha0);
  FactoredProblem problem;
  problem.rewards = robot_rewards_;
  for (std::size_t k = 0; k < carriers_.size(); ++k)
    problem.constraints.push_back(margin_constraint(key_robots_[k], h_now_[k], table_[k], alpha));
  // A move under which z^t is impossible leaves no candidate judgeable (h_next is nullopt for
  // every carrier); with no carrier nothing is judged, so nothing is lost.
  if (carriers_.empty()) return problem;
  for (std::size_t i = 0; i < possible_.size(); ++i)
    if (auto c = judgeability_constraint(i, possible_[i])) problem.constraints.push_back(*c);
  return problem;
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
  // robot's position factor depends on its own move only. So 5 updates per robot, not 5^n: z^t is
  // possible under a iff it is under each robot's move, and h_k then depends on carrier k's.
  const GridBelief& before = previous_->belief;
  const GridObservation& z = previous_->observation;
  const std::size_t n = model_.num_robots();
  const std::optional<Eigen::VectorXd> hab = model_.update_habitability(before.habitable, z);
  const bool static_ok = hab.has_value() && model_.update_sample(before.sample, z).has_value();
  std::vector<std::vector<std::optional<Eigen::VectorXd>>> posterior(n);
  possible_.assign(n, std::vector<bool>(kNumMoves, false));
  Eigen::VectorXd predicted;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t m = 0; m < kNumMoves; ++m) {
      model_.predict_position(i, before.position[i], static_cast<Move>(m), predicted);
      posterior[i].push_back(model_.update_position(i, predicted, z.robots[i]));
      possible_[i][m] = static_ok && posterior[i].back().has_value();
    }
  for (std::size_t k = 0; k < carriers_.size(); ++k) {
    key_robots_[k] = {carriers_[k]};
    table_[k].assign(kNumMoves, std::nullopt);
    for (std::size_t m = 0; m < kNumMoves; ++m)
      if (const auto& p = posterior[carriers_[k]][m]; p && static_ok)
        table_[k][m] = p->dot(*hab) - model_.params().safety_threshold;
  }
}

void GridOracle::build_worst_case(std::size_t joint_robots) {
  std::vector<WorstCase> cases;
  for (const std::size_t carrier : carriers_) cases.emplace_back(model_, belief_, carrier);
  const std::vector<std::vector<std::size_t>> exact =
      exact_robots(model_, belief_, carriers_, cases, joint_robots);
  for (std::size_t k = 0; k < carriers_.size(); ++k) {
    cases[k].keep(exact[k]);
    WorstCaseTable t = worst_case_table(cases[k], carriers_[k], model_.params().safety_threshold);
    key_robots_[k] = std::move(t.key_robots);
    table_[k] = std::move(t.h_next);
  }
}

}  // namespace beliefguard::grid
