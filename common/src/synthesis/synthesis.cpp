// Algorithms 1–3 of the paper (§IV) over a DecisionOracle: evaluate every candidate against every
// constraint, then choose by the algorithm's rule; the tie and infeasible rules are docs/design.md
// §1's.
#include "beliefguard/synthesis/synthesis.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "beliefguard/synthesis/fallback_policy.hpp"
#include "decision_rules.hpp"

namespace beliefguard {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string format(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

std::string describe_margin(const std::optional<double>& margin) {
  return margin.has_value() ? "margin " + format(*margin) : std::string("cannot be judged");
}

std::string constraint_label(const DecisionOracle& oracle, std::size_t k) {
  std::string name = oracle.constraint_name(k);
  return name.empty() ? std::to_string(k) : name;
}

// Lowest index whose utility ties with the best among `pool`; `ties` counts the others tied.
std::size_t best_utility(const std::vector<std::size_t>& pool,
                         const std::vector<double>& utility,
                         std::size_t* ties) {
  assert(!pool.empty());
  double best = -kInf;
  for (const std::size_t a : pool) best = std::max(best, utility[a]);
  std::optional<std::size_t> chosen;
  std::size_t count = 0;
  for (const std::size_t a : pool) {
    if (!ties_with(utility[a], best)) continue;
    if (!chosen) chosen = a;  // pool is in index order: the first tie is the lowest index
    ++count;
  }
  assert(chosen.has_value());
  if (ties != nullptr) *ties = count - 1;
  return *chosen;
}

std::string tie_note(std::size_t ties, const char* rule) {
  if (ties == 0) return {};
  return " (tied with " + std::to_string(ties) + " other" + (ties == 1 ? "" : "s") + "; " + rule +
         ")";
}

// The words for the policy's choice when nothing is admissible; `why` says what was judged.
std::string infeasible_reason(const InfeasibleChoice& choice, const std::string& why) {
  switch (choice.rule) {
    case InfeasibleChoice::Rule::kDeclared:
      return "infeasible: fallback" + why;
    case InfeasibleChoice::Rule::kLargestMargin:
      return "infeasible: largest margin " + format(choice.margin) + why;
    case InfeasibleChoice::Rule::kNoneJudged:
      break;
  }
  return "infeasible: no candidate could be judged; lowest index" + why;
}

}  // namespace

const char* to_string(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kGreedy:
      return "greedy";
    case Algorithm::kPerAgent:
      return "per-agent";
    case Algorithm::kFilter:
      return "filter";
  }
  return "?";
}

const char* to_string(Lookahead lookahead) {
  switch (lookahead) {
    case Lookahead::kPredicted:
      return "predicted";
    case Lookahead::kWorstCase:
      return "worst_case";
    case Lookahead::kPaper:
      return "paper";
  }
  return "?";
}

const char* to_string(Search search) {
  switch (search) {
    case Search::kFactored:
      return "factored";
    case Search::kEnumerate:
      return "enumerate";
  }
  return "?";
}

std::optional<Search> search_from_string(std::string_view text) {
  for (const Search s : {Search::kFactored, Search::kEnumerate})
    if (text == to_string(s)) return s;
  return std::nullopt;
}

std::optional<Algorithm> algorithm_from_string(std::string_view text) {
  for (const Algorithm a : {Algorithm::kGreedy, Algorithm::kPerAgent, Algorithm::kFilter})
    if (text == to_string(a)) return a;
  return std::nullopt;
}

std::optional<Lookahead> lookahead_from_string(std::string_view text) {
  for (const Lookahead l : {Lookahead::kPredicted, Lookahead::kWorstCase, Lookahead::kPaper})
    if (text == to_string(l)) return l;
  return std::nullopt;
}

