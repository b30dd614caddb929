// The belief-safety count every mission reports: realised posteriors that left the safe set.
// One definition for simulate, shield --closed-loop, the arbiter and the log replay.
#pragma once

#include <cstddef>
#include <vector>

namespace beliefguard::sim {

/// Judges h_k(b_t) per constraint k. A violation is a belief b_t (t ≥ 1) at which some constraint
/// that held at b_0 has h_k(b_t) < −1e-12 (the tolerance absorbs rounding at h = 0).
class BeliefSafetyAudit {
 public:
  static constexpr double kTolerance = 1e-12;

  /// b_0's h per constraint: only the constraints that hold there are judged later.
  void start(const std::vector<double>& h0);
  bool started() const { return started_; }
  /// Judges one later belief; true (and counted) when it violates.
  bool judge(const std::vector<double>& h);
  std::size_t violations() const { return violations_; }
  /// A resumed audit: b_0's h and the count so far, as an earlier judge logged them.
  void restore(const std::vector<double>& h0, std::size_t violations);

 private:
  std::vector<bool> safe_at_start_;
  bool started_ = false;
  std::size_t violations_ = 0;
};

}  // namespace beliefguard::sim
