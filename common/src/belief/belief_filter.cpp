#include "beliefguard/belief/belief_filter.hpp"

#include <cassert>
#include <sstream>

namespace beliefguard {
namespace {

std::string describe(std::size_t action,
                     std::size_t observation,
                     const std::string& action_name,
                     const std::string& observation_name,
                     double likelihood) {
  std::ostringstream out;
  out.precision(17);
  out << "impossible observation " << observation << " (" << observation_name << ") after action "
      << action << " (" << action_name << "): P(z|b,a) = " << likelihood;
  return out.str();
}

}  // namespace

ImpossibleObservation::ImpossibleObservation(std::size_t action,
                                             std::size_t observation,
                                             const std::string& action_name,
                                             const std::string& observation_name,
                                             double likelihood)
    : std::runtime_error(describe(action, observation, action_name, observation_name, likelihood)),
      action_(action),
      observation_(observation),
      likelihood_(likelihood) {}

void predict_into(const Mpomdp& model, const Belief& b, std::size_t ja, Belief& out) {
  assert(ja < model.num_joint_actions());
  const TransitionMatrix& t = model.transitions[ja];
  assert(b.size() == t.rows());
  out.setZero(t.cols());
  // Scatter each state's mass along its successor row; states with no mass cost nothing,
  // so a concentrated belief touches only the rows it occupies.
  for (Eigen::Index q = 0; q < t.outerSize(); ++q) {
    const double mass = b[q];
    if (mass == 0.0) continue;
    for (TransitionMatrix::InnerIterator it(t, q); it; ++it) out[it.col()] += mass * it.value();
  }
}

Belief predict(const Mpomdp& model, const Belief& b, std::size_t ja) {
  Belief out;
  predict_into(model, b, ja, out);
  return out;
}

Eigen::VectorXd observation_likelihoods(const Mpomdp& model,
                                        const Belief& predicted,
                                        std::size_t ja) {
  assert(ja < model.num_joint_actions());
  // P(z|b,a) = Σ_q' O(q',a,z) (Tᵀ_a b)(q'): one sparse column dot product per observation.
  return model.observations[ja].transpose() * predicted;
}

std::optional<double> correct_into(
    const Mpomdp& model, const Belief& predicted, std::size_t ja, std::size_t jz, Belief& out) {
  assert(ja < model.num_joint_actions() && jz < model.num_joint_observations());
  const ObservationMatrix& o = model.observations[ja];
  out.setZero(predicted.size());
  double likelihood = 0.0;  // P(z|b,a), eq. (1)'s denominator
  for (ObservationMatrix::InnerIterator it(o, static_cast<Eigen::Index>(jz)); it; ++it) {
    const double joint = it.value() * predicted[it.row()];
    out[it.row()] = joint;
    likelihood += joint;
  }
  if (!(likelihood > kMinObservationLikelihood)) return std::nullopt;
  out /= likelihood;
  return likelihood;
}

std::optional<Belief> try_update(const Mpomdp& model,
                                 const Belief& b,
                                 std::size_t ja,
                                 std::size_t jz) {
  Belief predicted;
  predict_into(model, b, ja, predicted);
  Belief out;
  if (!correct_into(model, predicted, ja, jz, out)) return std::nullopt;
  return out;
}

Belief update(const Mpomdp& model, const Belief& b, std::size_t ja, std::size_t jz) {
  Belief predicted;
  predict_into(model, b, ja, predicted);
  Belief out;
  if (const std::optional<double> likelihood = correct_into(model, predicted, ja, jz, out);
      !likelihood) {
    const double p = observation_likelihoods(model, predicted, ja)[static_cast<Eigen::Index>(jz)];
    throw ImpossibleObservation(ja, jz, model.joint_action_name(ja),
                                model.joint_observation_name(jz), p);
  }
  return out;
}

Eigen::VectorXd expected_rewards(const Mpomdp& model, const Belief& b) {
  return model.reward.transpose() * b;
}

}  // namespace beliefguard
