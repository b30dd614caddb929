// Belief safety: the constraints safe at b_0 must stay safe at every realised b_t.
#include "beliefguard/sim/belief_safety_audit.hpp"

namespace beliefguard::sim {

void BeliefSafetyAudit::start(const std::vector<double>& h0) {
  safe_at_start_.clear();
  for (double v : h0) safe_at_start_.push_back(v >= 0.0);
  started_ = true;
}

bool BeliefSafetyAudit::judge(const std::vector<double>& h) {
  bool violated = false;
  for (std::size_t k = 0; k < h.size() && k < safe_at_start_.size(); ++k)
    violated = violated || (safe_at_start_[k] && h[k] < -kTolerance);
  violations_ += violated ? 1 : 0;
  return violated;
}

void BeliefSafetyAudit::restore(const std::vector<double>& h0, std::size_t violations) {
  start(h0);
  violations_ = violations;
}

}  // namespace beliefguard::sim
