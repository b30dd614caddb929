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

// Candidate a against every constraint: h_next, margin (eq. 5) and admissibility per constraint,
// and their minimum over constraints.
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
    // The min over constraints of a value some constraint cannot give is unknown, not a number.
    if (!h_next)
      c.h_next.reset();
    else if (c.h_next)
      c.h_next = std::min(*c.h_next, *h_next);
    if (!margin)
      c.margin.reset();
    else if (c.margin)
      c.margin = std::min(*c.margin, *margin);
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

// Algorithm 3 with the nominal rejected and some action admissible: the admissible action whose
// reward is closest to the nominal's. False when nothing is admissible.
bool choose_closest_to_nominal(const std::vector<std::size_t>& admissible,
                               const std::vector<double>& utility,
                               double sign,
                               DecisionReport& report) {
  const CandidateReport& nominal_candidate = report.candidates[*report.nominal];
  if (admissible.empty()) return false;
  // argmin (r − r_n)² is argmin |r − r_n|; comparing distances keeps the tie tolerance in the
  // rewards' own scale (squares would shrink it for small differences).
  const double r_n = nominal_candidate.reward;
  double best_distance = kInf;
  for (const std::size_t a : admissible)
    best_distance = std::min(best_distance, std::abs(report.candidates[a].reward - r_n));
  const double scale = std::max({1.0, std::abs(r_n), best_distance});
  std::vector<std::size_t> closest;
  for (const std::size_t a : admissible)
    if (std::abs(report.candidates[a].reward - r_n) - best_distance <= kTieTolerance * scale)
      closest.push_back(a);
  std::size_t ties = 0;
  report.action = best_utility(closest, utility, &ties);
  report.reason =
      "nominal rejected (" + describe_margin(nominal_candidate.margin) +
      "); closest admissible reward among " + std::to_string(admissible.size()) + " admissible" +
      tie_note(closest.size() - 1,
               ties == 0 ? (sign > 0 ? "higher reward" : "lower cost") : "lowest index");
  return true;
}

// Algorithms 1 and 2 with some action admissible: the best utility among the admissible.
void choose_best_admissible(const std::vector<std::size_t>& admissible,
                            const std::vector<double>& utility,
                            double sign,
                            std::size_t num_constraints,
                            DecisionReport& report) {
  std::size_t ties = 0;
  report.action = best_utility(admissible, utility, &ties);
  report.reason = std::string(to_string(report.algorithm)) + ": " +
                  (sign > 0 ? "highest reward" : "lowest cost") + " among " +
                  std::to_string(admissible.size()) + " admissible";
  if (report.algorithm == Algorithm::kPerAgent)
    report.reason += " under " + std::to_string(num_constraints) + " constraint" +
                     (num_constraints == 1 ? "" : "s");
  report.reason += tie_note(ties, "lowest index");
}

// Nothing admissible: the fallback policy's choice, with what was judged.
void choose_when_infeasible(const FallbackPolicy& fallback,
                            const std::string& nominal_note,
                            DecisionReport& report) {
  const std::string why = " (no admissible action among " +
                          std::to_string(report.candidates.size()) + nominal_note + ")";
  std::vector<std::optional<double>> margins;
  margins.reserve(report.candidates.size());
  for (const CandidateReport& c : report.candidates) margins.push_back(c.margin);
  const InfeasibleChoice choice = fallback.when_infeasible(margins);
  report.action = choice.action;
  report.reason = infeasible_reason(choice, why);
}

}  // namespace

DecisionReport decide(const DecisionOracle& oracle,
                      const DecisionOptions& options,
                      std::optional<std::size_t> nominal) {
  const LinearClassK alpha(options.alpha0);  // throws std::invalid_argument outside (0, 1)
  check_decision_inputs(oracle, options, nominal);
  const std::size_t n = oracle.num_actions();
  const std::size_t num_constraints = oracle.num_constraints();
  const FallbackPolicy fallback(options.fallback, n);  // throws std::invalid_argument out of range
  const double sign = oracle.utility_sign();
  assert(sign == 1.0 || sign == -1.0);

  DecisionReport report;
  report.algorithm = options.algorithm;
  report.nominal = nominal;
  report.h = kInf;
  report.h_by_constraint.resize(num_constraints);
  for (std::size_t k = 0; k < num_constraints; ++k) {
    report.h_by_constraint[k] = oracle.h(k);
    report.h = std::min(report.h, report.h_by_constraint[k]);
  }

  std::vector<double> utility(n);
  std::vector<std::size_t> admissible;
  report.candidates.reserve(n);
  for (std::size_t a = 0; a < n; ++a) {
    report.candidates.push_back(judge_candidate(oracle, report, alpha, a));
    utility[a] = sign * report.candidates[a].reward;
    if (report.candidates[a].admissible) admissible.push_back(a);
  }
  report.feasible = !admissible.empty();

  std::string nominal_note;
  if (options.algorithm == Algorithm::kFilter && report.candidates[*nominal].admissible) {
    report.action = *nominal;
    report.reason = "nominal admissible";
  } else if (options.algorithm == Algorithm::kFilter) {
    if (!choose_closest_to_nominal(admissible, utility, sign, report)) {
      nominal_note = "; nominal " + describe_margin(report.candidates[*nominal].margin);
      choose_when_infeasible(fallback, nominal_note, report);
    }
  } else if (report.feasible) {
    choose_best_admissible(admissible, utility, sign, num_constraints, report);
  } else {
    choose_when_infeasible(fallback, nominal_note, report);
  }
  report.filtered = nominal.has_value() && report.action != *nominal;
  return report;
}

}  // namespace beliefguard