namespace {

// A caller's bad input: thrown before anything is evaluated.
void check_decision_inputs(const DecisionOracle& oracle,
                           const DecisionOptions& options,
                           std::optional<std::size_t> nominal) {
  const std::size_t n = oracle.num_actions();
  const std::size_t num_constraints = oracle.num_constraints();
  if (n == 0) throw std::invalid_argument("decide: the model has no joint actions");
  if (options.algorithm != Algorithm::kPerAgent && num_constraints > 1)
    throw std::invalid_argument(std::string("decide: ") + to_string(options.algorithm) +
                                " judges one composed barrier, but the oracle has " +
                                std::to_string(num_constraints) + " constraints");
  if (options.algorithm == Algorithm::kFilter && !nominal)
    throw std::invalid_argument("decide: the filter algorithm needs a nominal action");
  if (nominal && *nominal >= n)
    throw std::invalid_argument("decide: nominal action " + std::to_string(*nominal) +
                                " out of range (" + std::to_string(n) + " joint actions)");
}

// The min over constraints, where a value some constraint cannot give is unknown, not a number,
// and a NaN one stays NaN (std::min would drop it when it comes second).
void lower(std::optional<double>& current, const std::optional<double>& value) {
  if (!current) return;
  if (!value) {
    current.reset();
    return;
  }
  if (std::isnan(*current)) return;
  current = std::isnan(*value) ? *value : std::min(*current, *value);
}

std::string reason_of(const detail::SearchOutcome& outcome,
                      const DecisionOracle& oracle,
                      const DecisionReport& report) {
  using Rule = detail::SearchOutcome::Rule;
  const double sign = oracle.utility_sign();
  switch (outcome.rule) {
    case Rule::kNominalAdmissible:
      return "nominal admissible";
    case Rule::kBestAdmissible: {
      const std::size_t num_constraints = oracle.num_constraints();
      std::string reason = std::string(to_string(report.algorithm)) + ": " +
                           (sign > 0 ? "highest reward" : "lowest cost") + " among " +
                           std::to_string(outcome.admissible) + " admissible";
      if (report.algorithm == Algorithm::kPerAgent)
        reason += " under " + std::to_string(num_constraints) + " constraint" +
                  (num_constraints == 1 ? "" : "s");
      return reason + tie_note(outcome.utility_ties, "lowest index");
    }
    case Rule::kClosestToNominal:
      return "nominal rejected (" + describe_margin(report.candidate(*report.nominal).margin) +
             "); closest admissible reward among " + std::to_string(outcome.admissible) +
             " admissible" +
             tie_note(outcome.closest - 1, outcome.utility_ties == 0
                                               ? (sign > 0 ? "higher reward" : "lower cost")
                                               : "lowest index");
    case Rule::kInfeasible:
      break;
  }
  std::string nominal_note;
  if (report.algorithm == Algorithm::kFilter)
    nominal_note = "; nominal " + describe_margin(report.candidate(*report.nominal).margin);
  return infeasible_reason(
      outcome.infeasible,
      " (no admissible action among " + std::to_string(report.num_candidates) + nominal_note + ")");
}

// Algorithm 3 with the nominal rejected and some action admissible: the admissible action whose
// reward is closest to the nominal's, then the best utility among the closest, then the lowest
// index.
void choose_closest_to_nominal(const std::vector<std::size_t>& admissible,
                               const std::vector<double>& utility,
                               const DecisionReport& report,
                               detail::SearchOutcome& outcome) {
  // argmin (r − r_n)² is argmin |r − r_n|; comparing distances keeps the tie tolerance in the
  // rewards' own scale (squares would shrink it for small differences).
  const double r_n = report.candidates[*report.nominal].reward;
  double best_distance = kInf;
  for (const std::size_t a : admissible)
    best_distance = std::min(best_distance, std::abs(report.candidates[a].reward - r_n));
  const double scale = std::max({1.0, std::abs(r_n), best_distance});
  std::vector<std::size_t> closest;
  for (const std::size_t a : admissible)
    if (std::abs(report.candidates[a].reward - r_n) - best_distance <= kTieTolerance * scale)
      closest.push_back(a);
  outcome.rule = detail::SearchOutcome::Rule::kClosestToNominal;
  outcome.closest = closest.size();
  outcome.action = best_utility(closest, utility, &outcome.utility_ties);
}

}  // namespace

