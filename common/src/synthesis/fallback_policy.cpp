// The fallback's rules in one place: the declared joint action, the infeasible rule of
// docs/design.md §1, and which fallback causes fail closed (docs/design.md §3).
#include "beliefguard/synthesis/fallback_policy.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A candidate that cannot be judged (nullopt) or whose margin is NaN (a broken model) ranks
// below every real margin: the infeasible rule must never prefer it.
double margin_rank(const std::optional<double>& margin) {
  return margin.has_value() && !std::isnan(*margin) ? *margin : -kInf;
}

}  // namespace

FallbackPolicy::FallbackPolicy(std::optional<std::size_t> declared, std::size_t num_joint_actions)
    : declared_(declared) {
  if (declared_ && *declared_ >= num_joint_actions)
    throw std::invalid_argument("fallback joint action " + std::to_string(*declared_) +
                                " out of range (" + std::to_string(num_joint_actions) +
                                " joint actions)");
}

InfeasibleChoice FallbackPolicy::when_infeasible(
    const std::vector<std::optional<double>>& margins) const {
  if (declared_) return {*declared_, InfeasibleChoice::Rule::kDeclared, 0.0};
  double best = -kInf;
  for (const std::optional<double>& m : margins) best = std::max(best, margin_rank(m));
  std::size_t chosen = 0;
  for (std::size_t a = 0; a < margins.size(); ++a)
    if (ties_largest(margin_rank(margins[a]), best)) {
      chosen = a;
      break;
    }
  return largest_margin(chosen, best);
}

InfeasibleChoice FallbackPolicy::largest_margin(std::size_t first, double best) {
  if (!std::isfinite(best)) return {first, InfeasibleChoice::Rule::kNoneJudged, best};
  return {first, InfeasibleChoice::Rule::kLargestMargin, best};
}

bool FallbackPolicy::ties_largest(double rank, double best) {
  // −∞ == −∞ ties too (every candidate unjudgeable): the lowest index then.
  return rank == best || (std::isfinite(best) && ties_with(rank, best));
}

StepVerdict FallbackPolicy::judge(const StepConditions& step) {
  using Action = StepVerdict::Action;
  if (step.latched) return {Action::kFallBack, *step.latched};
  if (step.agent_lost) return {Action::kFallBack, FallbackCause::kLost};
  // Replicas must agree bit for bit before anything is decided on their belief.
  if (step.replicas_disagree) return {Action::kFallBack, FallbackCause::kInconsistent};
  if (step.inputs_complete) return {Action::kDecide, FallbackCause::kLate};
  if (step.deadline_passed) return {Action::kFallBack, FallbackCause::kLate};
  return {Action::kWait, FallbackCause::kLate};
}

bool FallbackPolicy::latches(FallbackCause cause) {
  switch (cause) {
    // Late and lost end when the input or the agent is back; one belief that does not fit the
    // model costs its step only, live or resumed alike.
    case FallbackCause::kLate:
    case FallbackCause::kLost:
    case FallbackCause::kBeliefMismatch:
      return false;
    case FallbackCause::kInconsistent:
    case FallbackCause::kAgentClash:
    case FallbackCause::kArbiterClash:
      return true;
  }
  return true;
}

}  // namespace beliefguard
