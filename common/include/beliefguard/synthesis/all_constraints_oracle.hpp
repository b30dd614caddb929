// Algorithm 2's admissible set as one constraint, so Algorithm 3 can filter a nominal action
// against several barriers (e.g. one per carrier). Shared by the in-process mission and the arbiter
// so their decisions agree bit for bit.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "beliefguard/barrier/barrier.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard {

/// h = 0 and h_next(a) = min_k margin_k(a), hence the core's margin h_next − 0 + α(0) is exactly
/// min_k margin_k(a): admissible here iff admissible for every inner constraint. The h values it
/// reports are not barriers; callers record the inner h_k themselves.
class AllConstraintsOracle final : public DecisionOracle {
 public:
  AllConstraintsOracle(const DecisionOracle& inner, double alpha0)
      : inner_(inner), alpha_(alpha0) {}
  std::size_t num_actions() const override { return inner_.num_actions(); }
  std::size_t num_constraints() const override { return 1; }
  std::string constraint_name(std::size_t) const override { return "carriers"; }
  double reward(std::size_t a) const override { return inner_.reward(a); }
  double utility_sign() const override { return inner_.utility_sign(); }
  double h(std::size_t) const override { return 0.0; }
  std::optional<double> h_next(std::size_t a, std::size_t) const override {
    double worst = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < inner_.num_constraints(); ++k) {
      const std::optional<double> next = inner_.h_next(a, k);
      if (!next) return std::nullopt;
      const double margin = barrier_margin(inner_.h(k), *next, alpha_);
      // A NaN margin (a broken model) makes the whole NaN: never admissible.
      worst = std::isnan(margin) || std::isnan(worst) ? margin + worst : std::min(worst, margin);
    }
    return worst;
  }

 private:
  const DecisionOracle& inner_;
  LinearClassK alpha_;
};

}  // namespace beliefguard
