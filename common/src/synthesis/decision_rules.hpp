// The parts of a decision both searches share (synthesis.cpp enumerates, factored_search.cpp
// searches): the inputs' checks, the judging of one candidate, and the report of what was found,
// so the two give the same report by construction.
#pragma once

#include <cstddef>
#include <optional>

#include "beliefguard/barrier/barrier.hpp"
#include "beliefguard/synthesis/fallback_policy.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard::detail {

/// What a search found, before it is put in words.
struct SearchOutcome {
  enum class Rule { kNominalAdmissible, kBestAdmissible, kClosestToNominal, kInfeasible };
  Rule rule = Rule::kInfeasible;
  std::size_t action = 0;
  std::size_t admissible = 0;    // how many candidates are admissible
  std::size_t closest = 0;       // kClosestToNominal: admissible candidates at the closest reward
  std::size_t utility_ties = 0;  // the others whose utility ties with the chosen one's
  InfeasibleChoice infeasible;   // kInfeasible
};

/// Checks the inputs (std::invalid_argument as decide() documents) and starts the report: the
/// algorithm, the nominal, h per constraint and their minimum.
DecisionReport begin_report(const DecisionOracle& oracle,
                            const DecisionOptions& options,
                            std::optional<std::size_t> nominal);

/// Candidate a against every constraint of the report's oracle: h_next, margin (eq. 5) and
/// admissibility per constraint, and their minimum over constraints (NaN stays NaN).
CandidateReport judge_candidate(const DecisionOracle& oracle,
                                const DecisionReport& report,
                                const LinearClassK& alpha,
                                std::size_t a);

/// Completes the report from the outcome: the action, its reason, the counts, `filtered`, and
/// (when the search judged none one by one) the nominal's and the action's candidate reports.
void finish_report(const DecisionOracle& oracle,
                   const LinearClassK& alpha,
                   const SearchOutcome& outcome,
                   DecisionReport& report);

}  // namespace beliefguard::detail
