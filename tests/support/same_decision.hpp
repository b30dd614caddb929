// The equality the factored search promises (factored_search.hpp): a report equal to
// enumeration's in everything but the list of candidates, bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard::testing {

inline void expect_same_candidate(const CandidateReport& got, const CandidateReport& want) {
  EXPECT_EQ(got.action, want.action);
  EXPECT_EQ(got.admissible, want.admissible);
  EXPECT_EQ(got.rejected_by, want.rejected_by);
  // Bit for bit, NaN included.
  const auto same = [](const std::optional<double>& x, const std::optional<double>& y) {
    if (x.has_value() != y.has_value()) return false;
    if (!x) return true;
    return (std::isnan(*x) && std::isnan(*y)) || *x == *y;
  };
  EXPECT_TRUE(same(got.h_next, want.h_next));
  EXPECT_TRUE(same(got.margin, want.margin));
  EXPECT_EQ(got.reward, want.reward);
}

/// Everything but the list of candidates: the factored report lists only the nominal and the
/// action, which must equal enumeration's reports of those two.
inline void expect_same_decision(const DecisionReport& got, const DecisionReport& want) {
  EXPECT_EQ(got.action, want.action);
  EXPECT_EQ(got.reason, want.reason);
  EXPECT_EQ(got.feasible, want.feasible);
  EXPECT_EQ(got.filtered, want.filtered);
  EXPECT_EQ(got.num_admissible, want.num_admissible);
  EXPECT_EQ(got.num_candidates, want.num_candidates);
  EXPECT_EQ(got.h, want.h);
  EXPECT_EQ(got.h_by_constraint, want.h_by_constraint);
  EXPECT_EQ(got.nominal, want.nominal);
  expect_same_candidate(got.candidate(got.action), want.candidate(want.action));
  if (want.nominal)
    expect_same_candidate(got.candidate(*got.nominal), want.candidate(*want.nominal));
}

}  // namespace beliefguard::testing
