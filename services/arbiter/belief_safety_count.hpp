// The arbiter's belief-safety count (run_mission's): every step's posterior judged once, the final
// one included, continued across a restart from what the log says was counted.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "beliefguard/sim/belief_safety_audit.hpp"

namespace beliefguard::services {

class BeliefSafetyCount {
 public:
  /// A resumed count: the beliefs up to `judged_through` were judged by an earlier arbiter, with
  /// `violations` found; `h_at_start` (h_k(b^0); empty when unknown) lets it judge on.
  void resume(std::optional<std::uint32_t> judged_through,
              const std::vector<double>& h_at_start,
              std::uint64_t violations);
  /// Whether b^step still has to be judged.
  bool needs(std::uint32_t step) const;
  /// b^step's h_k: b^0 starts the audit, later beliefs up to the mission's end (`end_steps`, once
  /// known) are judged. Call once per step, when needs(step).
  void judge(std::uint32_t step,
             const std::vector<double>& h,
             std::optional<std::uint32_t> end_steps);
  /// b^step has been judged, by this arbiter or before the resume.
  bool judged(std::uint32_t step) const { return !needs(step); }
  std::uint64_t violations() const { return violations_; }
  /// The beliefs the count covers: those up to here (none: no belief yet).
  std::optional<std::uint32_t> through() const;
  /// Judgements of steps below `floor` are forgotten; the count still covers them.
  void forget_before(std::uint32_t floor);

 private:
  sim::BeliefSafetyAudit audit_;
  std::map<std::uint32_t, bool> judged_;         // belief steps judged here
  std::optional<std::uint32_t> judged_through_;  // resumed or forgotten: covered up to here
  std::uint64_t violations_ = 0;
};

}  // namespace beliefguard::services
