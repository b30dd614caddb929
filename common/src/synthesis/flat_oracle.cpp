// DecisionOracle over a flat MPOMDP: one prediction per candidate shared by every constraint,
// worst_case from all observations' posterior atom masses at once (no posterior is formed).
#include "beliefguard/synthesis/flat_oracle.hpp"

#include <algorithm>
#include <cassert>
#include <limits>
#include <span>
#include <stdexcept>

namespace beliefguard {
namespace {

void check_belief(const Mpomdp& model, const Belief& b, const char* what) {
  if (static_cast<std::size_t>(b.size()) != model.num_states())
    throw std::invalid_argument(std::string("FlatOracle: ") + what + " has " +
                                std::to_string(b.size()) + " entries, the model has " +
                                std::to_string(model.num_states()) + " states");
}

}  // namespace

FlatOracle::FlatOracle(const Mpomdp& model,
                       std::vector<NamedBarrier> constraints,
                       Lookahead lookahead,
                       const Belief& belief,
                       const PreviousStep* previous)
    : model_(model),
      constraints_(std::move(constraints)),
      lookahead_(lookahead),
      belief_(belief),
      previous_(previous),
      cache_(model.num_joint_actions()) {
  assert(model_.transitions.size() == model_.num_joint_actions());
  assert(model_.observations.size() == model_.num_joint_actions());
  check_belief(model_, belief_, "belief");
  if (previous_ != nullptr) {
    check_belief(model_, previous_->belief, "previous belief");
    if (previous_->observation >= model_.num_joint_observations())
      throw std::invalid_argument("FlatOracle: previous observation " +
                                  std::to_string(previous_->observation) + " out of range (" +
                                  std::to_string(model_.num_joint_observations()) +
                                  " joint observations)");
  }
  for (const NamedBarrier& c : constraints_)
    if (c.barrier.min_states() > model_.num_states())
      throw std::invalid_argument("FlatOracle: barrier " + c.barrier.to_string() + " uses state " +
                                  std::to_string(c.barrier.min_states() - 1) +
                                  " but the model has " + std::to_string(model_.num_states()) +
                                  " states");

  rewards_ = expected_rewards(model_, belief_);
  const Belief& judged = uses_previous() ? previous_->belief : belief_;
  h_now_.reserve(constraints_.size());
  for (const NamedBarrier& c : constraints_) h_now_.push_back(c.barrier.evaluate(judged));

  if (lookahead_ == Lookahead::kWorstCase) {
    atom_offset_.push_back(0);
    std::size_t max_atoms = 0;
    for (const NamedBarrier& c : constraints_) {
      atom_offset_.push_back(atom_offset_.back() + c.barrier.atoms().size());
      max_atoms = std::max(max_atoms, c.barrier.atoms().size());
    }
    const auto q = static_cast<Eigen::Index>(model_.num_states());
    atom_indicator_ = Eigen::MatrixXd::Zero(q, static_cast<Eigen::Index>(atom_offset_.back()));
    for (std::size_t k = 0; k < constraints_.size(); ++k) {
      const std::vector<BarrierAtom>& atoms = constraints_[k].barrier.atoms();
      for (std::size_t i = 0; i < atoms.size(); ++i)
        for (const std::size_t s : atoms[i].states)
          atom_indicator_(static_cast<Eigen::Index>(s),
                          static_cast<Eigen::Index>(atom_offset_[k] + i)) = 1.0;
    }
    scratch_atom_masses_.resize(max_atoms);
  }
}

std::size_t FlatOracle::num_actions() const { return model_.num_joint_actions(); }
std::size_t FlatOracle::num_constraints() const { return constraints_.size(); }
std::string FlatOracle::constraint_name(std::size_t k) const { return constraints_.at(k).name; }
double FlatOracle::reward(std::size_t a) const { return rewards_(static_cast<Eigen::Index>(a)); }
double FlatOracle::utility_sign() const { return model_.utility_sign(); }
double FlatOracle::h(std::size_t k) const { return h_now_.at(k); }

std::optional<double> FlatOracle::h_next(std::size_t a, std::size_t k) const {
  if (k >= constraints_.size())
    throw std::out_of_range("FlatOracle::h_next: constraint " + std::to_string(k) +
                            " out of range");
  return next_values(a)[k];
}

const std::vector<std::optional<double>>& FlatOracle::next_values(std::size_t a) const {
  if (a >= cache_.size())
    throw std::out_of_range("FlatOracle::h_next: action " + std::to_string(a) + " out of range");
  std::optional<std::vector<std::optional<double>>>& slot = cache_[a];
  if (slot) return *slot;
  std::vector<std::optional<double>> values(constraints_.size());
  if (!constraints_.empty()) {
    switch (lookahead_) {
      case Lookahead::kWorstCase:
        evaluate_worst_case(a, values);
        break;
      case Lookahead::kPaper:
        if (previous_ != nullptr) {
          predict_into(model_, previous_->belief, a, scratch_predicted_);
          if (correct_into(model_, scratch_predicted_, a, previous_->observation,
                           scratch_updated_)) {
            for (std::size_t k = 0; k < constraints_.size(); ++k)
              values[k] = constraints_[k].barrier.evaluate(scratch_updated_);
          }  // else z^t is impossible under a: every constraint stays nullopt (not admissible)
          break;
        }
        [[fallthrough]];  // first decision: nothing observed yet, judge the prediction
      case Lookahead::kPredicted:
        predict_into(model_, belief_, a, scratch_predicted_);
        for (std::size_t k = 0; k < constraints_.size(); ++k)
          values[k] = constraints_[k].barrier.evaluate(scratch_predicted_);
        break;
    }
  }
  slot = std::move(values);
  return *slot;
}

// For every atom and every z at once: P_{b'_z}(S) = (O_aᵀ (pred ⊙ 1_S))_z / (O_aᵀ pred)_z, the
// same ratio the update would normalise by, without forming any posterior.
void FlatOracle::evaluate_worst_case(std::size_t a, std::vector<std::optional<double>>& out) const {
  predict_into(model_, belief_, a, scratch_predicted_);
  const ObservationMatrix& o = model_.observations[a];
  scratch_likelihoods_.noalias() = o.transpose() * scratch_predicted_;
  scratch_weighted_.noalias() = scratch_predicted_.asDiagonal() * atom_indicator_;
  scratch_masses_.noalias() = o.transpose() * scratch_weighted_;
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    const std::size_t begin = atom_offset_[k];
    const std::size_t count = atom_offset_[k + 1] - begin;
    std::optional<double> worst;
    for (Eigen::Index z = 0; z < scratch_likelihoods_.size(); ++z) {
      const double likelihood = scratch_likelihoods_(z);
      if (!(likelihood > kWorstCaseMinLikelihood)) continue;
      for (std::size_t i = 0; i < count; ++i)
        scratch_atom_masses_[i] =
            scratch_masses_(z, static_cast<Eigen::Index>(begin + i)) / likelihood;
      const double h = constraints_[k].barrier.compose(
          std::span<const double>(scratch_atom_masses_.data(), count));
      worst = worst ? std::min(*worst, h) : h;
    }
    out[k] = worst;  // nullopt when no observation is likely enough to judge by
  }
}

}  // namespace beliefguard
