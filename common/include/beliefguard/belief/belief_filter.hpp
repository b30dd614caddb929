// The joint-belief filter (paper eq. 1) on flat models: prediction, observation likelihood,
// Bayesian update, expected reward. Pure functions of (model, belief); nothing is kept between
// calls.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>

#include "beliefguard/model/mpomdp.hpp"

namespace beliefguard {

/// A joint belief over the model's states (|Q|).
using Belief = Eigen::VectorXd;

/// An observation whose likelihood P(z|b,a) is at most kMinObservationLikelihood is impossible:
/// dividing by it would give NaN or garbage, so the update refuses (MADP would keep the old
/// belief, AI-Toolbox would return NaN; both hide a model/sensor mismatch).
inline constexpr double kMinObservationLikelihood = 1e-300;

class ImpossibleObservation : public std::runtime_error {
 public:
  ImpossibleObservation(std::size_t action,
                        std::size_t observation,
                        const std::string& action_name,
                        const std::string& observation_name,
                        double likelihood);
  std::size_t action() const { return action_; }
  std::size_t observation() const { return observation_; }
  double likelihood() const { return likelihood_; }

 private:
  std::size_t action_;
  std::size_t observation_;
  double likelihood_;
};

/// b⁺ = Tᵀ_a b: the distribution of the next state before observing (|Q|).
Belief predict(const Mpomdp& model, const Belief& b, std::size_t ja);
/// The same into a caller-owned vector (resized as needed), for hot loops.
void predict_into(const Mpomdp& model, const Belief& b, std::size_t ja, Belief& out);

/// P(z | b, a) for every joint observation z, from the predicted belief Tᵀ_a b (|Z|).
Eigen::VectorXd observation_likelihoods(const Mpomdp& model,
                                        const Belief& predicted,
                                        std::size_t ja);

/// Paper eq. (1): b'(q') = O(q',a,z) Σ_q T(q,a,q') b(q) / P(z|b,a).
/// Throws ImpossibleObservation when P(z|b,a) ≤ kMinObservationLikelihood.
Belief update(const Mpomdp& model, const Belief& b, std::size_t ja, std::size_t jz);
/// The same, returning nullopt for an impossible observation.
std::optional<Belief> try_update(const Mpomdp& model,
                                 const Belief& b,
                                 std::size_t ja,
                                 std::size_t jz);
/// Update from an already predicted belief Tᵀ_a b into `out`; returns P(z|b,a), or nullopt
/// (leaving `out` unspecified) for an impossible observation.
std::optional<double> correct_into(
    const Mpomdp& model, const Belief& predicted, std::size_t ja, std::size_t jz, Belief& out);
/// update() into a caller-owned vector (resized as needed; not `b` itself), for hot loops:
/// returns P(z|b,a), or nullopt (leaving `out` unspecified) for an impossible observation. The
/// same to the bit as predict_into then correct_into, without the intermediate vector.
std::optional<double> update_into(
    const Mpomdp& model, const Belief& b, std::size_t ja, std::size_t jz, Belief& out);

/// r(b, a) = Σ_q b(q) R(q, a) for every joint action, in the file's own values (|A|).
Eigen::VectorXd expected_rewards(const Mpomdp& model, const Belief& b);

}  // namespace beliefguard
