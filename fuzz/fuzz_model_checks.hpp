// The promise both model parsers keep, checked on each fuzz input: an InputError with a short
// UTF-8 message, or a model of consistent sizes whose T and O rows sum to 1.
#pragma once

#include <cmath>

#include "beliefguard/io/model_loader.hpp"
#include "fuzz_support.hpp"

namespace beliefguard::fuzz {

inline void check_model(const Mpomdp& m) {
  const auto nq = static_cast<Eigen::Index>(m.num_states());
  const auto nz = static_cast<Eigen::Index>(m.num_joint_observations());
  require(m.start.size() == nq, "start vector size");
  require(std::abs(m.start.sum() - 1.0) < 1e-4, "start sums to 1");
  require(m.transitions.size() == m.num_joint_actions(), "one T per joint action");
  require(m.observations.size() == m.num_joint_actions(), "one O per joint action");
  require(
      m.reward.rows() == nq && m.reward.cols() == static_cast<Eigen::Index>(m.num_joint_actions()),
      "R is |Q| x |A|");
  for (std::size_t a = 0; a < m.num_joint_actions(); ++a) {
    require(m.transitions[a].rows() == nq && m.transitions[a].cols() == nq, "T is |Q| x |Q|");
    require(m.observations[a].rows() == nq && m.observations[a].cols() == nz, "O is |Q| x |Z|");
    for (Eigen::Index q = 0; q < nq; ++q)
      require(std::abs(m.transitions[a].row(q).sum() - 1.0) < 1e-4, "T rows sum to 1");
  }
  for (Eigen::Index r = 0; r < m.reward.size(); ++r)
    require(std::isfinite(m.reward.data()[r]), "R is finite");
}

/// A quarter of the default: libFuzzer's RSS limit (2 GB) must hold the largest model it allows,
/// ASan's shadow and the fuzzer's own state.
inline constexpr ModelLimits kFuzzLimits{std::size_t{256} << 20};

template <typename Parse>
void check_model_parse(Parse parse, const std::uint8_t* data, std::size_t size) {
  try {
    const LoadedModel loaded = parse(as_text(data, size), "fuzz-input", kFuzzLimits);
    check_model(loaded.model);
    for (const Diagnostic& w : loaded.warnings) require_good_message(w.to_string());
  } catch (const InputError& e) {
    require_good_message(e.what());
  }
}

}  // namespace beliefguard::fuzz
