#include "memory_growth.hpp"

#include <algorithm>
#include <utility>

namespace beliefguard::services {

std::optional<MemoryGrowth> fit_memory_growth(std::vector<RssSample> r,
                                              std::uint64_t filled_after) {
  constexpr std::uint64_t kShortestJudged = 1000;  // below this a slope says little
  while (r.size() >= 2 && r[r.size() - 2].step == r.back().step) r.pop_back();
  if (r.size() < 2) return std::nullopt;
  const std::uint64_t from = r.front().step + filled_after, to = r.back().step;
  if (to < from + kShortestJudged) return std::nullopt;
  const std::uint64_t mid = from + (to - from) / 2;
  const auto at = [&](std::uint64_t step) {
    for (const RssSample& s : r)
      if (s.step >= step) return s.kb;
    return r.back().kb;
  };
  // A leak grows RSS in every window of the second half; a one-off step-up (a new high-water mark
  // of the DDS pools when a peer dies or a replica catches up) grows it in one. The median of the
  // windows' slopes reads the first and not the second, up to two step-ups in the half.
  constexpr std::uint64_t kWindows = 5;
  std::vector<double> slopes;
  std::size_t judged = 0;
  for (std::uint64_t w = 0; w < kWindows; ++w) {
    const std::uint64_t lo = mid + (to - mid) * w / kWindows,
                        hi = mid + (to - mid) * (w + 1) / kWindows;
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const RssSample& s : r) {
      if (s.step < lo || s.step > hi || (w + 1 < kWindows && s.step == hi)) continue;
      const double x = static_cast<double>(s.step - lo), y = static_cast<double>(s.kb);
      n += 1;
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    judged += static_cast<std::size_t>(n);
    const double den = n * sxx - sx * sx;
    if (n >= 2 && den > 0) slopes.push_back(1000.0 * (n * sxy - sx * sy) / den);
  }
  if (judged < 5 || slopes.empty()) return std::nullopt;
  std::sort(slopes.begin(), slopes.end());
  const std::size_t k = slopes.size();
  const double median = k % 2 ? slopes[k / 2] : (slopes[k / 2 - 1] + slopes[k / 2]) / 2;
  return MemoryGrowth{from, to, at(from), at(mid), r.back().kb, median, judged};
}

std::optional<MemoryGrowth> longest_memory_growth(
    const std::vector<std::vector<RssSample>>& incarnations, std::uint64_t filled_after) {
  std::optional<MemoryGrowth> longest;
  for (const std::vector<RssSample>& samples : incarnations) {
    const std::optional<MemoryGrowth> g = fit_memory_growth(samples, filled_after);
    if (g && (!longest || g->to_step - g->from_step > longest->to_step - longest->from_step))
      longest = g;
  }
  return longest;
}

}  // namespace beliefguard::services
