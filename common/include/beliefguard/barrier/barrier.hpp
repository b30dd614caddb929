// Discrete-time barrier functions on beliefs (paper §III–IV): linear atoms over state sets
// composed with AND = min, OR = max, NOT = −h (Proposition 1), and the class-K function α.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace beliefguard {

namespace detail {
struct BarrierNode;
struct BarrierIndex;
}  // namespace detail

/// One linear atom: `at_least` is P_b(S) − p, `at_most` is p − P_b(S).
struct BarrierAtom {
  enum class Kind { kAtLeast, kAtMost };
  Kind kind = Kind::kAtLeast;
  std::vector<std::size_t> states;  // S, sorted, unique
  double p = 0.0;                   // in [0, 1]

  /// The atom's value given P_b(S).
  double value(double mass) const { return kind == Kind::kAtLeast ? mass - p : p - mass; }
};

/// A composed barrier h: B → ℝ. Immutable value type (cheap to copy: shares its tree).
class Barrier {
 public:
  /// `states` may be given in any order and with repeats (stored sorted, unique).
  /// Throws std::invalid_argument unless 0 ≤ p ≤ 1.
  static Barrier at_least(std::vector<std::size_t> states, double p);
  static Barrier at_most(std::vector<std::size_t> states, double p);
  /// AND: min of the parts. Throws std::invalid_argument when `parts` is empty.
  static Barrier all(std::vector<Barrier> parts);
  /// OR: max of the parts. Throws std::invalid_argument when `parts` is empty.
  static Barrier any(std::vector<Barrier> parts);
  /// NOT: −h.
  static Barrier negate(Barrier part);

  /// h(b) for a flat belief (|Q|). Throws std::invalid_argument when b.size() < min_states().
  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& b) const;

  /// The distinct atoms, in a fixed order (depth-first, first occurrence).
  const std::vector<BarrierAtom>& atoms() const;
  /// h from the atoms' masses P_b(S_i) (same order as atoms()); lets a model compute the
  /// masses its own way (e.g. for all observations at once) and compose them here.
  /// Asserts atom_masses.size() == atoms().size(); allocates nothing.
  double compose(std::span<const double> atom_masses) const;

  /// e.g. `all(at_least({0}, 0.2), not(at_most({3,4}, 0.1)))`.
  std::string to_string() const;

  /// Highest state index used + 1 (0 when none): callers check it against |Q|.
  std::size_t min_states() const;

 private:
  explicit Barrier(std::shared_ptr<const detail::BarrierNode> root);
  std::shared_ptr<const detail::BarrierNode> root_;
  std::shared_ptr<const detail::BarrierIndex> index_;  // atoms, leaf → atom map, min_states
};

/// Linear class-K function α(r) = α0·r with 0 < α0 < 1 (so α(r) < r for r > 0).
class LinearClassK {
 public:
  /// Throws std::invalid_argument unless 0 < alpha0 < 1.
  explicit LinearClassK(double alpha0);
  double alpha0() const { return alpha0_; }
  double operator()(double r) const { return alpha0_ * r; }

 private:
  double alpha0_;
};

/// The DTBF step condition h(b⁺) − h(b) ≥ −α(h(b)), written as margin ≥ 0.
inline double barrier_margin(double h_now, double h_next, const LinearClassK& alpha) {
  return h_next - h_now + alpha(h_now);
}
inline bool is_admissible(double h_now, double h_next, const LinearClassK& alpha) {
  return barrier_margin(h_now, h_next, alpha) >= 0.0;
}

}  // namespace beliefguard
