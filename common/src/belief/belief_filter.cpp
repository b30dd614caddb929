#include "beliefguard/belief/belief_filter.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cstdint>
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

// Calls f(q, v(q)) for every q with v(q) != 0, in increasing q. Eight entries are tested at a
// time with one OR of their bits (the sign bit shifted out, so -0.0 counts as zero, as with
// == 0.0): the states without mass of a concentrated belief cost a fraction of a branch each.
template <class F>
void for_each_nonzero(const Eigen::VectorXd& v, F&& f) {
  constexpr Eigen::Index kBlock = 8;
  const double* p = v.data();
  const Eigen::Index n = v.size();
  // The bits of v(k) with the sign shifted out: zero exactly when v(k) == 0.0.
  auto bits = [p](Eigen::Index k) { return std::bit_cast<std::uint64_t>(p[k]) << 1; };
  Eigen::Index q = 0;
  for (; q + kBlock <= n; q += kBlock) {
    if ((bits(q) | bits(q + 1) | bits(q + 2) | bits(q + 3) | bits(q + 4) | bits(q + 5) |
         bits(q + 6) | bits(q + 7)) == 0)
      continue;
    for (Eigen::Index k = q; k < q + kBlock; ++k)
      if (bits(k) != 0) f(k, p[k]);
  }
  for (; q < n; ++q)
    if (bits(q) != 0) f(q, p[q]);
}

// out += Tᵀ b: each state's mass scattered along its successor row, states in increasing order
// (so every out(q') adds its terms in the same order, whichever caller). States without mass
// cost nothing, so a concentrated belief touches only the rows it occupies.
void scatter_rows(const TransitionMatrix& t, const Belief& b, Belief& out) {
  const auto* begin = t.outerIndexPtr();
  const auto* col = t.innerIndexPtr();
  const double* value = t.valuePtr();
  double* o = out.data();
  for_each_nonzero(b, [&](Eigen::Index q, double mass) {
    for (auto k = begin[q]; k < begin[q + 1]; ++k) o[col[k]] += mass * value[k];
  });
}

// Eq. (1)'s correction in place: v holds Tᵀ_a b on entry and O(·,a,z) ∘ Tᵀ_a b / P(z|b,a) on
// return. P(z|b,a) adds the column's terms in increasing state order, as a walk of the whole
// column would; the zero terms it leaves out change no bit of the sum.
std::optional<double> correct_in_place(const ObservationMatrix& o, Eigen::Index z, Belief& v) {
  const auto begin = o.outerIndexPtr()[z];
  const Eigen::Index count = o.outerIndexPtr()[z + 1] - begin;
  const auto* row = o.innerIndexPtr() + begin;
  const double* value = o.valuePtr() + begin;
  const Eigen::Index n = v.size();
  double* out = v.data();
  double likelihood = 0.0;  // P(z|b,a), eq. (1)'s denominator
  if (count == n) {
    // Every state can show z (fireFighting's O is dense): O(q',a,z) is value[q'], and only the
    // predicted belief's support is visited, not |Q| entries.
    for_each_nonzero(v, [&](Eigen::Index q, double predicted) {
      assert(row[q] == q);
      const double joint = value[q] * predicted;
      out[q] = joint;
      likelihood += joint;
    });
    if (!(likelihood > kMinObservationLikelihood)) return std::nullopt;
    for_each_nonzero(v, [&](Eigen::Index q, double joint) { out[q] = joint / likelihood; });
    return likelihood;
  }
  // A sparse column: walk it, zeroing the states between its entries (z cannot be seen there).
  Eigen::Index next = 0;
  for (Eigen::Index k = 0; k < count; ++k) {
    const Eigen::Index q = row[k];
    if (q != next) [[unlikely]]
      std::fill(out + next, out + q, 0.0);
    next = q + 1;
    const double joint = value[k] * out[q];
    out[q] = joint;
    likelihood += joint;
  }
  std::fill(out + next, out + n, 0.0);
  if (!(likelihood > kMinObservationLikelihood)) return std::nullopt;
  if (2 * count > n)
    v /= likelihood;  // vectorised: two divisions an instruction beat one an entry
  else
    for (Eigen::Index k = 0; k < count; ++k) out[row[k]] /= likelihood;
  return likelihood;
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
  assert(&out != &b);
  out.setZero(t.cols());
  scatter_rows(t, b, out);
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
  out = predicted;
  return correct_in_place(model.observations[ja], static_cast<Eigen::Index>(jz), out);
}

std::optional<double> update_into(
    const Mpomdp& model, const Belief& b, std::size_t ja, std::size_t jz, Belief& out) {
  assert(ja < model.num_joint_actions() && jz < model.num_joint_observations());
  predict_into(model, b, ja, out);
  return correct_in_place(model.observations[ja], static_cast<Eigen::Index>(jz), out);
}

std::optional<Belief> try_update(const Mpomdp& model,
                                 const Belief& b,
                                 std::size_t ja,
                                 std::size_t jz) {
  Belief out;
  if (!update_into(model, b, ja, jz, out)) return std::nullopt;
  return out;
}

Belief update(const Mpomdp& model, const Belief& b, std::size_t ja, std::size_t jz) {
  Belief out;
  if (!update_into(model, b, ja, jz, out)) {
    const double p =
        observation_likelihoods(model, predict(model, b, ja), ja)[static_cast<Eigen::Index>(jz)];
    throw ImpossibleObservation(ja, jz, model.joint_action_name(ja),
                                model.joint_observation_name(jz), p);
  }
  return out;
}

Eigen::VectorXd expected_rewards(const Mpomdp& model, const Belief& b) {
  return model.reward.transpose() * b;
}

}  // namespace beliefguard
