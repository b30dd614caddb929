// The three one-step greedy algorithms of the paper (§IV): Algorithm 1 (safe synthesis),
// Algorithm 2 (per-agent barriers), Algorithm 3 (safety filter of a nominal action).
// They see the world only through DecisionOracle, so flat models and the factored grid share them.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "beliefguard/barrier/barrier.hpp"

namespace beliefguard {

enum class Algorithm { kGreedy, kPerAgent, kFilter };
/// What b⁺ is for a candidate action (docs/design.md §1).
enum class Lookahead { kPredicted, kWorstCase, kPaper };
/// How the decision finds its action: by a search over the model's structure (factored_search.hpp)
/// or by judging every joint action (the reference). Both choose the same action with the same
/// report; a flat model has no structure to search, so both enumerate.
enum class Search { kFactored, kEnumerate };

const char* to_string(Algorithm algorithm);  // "greedy" | "per-agent" | "filter"
const char* to_string(Lookahead lookahead);  // "predicted" | "worst_case" | "paper"
const char* to_string(Search search);        // "factored" | "enumerate"
std::optional<Algorithm> algorithm_from_string(std::string_view text);
std::optional<Lookahead> lookahead_from_string(std::string_view text);
std::optional<Search> search_from_string(std::string_view text);

/// Everything a decision needs about the current belief, computed by the model's side.
/// Constraint k is one barrier h_k (one for greedy/filter; one per constrained agent for
/// per-agent).
class DecisionOracle {
 public:
  virtual ~DecisionOracle() = default;
  virtual std::size_t num_actions() const = 0;
  virtual std::size_t num_constraints() const = 0;
  /// The agent's name for per-agent constraints; empty for a single team barrier.
  virtual std::string constraint_name(std::size_t k) const = 0;
  /// r(b, a) in the model's own values (a cost model returns costs).
  virtual double reward(std::size_t a) const = 0;
  /// +1 when higher reward() is better, −1 for costs.
  virtual double utility_sign() const = 0;
  /// h_k at the belief the step is judged from.
  virtual double h(std::size_t k) const = 0;
  /// h_k(b⁺) for candidate a under the oracle's lookahead; nullopt when the candidate cannot
  /// be judged (e.g. `paper` lookahead and the latest observation is impossible under a).
  virtual std::optional<double> h_next(std::size_t a, std::size_t k) const = 0;
};

struct DecisionOptions {
  Algorithm algorithm = Algorithm::kGreedy;
  double alpha0 = 0.3;
  /// The declared fallback; FallbackPolicy::when_infeasible says what is returned (with feasible =
  /// false) when no action is admissible.
  std::optional<std::size_t> fallback;
};

struct CandidateReport {
  std::size_t action = 0;
  std::optional<double> h_next;  // min over constraints
  std::optional<double> margin;  // min over constraints: h(b⁺) − h(b) + α(h(b))
  double reward = 0.0;           // model's own values
  bool admissible = false;
  std::vector<std::string> rejected_by;  // per-agent only: names of rejecting constraints
  std::vector<std::optional<double>> h_next_by_constraint;
  std::vector<std::optional<double>> margin_by_constraint;
};

struct DecisionReport {
  Algorithm algorithm = Algorithm::kGreedy;
  double h = 0.0;  // min over constraints (0 constraints: +inf)
  std::vector<double> h_by_constraint;
  std::optional<std::size_t> nominal;
  std::size_t action = 0;
  bool filtered = false;           // nominal present and action != nominal
  bool feasible = false;           // some candidate admissible
  std::string reason;              // why this action, in words
  std::size_t num_candidates = 0;  // joint actions judged or searched
  std::size_t num_admissible = 0;
  /// The candidates judged one by one, in index order: every joint action under enumeration; the
  /// nominal and the chosen action under a factored search.
  std::vector<CandidateReport> candidates;

  /// Candidate a's report; throws std::logic_error when a was not judged one by one.
  const CandidateReport& candidate(std::size_t a) const;
};

/// Runs the chosen algorithm. Throws std::invalid_argument for bad options (α0 outside (0,1),
/// filter without a nominal, nominal/fallback out of range, an oracle with no actions, or
/// greedy/filter given more than one constraint: those must be composed into one h first,
/// since eq. (10)/(11) judge the composed h, not each part).
///
/// Every candidate is evaluated (the report is complete: the reference decide_factored equals). A
/// constraint's margin is h_k(b⁺) − h_k(b) + α0·h_k(b); a nullopt h_next (candidate cannot be
/// judged) is not admissible and counts as −∞, and so does a NaN margin. With zero constraints
/// every action is admissible, h = h_next = margin = +∞.
/// Rewards are compared as utilities (utility_sign()·reward), so cost models are minimised.
DecisionReport decide(const DecisionOracle& oracle,
                      const DecisionOptions& options,
                      std::optional<std::size_t> nominal);

/// The inadmissible candidate of highest reward in a complete report (decide()'s; the lowest index
/// among equals), nullopt when every candidate is admissible.
std::optional<std::size_t> most_rewarding_inadmissible(const DecisionReport& report);

/// Values within kTieTolerance·max(1, |best|) of each other are ties.
inline constexpr double kTieTolerance = 1e-12;
/// x ties with the best value (docs/design.md §1).
inline bool ties_with(double x, double best) {
  return std::abs(x - best) <= kTieTolerance * std::max(1.0, std::abs(best));
}

}  // namespace beliefguard
