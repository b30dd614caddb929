// decide() without enumeration: depth-first over the agents in index order (agent 0 most
// significant, so the first leaf found is the lowest joint index), pruned by two exact facts.
// Rounded addition is monotone in each argument, so every completion of a prefix has a reward
// between the prefix completed with each later agent's least and largest share: a subtree
// outside the rewards sought is skipped whole, one inside is counted without being visited. And
// a constraint is judged as soon as its last agent has moved, so an inadmissible prefix is
// skipped whole. Agents no constraint depends on have their moves of equal reward merged.
#include "beliefguard/synthesis/factored_search.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "beliefguard/synthesis/fallback_policy.hpp"
#include "decision_rules.hpp"

namespace beliefguard {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A constraint whose scope has more joint moves than this bounds nothing (its memo would be as
// large as the search it saves).
constexpr std::size_t kLargestScopeBound = std::size_t{1} << 16;

/// A convex set of utilities: `side` says exactly where a utility lies (−1 below, 0 inside, +1
/// above); [lo, hi] holds every utility inside, with room for rounding (it only prunes).
struct Band {
  std::function<int(double)> side;
  double lo = -kInf;
  double hi = kInf;
  int operator()(double x) const { return side(x); }
};

/// Room for the rounding of a comparison near `x`.
double slack(double x) { return 8.0 * std::max(1.0, std::abs(x)) * 0x1.0p-52; }

/// The convex set of utilities that tie with `best` (docs/design.md §1).
Band tie_band(double best) {
  const double room = kTieTolerance * std::max(1.0, std::abs(best)) * 1.001 + slack(best);
  return {[best](double x) { return ties_with(x, best) ? 0 : (x < best ? -1 : 1); }, best - room,
          best + room};
}

/// Inside both (two convex sets that meet).
Band both(Band outer, Band inner) {
  const double lo = std::max(outer.lo, inner.lo), hi = std::min(outer.hi, inner.hi);
  return {[outer = std::move(outer), inner = std::move(inner)](double x) {
            const int side = outer(x);
            return side != 0 ? side : inner(x);
          },
          lo, hi};
}

bool admits(const std::optional<double>& margin) { return margin.has_value() && *margin >= 0.0; }

// The infeasible rule's rank of a margin (FallbackPolicy): nullopt and NaN below every number.
double rank_of(const std::optional<double>& margin) {
  return margin.has_value() && !std::isnan(*margin) ? *margin : -kInf;
}

void check_problem(const FactoredProblem& problem, const DecisionOracle& judge) {
  std::size_t joint = 1;
  for (const std::vector<double>& r : problem.rewards) {
    if (r.empty()) throw std::invalid_argument("decide_factored: an agent without moves");
    joint *= r.size();
  }
  if (problem.rewards.empty() || joint != judge.num_actions())
    throw std::invalid_argument("decide_factored: the agents' moves make " + std::to_string(joint) +
                                " joint actions, the oracle has " +
                                std::to_string(judge.num_actions()));
  if (problem.constraints.size() < judge.num_constraints())
    throw std::invalid_argument("decide_factored: fewer constraints than the oracle's");
  for (const FactoredProblem::Constraint& c : problem.constraints) {
    std::size_t keys = 1;
    for (std::size_t j = 0; j < c.scope.size(); ++j) {
      if (c.scope[j] >= problem.rewards.size() || (j > 0 && c.scope[j] <= c.scope[j - 1]))
        throw std::invalid_argument("decide_factored: a scope not ascending over the agents");
      keys *= problem.rewards[c.scope[j]].size();
    }
    if (c.margin.size() != keys)
      throw std::invalid_argument("decide_factored: a constraint has " +
                                  std::to_string(c.margin.size()) + " margins for " +
                                  std::to_string(keys) + " joint moves of its scope");
  }
}

class StructuredSearch {
 public:
  /// Utilities are sign·reward, summed as joint_reward sums (negation is exact, so the sum of
  /// the negated shares is the negated sum).
  StructuredSearch(const FactoredProblem& problem, double sign);

  std::size_t count_admissible() { return root_admits() ? completions(0) : 0; }
  bool admissible(std::size_t joint_action);
  double utility(std::size_t joint_action);
  /// Admissible candidates whose utility lies in `band`.
  std::size_t count(const Band& band);
  std::optional<double> max_utility(const Band& band);
  std::optional<std::size_t> first(const Band& band);
  /// min |utility − target| over the admissible candidates.
  std::optional<double> min_distance(double target);
  /// The infeasible rule over every candidate: the largest rank of a margin, and the first
  /// candidate that ties with it.
  double largest_rank();
  std::size_t first_with_rank(double best);
  /// max utility over the inadmissible candidates, and the first one that has it exactly.
  std::optional<double> max_inadmissible_utility() const;
  std::optional<std::size_t> first_inadmissible_with(double utility);

 private:
  struct MoveClass {
    std::size_t move = 0;   // the lowest of the class
    std::size_t count = 1;  // moves of this agent with the same share and no constraint on them
  };

  std::size_t key(const FactoredProblem::Constraint& c) const;
  bool passes(std::size_t agent) const;  // the constraints whose last agent it is
  bool passes_alone(std::size_t agent, std::size_t move) const;  // those on it alone
  bool root_admits() const;
  bool all_admit() const;
  void assign(std::size_t agent, std::size_t move);
  /// [lo, hi] over the completions of the prefix: of the admissible ones (each later agent's
  /// shares over its moves that pass its own one-agent constraints), or of every one.
  std::pair<double, double> bounds(std::size_t depth, bool admissible_only = true) const;
  double rounding_room(std::size_t depth) const;
  std::pair<double, double> scope_range(std::size_t bound, std::size_t depth);
  std::pair<double, double> coupled_range(std::size_t depth);
  bool coupled_excludes(std::size_t depth, double lo, double hi);
  double coupled_distance(std::size_t depth, double target);
  void build_suffix_sums();
  bool reachable(std::size_t depth, double lo, double hi);
  double distance_bound(std::size_t depth, double target);
  std::size_t index() const;
  std::size_t completions(std::size_t depth);
  std::size_t component_completions(const std::vector<std::size_t>& agents, std::size_t slot);
  std::size_t count_from(std::size_t depth, const Band& band);
  void max_from(std::size_t depth, const Band& band, std::optional<double>& best);
  bool first_from(std::size_t depth, const Band& band, bool inadmissible);
  void closest_from(std::size_t depth, double target, std::optional<double>& best);
  double rank_so_far(const std::vector<std::size_t>& agents, std::size_t slot) const;
  double rank_bound(const std::vector<std::size_t>& agents, std::size_t slot) const;
  void rank_from(const std::vector<std::size_t>& agents, std::size_t slot, double& best);
  bool first_rank_from(const std::vector<std::size_t>& agents, std::size_t slot, double best);

  const FactoredProblem& problem_;
  std::size_t n_ = 0;
  std::vector<std::vector<double>> utility_;  // [agent][move]
  std::vector<double> least_, largest_;       // per agent
  // Per agent, over its moves that pass the constraints on it alone: an admissible candidate's
  // share lies between them, which prunes where a carrier's own move decides its constraint.
  std::vector<double> admissible_least_, admissible_largest_;
  std::vector<std::vector<MoveClass>> classes_;
  std::vector<std::vector<MoveClass>> largest_first_;  // classes_, the largest shares first
  std::vector<std::vector<std::size_t>> checks_;  // [agent]: constraints whose last agent it is
  std::vector<std::size_t> root_checks_;          // constraints on no agent
  // The constrained agents, grouped so that no constraint spans two groups (ascending each):
  // the groups' admissible joint moves are independent, so their counts multiply.
  std::vector<std::vector<std::size_t>> components_;
  std::vector<std::size_t> free_product_;  // [depth]: joint moves of free agents ≥ depth
  std::vector<double> best_rank_;          // per constraint: its largest rank
  // Every sum of the last agents' shares (agents from_ … n−1, at most five), sorted: with the
  // least and largest shares of the agents between, the utilities a prefix can still reach, up to
  // rounding. A band in the middle of the rewards (the filter's closest) is pruned by it.
  std::size_t from_ = 0;
  std::vector<std::vector<double>> suffix_;  // [d − from_]: over agents d … n−1; built when needed
  std::vector<double> mid_lo_, mid_hi_;  // [d]: Σ least / largest over agents d … from_ − 1
  std::vector<double> magnitude_;        // [d]: Σ over agents ≥ d of the largest |share|
  // A bound that sees the constraints on several agents: each constrained agent is counted by one
  // of them (its owner), and each such constraint bounds the sum of the shares it owns over the
  // joint moves of its scope that it admits. A candidate admissible for all of them meets each, so
  // the sum of the ranges holds it (in exact arithmetic; rounding_room covers the rest).
  struct ScopeBound {
    std::size_t constraint = 0;
    std::vector<bool> owns;  // [slot in the scope]
    // [assigned slots j][key of their moves]: the {least, largest} owned sum over the admitted
    // completions of the rest of the scope ({+inf, −inf} for none); NaN until first asked.
    std::vector<std::vector<std::pair<double, double>>> memo;
  };
  std::vector<ScopeBound> scope_bounds_;
  std::vector<bool> owned_;  // [agent]: counted by a ScopeBound, not by its own shares
  JointSpace joint_;
  std::vector<std::size_t> moves_;
  std::vector<double> prefix_;  // prefix_[d]: the utility sum over agents < d
};

StructuredSearch::StructuredSearch(const FactoredProblem& problem, double sign)
    : problem_(problem), n_(problem.rewards.size()) {
  std::vector<std::size_t> radices;
  std::vector<bool> constrained(n_, false);
  checks_.resize(n_);
  for (std::size_t k = 0; k < problem.constraints.size(); ++k) {
    const std::vector<std::size_t>& scope = problem.constraints[k].scope;
    for (const std::size_t i : scope) constrained[i] = true;
    if (scope.empty())
      root_checks_.push_back(k);
    else
      checks_[scope.back()].push_back(k);
    double best = -kInf;
    for (const std::optional<double>& m : problem.constraints[k].margin)
      best = std::max(best, rank_of(m));
    best_rank_.push_back(best);
  }
  for (std::size_t i = 0; i < n_; ++i) {
    const std::vector<double>& r = problem.rewards[i];
    radices.push_back(r.size());
    std::vector<double>& u = utility_.emplace_back();
    for (const double v : r) u.push_back(sign * v);
    least_.push_back(*std::min_element(u.begin(), u.end()));
    largest_.push_back(*std::max_element(u.begin(), u.end()));
    double lo = kInf, hi = -kInf;
    for (std::size_t m = 0; m < u.size(); ++m)
      if (passes_alone(i, m)) {
        lo = std::min(lo, u[m]);
        hi = std::max(hi, u[m]);
      }
    // No move of its own passes: no candidate is admissible, and the plain bounds stay sound.
    admissible_least_.push_back(lo <= hi ? lo : least_.back());
    admissible_largest_.push_back(lo <= hi ? hi : largest_.back());
    std::vector<MoveClass>& classes = classes_.emplace_back();
    for (std::size_t m = 0; m < u.size(); ++m) {
      auto same = std::find_if(classes.begin(), classes.end(),
                               [&](const MoveClass& c) { return u[c.move] == u[m]; });
      if (constrained[i] || same == classes.end())
        classes.push_back({m, 1});
      else
        ++same->count;
    }
    std::vector<MoveClass>& order = largest_first_.emplace_back(classes);
    std::stable_sort(order.begin(), order.end(),
                     [&](const MoveClass& x, const MoveClass& y) { return u[x.move] > u[y.move]; });
  }
  // Union-find over the agents, joined by every scope.
  std::vector<std::size_t> root(n_);
  for (std::size_t i = 0; i < n_; ++i) root[i] = i;
  const auto find = [&](std::size_t i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  for (const FactoredProblem::Constraint& c : problem.constraints)
    for (const std::size_t i : c.scope) root[find(i)] = find(c.scope.front());
  std::vector<std::size_t> group(n_, n_);
  for (std::size_t i = 0; i < n_; ++i) {
    if (!constrained[i]) continue;
    std::size_t& g = group[find(i)];
    if (g == n_) {
      g = components_.size();
      components_.emplace_back();
    }
    components_[g].push_back(i);
  }
  free_product_.assign(n_ + 1, 1);
  for (std::size_t d = n_; d-- > 0;)
    free_product_[d] = free_product_[d + 1] * (constrained[d] ? 1 : radices[d]);
  joint_ = JointSpace(radices);
  moves_.assign(n_, 0);
  prefix_.assign(n_ + 1, 0.0);
  magnitude_.assign(n_ + 1, 0.0);
  for (std::size_t d = n_; d-- > 0;)
    magnitude_[d] = magnitude_[d + 1] + std::max(std::abs(least_[d]), std::abs(largest_[d]));
  owned_.assign(n_, false);
  for (std::size_t k = 0; k < problem.constraints.size(); ++k) {
    const FactoredProblem::Constraint& c = problem.constraints[k];
    if (c.scope.size() < 2 || c.margin.size() > kLargestScopeBound) continue;
    ScopeBound& b = scope_bounds_.emplace_back();
    b.constraint = k;
    for (const std::size_t i : c.scope) {
      b.owns.push_back(!owned_[i]);
      owned_[i] = true;
    }
    b.memo.resize(c.scope.size() + 1);
  }
}

void StructuredSearch::build_suffix_sums() {
  from_ = n_ - std::min<std::size_t>(n_, 5);
  suffix_.assign(n_ - from_ + 1, {});
  suffix_.back() = {0.0};
  for (std::size_t d = n_; d-- > from_;) {
    std::vector<double>& sums = suffix_[d - from_];
    for (const double u : utility_[d])
      for (const double rest : suffix_[d + 1 - from_]) sums.push_back(u + rest);
    std::sort(sums.begin(), sums.end());
    sums.erase(std::unique(sums.begin(), sums.end()), sums.end());
  }
  mid_lo_.assign(n_ + 1, 0.0);
  mid_hi_.assign(n_ + 1, 0.0);
  for (std::size_t d = from_; d-- > 0;) {
    mid_lo_[d] = mid_lo_[d + 1] + least_[d];
    mid_hi_[d] = mid_hi_[d + 1] + largest_[d];
  }
}

// The owned sums of scope bound `bound` over its scope's moves from the first agent ≥ depth on,
// given the moves before, that pass the agents' one-agent constraints and the bound's own.
std::pair<double, double> StructuredSearch::scope_range(std::size_t bound, std::size_t depth) {
  ScopeBound& b = scope_bounds_[bound];
  const FactoredProblem::Constraint& c = problem_.constraints[b.constraint];
  const std::size_t j = static_cast<std::size_t>(
      std::lower_bound(c.scope.begin(), c.scope.end(), depth) - c.scope.begin());
  std::size_t key = 0, keys = 1;
  for (std::size_t s = 0; s < j; ++s) {
    key = key * utility_[c.scope[s]].size() + moves_[c.scope[s]];
    keys *= utility_[c.scope[s]].size();
  }
  std::vector<std::pair<double, double>>& memo = b.memo[j];
  if (memo.empty()) memo.assign(keys, {std::numeric_limits<double>::quiet_NaN(), 0.0});
  std::pair<double, double>& range = memo[key];
  if (!std::isnan(range.first)) return range;
  range = {kInf, -kInf};
  const auto extend = [&](const auto& self, std::size_t slot, std::size_t partial, double owned) {
    if (slot == c.scope.size()) {
      if (admits(c.margin[partial])) {
        range.first = std::min(range.first, owned);
        range.second = std::max(range.second, owned);
      }
      return;
    }
    const std::size_t agent = c.scope[slot];
    for (std::size_t m = 0; m < utility_[agent].size(); ++m)
      if (passes_alone(agent, m))
        self(self, slot + 1, partial * utility_[agent].size() + m,
             b.owns[slot] ? owned + utility_[agent][m] : owned);
  };
  extend(extend, j, key, 0.0);
  return range;
}

// [least, largest] over the admissible completions of the prefix by the scope bounds, widened by
// the rounding room; (−∞, ∞) without scope bounds, and empty (least > largest) when one of their
// constraints admits no completion.
std::pair<double, double> StructuredSearch::coupled_range(std::size_t depth) {
  if (scope_bounds_.empty()) return {-kInf, kInf};
  double least = prefix_[depth], largest = prefix_[depth];
  for (std::size_t i = depth; i < n_; ++i)
    if (!owned_[i]) {
      least += admissible_least_[i];
      largest += admissible_largest_[i];
    }
  for (std::size_t b = 0; b < scope_bounds_.size(); ++b) {
    const auto [a, z] = scope_range(b, depth);
    if (a > z) return {kInf, -kInf};
    least += a;
    largest += z;
  }
  const double room = rounding_room(depth);
  return {least - room, largest + room};
}

// Whether no admissible completion of the prefix can have a utility in [lo, hi].
bool StructuredSearch::coupled_excludes(std::size_t depth, double lo, double hi) {
  const auto [least, largest] = coupled_range(depth);
  return least > largest || largest < lo || least > hi;
}

// No admissible completion of the prefix is nearer `target` than this.
double StructuredSearch::coupled_distance(std::size_t depth, double target) {
  const auto [least, largest] = coupled_range(depth);
  if (least > largest) return kInf;
  return std::max({0.0, least - target, target - largest});
}

// More than the rounding of every sum a completion of the prefix makes, in any order: each of
// the at most n + 5 additions is off by half an ulp of a magnitude at most this.
double StructuredSearch::rounding_room(std::size_t depth) const {
  const double m = std::abs(prefix_[depth]) + magnitude_[depth];
  return 4.0 * static_cast<double>(n_ + 6) * std::max(m, 1e-300) * 0x1.0p-52;
}

// Whether some completion of the prefix may have a utility in [lo, hi]: some suffix sum s with
// prefix + mid + s within them, mid the agents between in [Σ least, Σ largest].
bool StructuredSearch::reachable(std::size_t depth, double lo, double hi) {
  if (!std::isfinite(lo) && !std::isfinite(hi)) return true;
  if (suffix_.empty()) build_suffix_sums();
  const double p = prefix_[depth], room = rounding_room(depth);
  const std::vector<double>& sums = suffix_[std::max(depth, from_) - from_];
  const double a = depth < from_ ? mid_lo_[depth] : 0.0;
  const double b = depth < from_ ? mid_hi_[depth] : 0.0;
  const auto it = std::lower_bound(sums.begin(), sums.end(), lo - p - b - room);
  return it != sums.end() && *it <= hi - p - a + room;
}

// No completion of the prefix has a utility nearer `target` than this.
double StructuredSearch::distance_bound(std::size_t depth, double target) {
  if (suffix_.empty()) build_suffix_sums();
  const double p = prefix_[depth], room = rounding_room(depth);
  const std::vector<double>& sums = suffix_[std::max(depth, from_) - from_];
  const double a = depth < from_ ? mid_lo_[depth] : 0.0;
  const double b = depth < from_ ? mid_hi_[depth] : 0.0;
  // Completions reach [p + a + s, p + b + s] for each suffix sum s: the nearest such interval.
  const auto it = std::lower_bound(sums.begin(), sums.end(), target - p - b);
  double nearest = kInf;
  if (it != sums.end()) nearest = std::max(0.0, p + a + *it - target);
  if (it != sums.begin()) nearest = std::min(nearest, target - (p + b + *std::prev(it)));
  return std::max(0.0, nearest - room);
}

std::size_t StructuredSearch::key(const FactoredProblem::Constraint& c) const {
  std::size_t key = 0;
  for (const std::size_t i : c.scope) key = key * utility_[i].size() + moves_[i];
  return key;
}

bool StructuredSearch::passes(std::size_t agent) const {
  for (const std::size_t k : checks_[agent]) {
    const FactoredProblem::Constraint& c = problem_.constraints[k];
    if (!admits(c.margin[key(c)])) return false;
  }
  return true;
}

bool StructuredSearch::root_admits() const {
  for (const std::size_t k : root_checks_)
    if (!admits(problem_.constraints[k].margin[0])) return false;
  return true;
}

bool StructuredSearch::all_admit() const {
  if (!root_admits()) return false;
  for (std::size_t i = 0; i < n_; ++i)
    if (!passes(i)) return false;
  return true;
}

void StructuredSearch::assign(std::size_t agent, std::size_t move) {
  moves_[agent] = move;
  prefix_[agent + 1] = prefix_[agent] + utility_[agent][move];
}

bool StructuredSearch::passes_alone(std::size_t agent, std::size_t move) const {
  for (const std::size_t k : checks_[agent]) {
    const FactoredProblem::Constraint& c = problem_.constraints[k];
    if (c.scope.size() == 1 && !admits(c.margin[move])) return false;
  }
  return true;
}

// Summed in the agents' order, as a candidate's utility is: rounding is monotone in each share.
std::pair<double, double> StructuredSearch::bounds(std::size_t depth, bool admissible_only) const {
  const std::vector<double>& least = admissible_only ? admissible_least_ : least_;
  const std::vector<double>& largest = admissible_only ? admissible_largest_ : largest_;
  double lo = prefix_[depth];
  double hi = prefix_[depth];
  for (std::size_t i = depth; i < n_; ++i) {
    lo += least[i];
    hi += largest[i];
  }
  return {lo, hi};
}

std::size_t StructuredSearch::index() const { return joint_.compose(moves_); }

bool StructuredSearch::admissible(std::size_t joint_action) {
  moves_ = joint_.decompose(joint_action);
  return all_admit();
}

double StructuredSearch::utility(std::size_t joint_action) {
  const std::vector<std::size_t> moves = joint_.decompose(joint_action);
  for (std::size_t i = 0; i < n_; ++i) assign(i, moves[i]);
  return prefix_[n_];
}

// Admissible completions of the agents < depth as assigned: per group, its joint moves that pass,
// times every joint move of the free agents.
std::size_t StructuredSearch::completions(std::size_t depth) {
  std::size_t total = free_product_[depth];
  for (const std::vector<std::size_t>& agents : components_) {
    if (total == 0) break;
    const auto slot = static_cast<std::size_t>(
        std::lower_bound(agents.begin(), agents.end(), depth) - agents.begin());
    total *= component_completions(agents, slot);
  }
  return total;
}

std::size_t StructuredSearch::component_completions(const std::vector<std::size_t>& agents,
                                                    std::size_t slot) {
  if (slot == agents.size()) return 1;
  const std::size_t agent = agents[slot];
  std::size_t total = 0;
  for (std::size_t m = 0; m < utility_[agent].size(); ++m) {
    moves_[agent] = m;
    if (passes(agent)) total += component_completions(agents, slot + 1);
  }
  return total;
}

std::size_t StructuredSearch::count(const Band& band) {
  if (!root_admits()) return 0;
  return count_from(0, band);
}

std::size_t StructuredSearch::count_from(std::size_t depth, const Band& band) {
  const auto [lo, hi] = bounds(depth);
  const int lo_side = band(lo);
  const int hi_side = band(hi);
  if (hi_side < 0 || lo_side > 0) return 0;
  if (lo_side == 0 && hi_side == 0) return completions(depth);  // convex: all of it inside
  if (!reachable(depth, band.lo, band.hi) || coupled_excludes(depth, band.lo, band.hi)) return 0;
  std::size_t total = 0;
  for (const MoveClass& c : classes_[depth]) {
    assign(depth, c.move);
    if (passes(depth)) total += c.count * count_from(depth + 1, band);
  }
  return total;
}

std::optional<double> StructuredSearch::max_utility(const Band& band) {
  std::optional<double> best;
  if (root_admits()) max_from(0, band, best);
  return best;
}

void StructuredSearch::max_from(std::size_t depth, const Band& band, std::optional<double>& best) {
  const auto [lo, hi] = bounds(depth);
  if (band(hi) < 0 || band(lo) > 0 || (best && hi <= *best)) return;
  const double least_sought = best ? std::max(band.lo, *best) : band.lo;
  if (!reachable(depth, least_sought, band.hi)) return;
  if (depth == n_) {
    best = prefix_[n_];
    return;
  }
  if (coupled_excludes(depth, least_sought, band.hi)) return;
  // The largest shares first, so a good bound comes early.
  for (const MoveClass& c : largest_first_[depth]) {
    assign(depth, c.move);
    if (passes(depth)) max_from(depth + 1, band, best);
  }
}

std::optional<std::size_t> StructuredSearch::first(const Band& band) {
  if (!root_admits() || !first_from(0, band, false)) return std::nullopt;
  return index();
}

bool StructuredSearch::first_from(std::size_t depth, const Band& band, bool inadmissible) {
  const auto [lo, hi] = bounds(depth, !inadmissible);
  if (band(hi) < 0 || band(lo) > 0) return false;
  if (depth == n_) return !inadmissible || !all_admit();
  if (!reachable(depth, band.lo, band.hi)) return false;
  if (!inadmissible && coupled_excludes(depth, band.lo, band.hi)) return false;
  for (const MoveClass& c : classes_[depth]) {
    assign(depth, c.move);
    if ((inadmissible || passes(depth)) && first_from(depth + 1, band, inadmissible)) return true;
  }
  return false;
}

std::optional<double> StructuredSearch::min_distance(double target) {
  std::optional<double> best;
  if (root_admits()) closest_from(0, target, best);
  return best;
}

void StructuredSearch::closest_from(std::size_t depth, double target, std::optional<double>& best) {
  const auto [lo, hi] = bounds(depth);
  // |x − target| over [lo, hi]: 0 inside, else from the nearer end (rounding is monotone).
  const double bound = lo <= target && target <= hi ? 0.0
                       : hi < target                ? std::abs(hi - target)
                                                    : std::abs(lo - target);
  if (best && bound >= *best) return;
  if (depth == n_) {
    best = std::abs(prefix_[n_] - target);
    return;
  }
  if (best && (distance_bound(depth, target) > *best || coupled_distance(depth, target) > *best))
    return;
  for (const MoveClass& c : classes_[depth]) {
    assign(depth, c.move);
    if (passes(depth)) closest_from(depth + 1, target, best);
  }
}

// The rank of the group's constraints decided by its agents before `slot`, as assigned.
double StructuredSearch::rank_so_far(const std::vector<std::size_t>& agents,
                                     std::size_t slot) const {
  double rank = kInf;
  for (std::size_t s = 0; s < slot; ++s)
    for (const std::size_t k : checks_[agents[s]]) {
      const FactoredProblem::Constraint& c = problem_.constraints[k];
      rank = std::min(rank, rank_of(c.margin[key(c)]));
    }
  return rank;
}

// No joint move of the group's agents from `slot` on ranks above this: the decided constraints'
// rank and the largest rank of each one still open.
double StructuredSearch::rank_bound(const std::vector<std::size_t>& agents,
                                    std::size_t slot) const {
  double bound = rank_so_far(agents, slot);
  for (std::size_t s = slot; s < agents.size(); ++s)
    for (const std::size_t k : checks_[agents[s]]) bound = std::min(bound, best_rank_[k]);
  return bound;
}

// A candidate's rank is the least over the constraints on no agent and over the groups, whose
// moves are independent: the largest rank is the least of the groups' largest ranks.
double StructuredSearch::largest_rank() {
  double best = kInf;
  for (const std::size_t k : root_checks_)
    best = std::min(best, rank_of(problem_.constraints[k].margin[0]));
  for (const std::vector<std::size_t>& agents : components_) {
    double group_best = -kInf;
    rank_from(agents, 0, group_best);
    best = std::min(best, group_best);
  }
  return best;
}

void StructuredSearch::rank_from(const std::vector<std::size_t>& agents,
                                 std::size_t slot,
                                 double& best) {
  if (rank_bound(agents, slot) <= best) return;
  if (slot == agents.size()) {
    best = rank_so_far(agents, slot);
    return;
  }
  const std::size_t agent = agents[slot];
  for (std::size_t m = 0; m < utility_[agent].size(); ++m) {
    moves_[agent] = m;
    rank_from(agents, slot + 1, best);
  }
}

// The candidates that tie with the largest rank are those whose every group ranks at least at the
// tie threshold (the rule is monotone), a product of one set per group; its lowest index takes
// each group's lowest and move 0 for the free agents.
std::size_t StructuredSearch::first_with_rank(double best) {
  std::fill(moves_.begin(), moves_.end(), 0);
  for (const std::vector<std::size_t>& agents : components_) {
    const bool found = first_rank_from(agents, 0, best);
    assert(found);
    (void)found;
  }
  return index();
}

bool StructuredSearch::first_rank_from(const std::vector<std::size_t>& agents,
                                       std::size_t slot,
                                       double best) {
  const auto qualifies = [best](double rank) {
    return rank >= best || FallbackPolicy::ties_largest(rank, best);
  };
  if (!qualifies(rank_bound(agents, slot))) return false;
  if (slot == agents.size()) return qualifies(rank_so_far(agents, slot));
  const std::size_t agent = agents[slot];
  for (std::size_t m = 0; m < utility_[agent].size(); ++m) {
    moves_[agent] = m;
    if (first_rank_from(agents, slot + 1, best)) return true;
  }
  moves_[agent] = 0;
  return false;
}

std::optional<double> StructuredSearch::max_inadmissible_utility() const {
  // Inadmissible = some constraint fails; among the candidates where constraint k fails on its
  // scope's moves, the largest utility has every other agent on its largest share.
  std::optional<double> best;
  for (const FactoredProblem::Constraint& c : problem_.constraints) {
    const JointSpace scope_moves([&] {
      std::vector<std::size_t> r;
      for (const std::size_t i : c.scope) r.push_back(utility_[i].size());
      return r;
    }());
    for (std::size_t key = 0; key < c.margin.size(); ++key) {
      if (admits(c.margin[key])) continue;
      const std::vector<std::size_t> parts = scope_moves.decompose(key);
      double u = 0.0;
      std::size_t j = 0;
      for (std::size_t i = 0; i < n_; ++i)
        u += j < c.scope.size() && c.scope[j] == i ? utility_[i][parts[j++]] : largest_[i];
      if (!best || u > *best) best = u;
    }
  }
  return best;
}

std::optional<std::size_t> StructuredSearch::first_inadmissible_with(double utility) {
  const Band exactly{[utility](double x) { return x < utility ? -1 : (x > utility ? 1 : 0); },
                     utility - slack(utility), utility + slack(utility)};
  if (!first_from(0, exactly, true)) return std::nullopt;
  return index();
}

}  // namespace

FactoredProblem::Constraint margin_constraint(std::vector<std::size_t> scope,
                                              double h,
                                              const std::vector<std::optional<double>>& h_next,
                                              const LinearClassK& alpha) {
  FactoredProblem::Constraint c;
  c.scope = std::move(scope);
  c.margin.reserve(h_next.size());
  for (const std::optional<double>& next : h_next)
    c.margin.push_back(next ? std::optional<double>(barrier_margin(h, *next, alpha))
                            : std::nullopt);
  return c;
}

std::optional<FactoredProblem::Constraint> judgeability_constraint(
    std::size_t agent, const std::vector<bool>& judgeable) {
  if (std::all_of(judgeable.begin(), judgeable.end(), [](bool j) { return j; }))
    return std::nullopt;
  FactoredProblem::Constraint c;
  c.scope = {agent};
  for (const bool j : judgeable) c.margin.push_back(j ? std::optional<double>(kInf) : std::nullopt);
  return c;
}

double joint_reward(const std::vector<std::vector<double>>& rewards,
                    const JointSpace& joint,
                    std::size_t joint_action) {
  assert(joint.num_agents() == rewards.size());
  double r = 0.0;
  for (std::size_t i = 0; i < rewards.size(); ++i)
    r += rewards[i][joint.component(joint_action, i)];
  return r;
}

DecisionReport decide_factored(const DecisionOracle& judge,
                               const FactoredProblem& problem,
                               const DecisionOptions& options,
                               std::optional<std::size_t> nominal) {
  const LinearClassK alpha(options.alpha0);  // throws std::invalid_argument outside (0, 1)
  DecisionReport report = detail::begin_report(judge, options, nominal);
  check_problem(problem, judge);
  const FallbackPolicy fallback(options.fallback, judge.num_actions());
  StructuredSearch search(problem, judge.utility_sign());
  const Band everything{[](double) { return 0; }};

  using Rule = detail::SearchOutcome::Rule;
  detail::SearchOutcome outcome;
  outcome.admissible = search.count_admissible();
  if (options.algorithm == Algorithm::kFilter && search.admissible(*nominal)) {
    outcome.rule = Rule::kNominalAdmissible;
    outcome.action = *nominal;
  } else if (outcome.admissible > 0 && options.algorithm == Algorithm::kFilter) {
    // As decide(): the closest reward to the nominal's, then the best utility, then the index.
    const double target = search.utility(*nominal);
    const double distance = *search.min_distance(target);
    const double scale = std::max({1.0, std::abs(target), distance});
    const double room = distance + kTieTolerance * scale * 1.001 + slack(scale);
    const Band closest{[=](double x) {
                         if (std::abs(x - target) - distance <= kTieTolerance * scale) return 0;
                         return x < target ? -1 : 1;
                       },
                       target - room, target + room};
    const Band tied = both(closest, tie_band(*search.max_utility(closest)));
    outcome.rule = Rule::kClosestToNominal;
    outcome.closest = search.count(closest);
    outcome.utility_ties = search.count(tied) - 1;
    outcome.action = *search.first(tied);
  } else if (outcome.admissible > 0) {
    const Band tied = tie_band(*search.max_utility(everything));
    outcome.rule = Rule::kBestAdmissible;
    outcome.utility_ties = search.count(tied) - 1;
    outcome.action = *search.first(tied);
  } else if (fallback.declared()) {
    outcome.rule = Rule::kInfeasible;
    outcome.infeasible = fallback.when_infeasible({});
    outcome.action = outcome.infeasible.action;
  } else {
    const double best = search.largest_rank();
    outcome.rule = Rule::kInfeasible;
    outcome.infeasible = FallbackPolicy::largest_margin(search.first_with_rank(best), best);
    outcome.action = outcome.infeasible.action;
  }
  detail::finish_report(judge, alpha, outcome, report);
  return report;
}

bool is_admissible(const FactoredProblem& problem, std::size_t joint_action) {
  std::vector<std::size_t> radices;
  for (const std::vector<double>& r : problem.rewards) radices.push_back(r.size());
  const std::vector<std::size_t> moves = JointSpace(radices).decompose(joint_action);
  for (const FactoredProblem::Constraint& c : problem.constraints) {
    std::size_t key = 0;
    for (const std::size_t i : c.scope) key = key * radices[i] + moves[i];
    if (!admits(c.margin[key])) return false;
  }
  return true;
}

std::optional<std::size_t> most_rewarding_inadmissible(const FactoredProblem& problem) {
  StructuredSearch search(problem, 1.0);
  const std::optional<double> best = search.max_inadmissible_utility();
  if (!best) return std::nullopt;
  return search.first_inadmissible_with(*best);
}

}  // namespace beliefguard