namespace detail {

DecisionReport begin_report(const DecisionOracle& oracle,
                            const DecisionOptions& options,
                            std::optional<std::size_t> nominal) {
  check_decision_inputs(oracle, options, nominal);
  (void)FallbackPolicy(options.fallback, oracle.num_actions());  // throws out of range
  assert(oracle.utility_sign() == 1.0 || oracle.utility_sign() == -1.0);
  const std::size_t num_constraints = oracle.num_constraints();
  DecisionReport report;
  report.algorithm = options.algorithm;
  report.nominal = nominal;
  report.num_candidates = oracle.num_actions();
  report.h = kInf;
  report.h_by_constraint.resize(num_constraints);
  for (std::size_t k = 0; k < num_constraints; ++k) {
    report.h_by_constraint[k] = oracle.h(k);
    report.h = std::min(report.h, report.h_by_constraint[k]);
  }
  return report;
}

CandidateReport judge_candidate(const DecisionOracle& oracle,
                                const DecisionReport& report,
                                const LinearClassK& alpha,
                                std::size_t a) {
  const std::size_t num_constraints = oracle.num_constraints();
  CandidateReport c;
  c.action = a;
  c.reward = oracle.reward(a);
  c.h_next_by_constraint.resize(num_constraints);
  c.margin_by_constraint.resize(num_constraints);
  c.h_next = kInf;
  c.margin = kInf;
  c.admissible = true;
  for (std::size_t k = 0; k < num_constraints; ++k) {
    const std::optional<double> h_next = oracle.h_next(a, k);
    std::optional<double> margin;
    if (h_next) margin = barrier_margin(report.h_by_constraint[k], *h_next, alpha);
    c.h_next_by_constraint[k] = h_next;
    c.margin_by_constraint[k] = margin;
    lower(c.h_next, h_next);
    lower(c.margin, margin);
    // `margin >= 0` is false for NaN, so a broken value is never admissible.
    const bool ok = margin.has_value() && *margin >= 0.0;
    if (!ok) {
      c.admissible = false;
      if (report.algorithm == Algorithm::kPerAgent)
        c.rejected_by.push_back(constraint_label(oracle, k));
    }
  }
  return c;
}

void finish_report(const DecisionOracle& oracle,
                   const LinearClassK& alpha,
                   const SearchOutcome& outcome,
                   DecisionReport& report) {
  if (report.candidates.empty()) {
    std::vector<std::size_t> judged{outcome.action};
    if (report.nominal && *report.nominal != outcome.action) judged.push_back(*report.nominal);
    std::sort(judged.begin(), judged.end());
    for (const std::size_t a : judged)
      report.candidates.push_back(judge_candidate(oracle, report, alpha, a));
  }
  report.action = outcome.action;
  report.num_admissible = outcome.admissible;
  report.feasible = outcome.admissible > 0;
  report.reason = reason_of(outcome, oracle, report);
  report.filtered = report.nominal.has_value() && report.action != *report.nominal;
}

}  // namespace detail

const CandidateReport& DecisionReport::candidate(std::size_t a) const {
  const auto it = std::lower_bound(
      candidates.begin(), candidates.end(), a,
      [](const CandidateReport& c, std::size_t wanted) { return c.action < wanted; });
  if (it == candidates.end() || it->action != a)
    throw std::logic_error("decision report: candidate " + std::to_string(a) +
                           " was not judged one by one");
  return *it;
}

DecisionReport decide(const DecisionOracle& oracle,
                      const DecisionOptions& options,
                      std::optional<std::size_t> nominal) {
  const LinearClassK alpha(options.alpha0);  // throws std::invalid_argument outside (0, 1)
  DecisionReport report = detail::begin_report(oracle, options, nominal);
  const std::size_t n = oracle.num_actions();
  const FallbackPolicy fallback(options.fallback, n);
  const double sign = oracle.utility_sign();

  std::vector<double> utility(n);
  std::vector<std::size_t> admissible;
  report.candidates.reserve(n);
  for (std::size_t a = 0; a < n; ++a) {
    report.candidates.push_back(detail::judge_candidate(oracle, report, alpha, a));
    utility[a] = sign * report.candidates[a].reward;
    if (report.candidates[a].admissible) admissible.push_back(a);
  }

  using Rule = detail::SearchOutcome::Rule;
  detail::SearchOutcome outcome;
  outcome.admissible = admissible.size();
  if (options.algorithm == Algorithm::kFilter && report.candidates[*nominal].admissible) {
    outcome.rule = Rule::kNominalAdmissible;
    outcome.action = *nominal;
  } else if (!admissible.empty() && options.algorithm == Algorithm::kFilter) {
    choose_closest_to_nominal(admissible, utility, report, outcome);
  } else if (!admissible.empty()) {
    outcome.rule = Rule::kBestAdmissible;
    outcome.action = best_utility(admissible, utility, &outcome.utility_ties);
  } else {
    std::vector<std::optional<double>> margins;
    margins.reserve(n);
    for (const CandidateReport& c : report.candidates) margins.push_back(c.margin);
    outcome.rule = Rule::kInfeasible;
    outcome.infeasible = fallback.when_infeasible(margins);
    outcome.action = outcome.infeasible.action;
  }
  detail::finish_report(oracle, alpha, outcome, report);
  return report;
}

std::optional<std::size_t> most_rewarding_inadmissible(const DecisionReport& report) {
  std::optional<std::size_t> best;
  for (const CandidateReport& c : report.candidates)
    if (!c.admissible && (!best || c.reward > report.candidates[*best].reward)) best = c.action;
  return best;
}

}  // namespace beliefguard
