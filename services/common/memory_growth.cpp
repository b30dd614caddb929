#include "memory_growth.hpp"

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
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const RssSample& s : r) {
    if (s.step < mid) continue;
    const double x = static_cast<double>(s.step - mid), y = static_cast<double>(s.kb);
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double den = n * sxx - sx * sx;
  if (n < 5 || den <= 0) return std::nullopt;
  return MemoryGrowth{from,
                      to,
                      at(from),
                      at(mid),
                      r.back().kb,
                      1000.0 * (n * sxy - sx * sy) / den,
                      static_cast<std::size_t>(n)};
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
