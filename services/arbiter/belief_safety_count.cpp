// Judging each belief once (sim::BeliefSafetyAudit), and remembering which were judged without
// growing with the steps.
#include "belief_safety_count.hpp"

namespace beliefguard::services {

void BeliefSafetyCount::resume(std::optional<std::uint32_t> judged_through,
                               const std::vector<double>& h_at_start,
                               std::uint64_t violations) {
  judged_through_ = judged_through;
  violations_ = violations;
  if (!h_at_start.empty()) audit_.restore(h_at_start, violations);
}

bool BeliefSafetyCount::needs(std::uint32_t step) const {
  const bool judged_before_resume = judged_through_ && step <= *judged_through_;
  return !judged_.count(step) && !judged_before_resume;
}

void BeliefSafetyCount::judge(std::uint32_t step,
                              const std::vector<double>& h,
                              std::optional<std::uint32_t> end_steps) {
  judged_[step] = true;
  if (step == 0) {
    audit_.start(h);
  } else if (audit_.started() && (!end_steps || step <= *end_steps)) {
    audit_.judge(h);
    violations_ = audit_.violations();
  }
}

std::optional<std::uint32_t> BeliefSafetyCount::through() const {
  // A resumed arbiter continues the count: the beliefs' transient-local history holds only the
  // last 1000, so the log says which beliefs it covers.
  std::optional<std::uint32_t> through = judged_through_;
  if (!judged_.empty() && (!through || judged_.rbegin()->first > *through))
    through = judged_.rbegin()->first;
  return through;
}

void BeliefSafetyCount::forget_before(std::uint32_t floor) {
  judged_.erase(judged_.begin(), judged_.lower_bound(floor));
  if (floor > 0 && (!judged_through_ || *judged_through_ < floor - 1)) judged_through_ = floor - 1;
}

}  // namespace beliefguard::services
