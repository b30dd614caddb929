// Whether a long-running process's memory grows: RSS samples taken against the mission's steps and
// the slope through them, once the process has had time to fill its buffers.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace beliefguard::services {

/// One sample of a running process: the mission's decided step when taken, and VmRSS in kB.
struct RssSample {
  std::uint64_t step = 0;
  std::uint64_t kb = 0;
};

/// RSS over one incarnation's steps once its buffers have filled, for "memory does not grow".
struct MemoryGrowth {
  std::uint64_t from_step = 0, to_step = 0;                         // the judged span
  std::uint64_t rss_kb_filled = 0, rss_kb_mid = 0, rss_kb_end = 0;  // at its start, 50% and end
  double kb_per_1000_steps =
      0;                    // median slope of RSS against steps in five windows of its second half
  std::size_t samples = 0;  // in the second half
};

/// One incarnation's growth. The judged span starts `filled_after` steps after its first sample
/// and ends at its last step; the slope is judged over the second half of the span only (a ramp
/// still filling reads as growth, a plateau as ~0): least-squares in each of five equal windows,
/// the median of those (a steady leak reads as its rate, a single step-up as ~0). Samples at the
/// last step's value are dropped but one: they see the process shutting down. nullopt when the span
/// is under 1000 steps or its second half holds fewer than 5 samples (a slope would say little).
std::optional<MemoryGrowth> fit_memory_growth(std::vector<RssSample> samples,
                                              std::uint64_t filled_after);

/// The growth of the incarnation with the longest judged span (the earlier one on a tie).
std::optional<MemoryGrowth> longest_memory_growth(
    const std::vector<std::vector<RssSample>>& incarnations, std::uint64_t filled_after);

}  // namespace beliefguard::services
