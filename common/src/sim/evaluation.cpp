#include "beliefguard/sim/evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "beliefguard/sim/seed_streams.hpp"

namespace beliefguard::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "–";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

std::string percent(double rate) { return fixed(100.0 * rate, 1) + "%"; }
std::string percent_interval(const Interval& i) {
  return "[" + fixed(100.0 * i.low, 1) + ", " + fixed(100.0 * i.high, 1) + "]";
}

// Linear-interpolated quantile of a sorted, non-empty sample.
double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

// The histogram bin of h: [kLow, kHigh] in kBins equal bins, values outside in the end bins.
std::size_t bin_of(double h) {
  using A = PolicyAccumulator;
  const double x = (h - A::kLow) / (A::kHigh - A::kLow) * static_cast<double>(A::kBins);
  return static_cast<std::size_t>(std::clamp(x, 0.0, static_cast<double>(A::kBins - 1)));
}

MissionSummary summarise(const MissionResult& r, std::uint64_t seed) {
  MissionSummary s;
  s.seed = seed;
  s.outcome = r.outcome;
  s.steps = r.steps;
  s.interventions = r.interventions;
  s.constraint_violations = r.constraint_violations;
  s.belief_safety_violations = r.belief_safety_violations;
  s.infeasible_steps = r.infeasible_steps;
  s.min_h = r.min_h;
  s.h_trace = r.h_trace;
  return s;
}

}  // namespace

Interval wilson_interval(std::size_t k, std::size_t n, double z) {
  if (n == 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n);
  const double phat = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double centre = (phat + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half =
      z * std::sqrt(phat * (1.0 - phat) / nn + z2 / (4.0 * nn * nn)) / (1.0 + z2 / nn);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

void PolicyAccumulator::add(const MissionSummary& m) {
  PolicySummary& p = totals_;
  ++p.worlds;
  switch (m.outcome) {
    case Outcome::kSuccess:
      ++p.successes;
      steps_to_success_ += static_cast<double>(m.steps);
      break;
    case Outcome::kFailure:
      ++p.failures;
      break;
    case Outcome::kTimeout:
    case Outcome::kCompleted:  // a grid mission ends by its step limit as timeout; kept for
                               // -Wswitch
      ++p.timeouts;
      break;
  }
  interventions_ += static_cast<double>(m.interventions);
  p.constraint_violations += m.constraint_violations;
  p.belief_safety_violations += m.belief_safety_violations;
  p.infeasible_steps += m.infeasible_steps;
  if (m.infeasible_steps == 0) {
    p.belief_safety_violations_when_feasible += m.belief_safety_violations;
    ++p.feasible_missions;
  }
  p.min_h = std::min(p.min_h, m.min_h);
  if (steps_.size() < m.h_trace.size()) steps_.resize(m.h_trace.size());
  for (std::size_t t = 0; t < m.h_trace.size(); ++t) {
    const double h = m.h_trace[t];
    if (!std::isfinite(h)) continue;
    Step& s = steps_[t];
    s.min = s.running == 0 ? h : std::min(s.min, h);
    s.max = s.running == 0 ? h : std::max(s.max, h);
    ++s.running;
    s.unsafe += h < 0.0 ? 1 : 0;
    if (s.counts.empty()) {
      s.values.push_back(h);
      if (s.values.size() <= kExactValues) continue;
      s.counts.assign(kBins, 0);
      for (double v : std::exchange(s.values, {})) ++s.counts[bin_of(v)];
      continue;
    }
    ++s.counts[bin_of(h)];
  }
}

std::array<double, 5> PolicyAccumulator::quantiles(const Step& s) const {
  if (s.counts.empty()) {
    std::vector<double> sorted = s.values;
    std::sort(sorted.begin(), sorted.end());
    return {s.min, quantile(sorted, 0.1), quantile(sorted, 0.5), quantile(sorted, 0.9), s.max};
  }
  // The value of rank q·(n − 1), as quantile() interpolates, with the values of a bin spread
  // evenly over it.
  auto at = [&](double q) {
    const double rank = q * static_cast<double>(s.running - 1);
    double below = 0.0;
    for (std::size_t b = 0; b < kBins; ++b) {
      const auto n = static_cast<double>(s.counts[b]);
      if (n > 0.0 && rank < below + n) {
        const double width = (kHigh - kLow) / static_cast<double>(kBins);
        const double v = kLow + width * (static_cast<double>(b) + (rank - below + 0.5) / n);
        return std::clamp(v, s.min, s.max);
      }
      below += n;
    }
    return s.max;
  };
  return {s.min, at(0.1), at(0.5), at(0.9), s.max};
}

PolicySummary PolicyAccumulator::summary(Policy policy, Lookahead lookahead) const {
  PolicySummary p = totals_;
  p.policy = policy;
  p.lookahead = lookahead;
  p.success_ci = wilson_interval(p.successes, p.worlds);
  p.failure_ci = wilson_interval(p.failures, p.worlds);
  p.timeout_ci = wilson_interval(p.timeouts, p.worlds);
  p.mean_steps_to_success =
      p.successes ? steps_to_success_ / static_cast<double>(p.successes) : kNaN;
  p.interventions_per_mission = p.worlds ? interventions_ / static_cast<double>(p.worlds) : 0.0;
  for (const Step& s : steps_) {
    p.running.push_back(s.running);
    p.unsafe_share.push_back(
        s.running == 0 ? 0.0 : static_cast<double>(s.unsafe) / static_cast<double>(s.running));
    p.h_quantiles.push_back(s.running == 0 ? std::array<double, 5>{kNaN, kNaN, kNaN, kNaN, kNaN}
                                           : quantiles(s));
    p.quantiles_exact = p.quantiles_exact && s.counts.empty();
  }
  return p;
}

std::uint64_t world_seed(std::uint64_t seed, std::size_t i) {
  return derive_seed(seed, static_cast<std::uint64_t>(i));
}

std::vector<PolicySummary> evaluate(const grid::GridModel& model,
                                    const EvaluationOptions& options) {
  if (options.worlds == 0) throw std::invalid_argument("evaluate: worlds must be at least 1");
  if (options.jobs == 0) throw std::invalid_argument("evaluate: jobs must be at least 1");
  const std::size_t policies = options.policies.size();
  const std::size_t total = options.worlds * policies;
  const std::size_t threads = std::min(options.jobs, total);
  // Worlds per chunk: enough to keep every thread busy, few enough that a chunk's traces are small.
  const std::size_t chunk = std::min(options.worlds, std::max<std::size_t>(256, 32 * threads));
  std::vector<PolicyAccumulator> accumulators(policies);
  std::size_t done = 0;
  std::mutex progress_mutex;
  for (std::size_t first = 0; first < options.worlds; first += chunk) {
    const std::size_t worlds = std::min(chunk, options.worlds - first);
    const std::size_t tasks = worlds * policies;
    // Every (policy, world) mission of the chunk writes its own slot: the fold below is in world
    // order, so the result cannot depend on scheduling.
    std::vector<MissionSummary> slots(tasks);
    std::atomic<std::size_t> next{0};
    std::exception_ptr failure;
    auto worker = [&] {
      for (std::size_t task = next++; task < tasks; task = next++) {
        const std::size_t policy_index = task / worlds, world = first + task % worlds;
        const std::uint64_t seed = world_seed(options.seed, world);
        try {
          slots[task] = summarise(
              run_mission(model, options.settings, options.policies[policy_index], seed), seed);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(progress_mutex);
          if (!failure) failure = std::current_exception();
          next = tasks;  // stop handing out work
          return;
        }
        const std::lock_guard<std::mutex> lock(progress_mutex);
        ++done;
        if (options.progress) options.progress(done, total);
      }
    };
    std::vector<std::thread> pool;
    for (std::size_t i = 1; i < std::min(threads, tasks); ++i) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
    for (std::size_t task = 0; task < tasks; ++task) accumulators[task / worlds].add(slots[task]);
  }
  std::vector<PolicySummary> out;
  for (std::size_t p = 0; p < policies; ++p)
    out.push_back(accumulators[p].summary(options.policies[p], options.settings.lookahead));
  return out;
}

std::string evaluation_markdown(const std::vector<PolicySummary>& summaries,
                                const std::string& title) {
  std::ostringstream md;
  md << "### " << title << "\n\n";
  md << "| policy | lookahead | worlds | success [95% CI] | failure [95% CI] | timeout [95% CI] | "
        "mean steps to success "
        "| interventions / mission | min h | constraint violations | belief-safety violations | "
        "belief-safety violations "
        "in missions feasible throughout | infeasible steps |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const PolicySummary& p : summaries) {
    md << "| " << to_string(p.policy) << " | " << to_string(p.lookahead) << " | " << p.worlds
       << " | " << percent(p.success_rate()) << " " << percent_interval(p.success_ci) << " | "
       << percent(p.failure_rate()) << " " << percent_interval(p.failure_ci) << " | "
       << percent(p.timeout_rate()) << " " << percent_interval(p.timeout_ci) << " | "
       << fixed(p.mean_steps_to_success, 1) << " | " << fixed(p.interventions_per_mission, 2)
       << " | " << fixed(p.min_h, 4) << " | " << p.constraint_violations << " | "
       << p.belief_safety_violations << " | " << p.belief_safety_violations_when_feasible << " | "
       << p.infeasible_steps << " |\n";
  }
  if (std::any_of(summaries.begin(), summaries.end(),
                  [](const PolicySummary& p) { return !p.quantiles_exact; }))
    md << "\nThe h(b_t) quantiles of steps with more than " << PolicyAccumulator::kExactValues
       << " running missions come from a histogram of " << PolicyAccumulator::kBins
       << " bins over [" << PolicyAccumulator::kLow << ", " << PolicyAccumulator::kHigh
       << "] (the minimum and maximum are exact).\n";
  return md.str();
}

std::string evaluation_svg(const std::vector<PolicySummary>& summaries, const std::string& title) {
  const double width = 940, left = 70, right = 210, top = 40, plot_h = 300, gap = 60, share_h = 130,
               bottom = 45;
  const double plot_w = width - left - right, height = top + plot_h + gap + share_h + bottom;
  const double share_top = top + plot_h + gap;
  std::size_t t_max = 1;
  double h_lo = 0.0, h_hi = 0.0;
  for (const PolicySummary& p : summaries) {
    t_max = std::max(t_max, p.h_quantiles.size());
    for (const auto& q : p.h_quantiles)
      if (std::isfinite(q[0])) {
        h_lo = std::min(h_lo, q[1]);  // the 10% quantile sets the scale; minima are clipped
        h_hi = std::max(h_hi, q[4]);
      }
  }
  if (h_hi - h_lo < 1e-9) h_hi = h_lo + 1.0;
  const double pad = 0.08 * (h_hi - h_lo);
  h_lo -= pad;
  h_hi += pad;
  auto sx = [&](double t) {
    return left + plot_w * t / static_cast<double>(std::max<std::size_t>(1, t_max - 1));
  };
  auto sy = [&](double h) { return top + plot_h * (h_hi - h) / (h_hi - h_lo); };
  auto sy_share = [&](double f) { return share_top + share_h * (1.0 - f); };
  const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"};

  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  svg << "<defs><clipPath id=\"plot\"><rect x=\"" << left << "\" y=\"" << top << "\" width=\""
      << plot_w << "\" height=\"" << plot_h << "\"/></clipPath></defs>\n";
  svg << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"" << left << "\" y=\"22\" font-size=\"15\">" << title << "</text>\n";
  for (const auto& [y0, h] : {std::pair{top, plot_h}, std::pair{share_top, share_h}})
    svg << "<rect x=\"" << left << "\" y=\"" << y0 << "\" width=\"" << plot_w << "\" height=\"" << h
        << "\" fill=\"none\" stroke=\"#444\"/>\n";
  for (int i = 0; i <= 5; ++i) {
    const double h = h_lo + (h_hi - h_lo) * i / 5.0;
    svg << "<text x=\"" << left - 6 << "\" y=\"" << sy(h) + 4 << "\" text-anchor=\"end\">"
        << fixed(h, 3) << "</text>\n";
    const double t = static_cast<double>(t_max - 1) * i / 5.0;
    svg << "<text x=\"" << sx(t) << "\" y=\"" << share_top + share_h + 18
        << "\" text-anchor=\"middle\">" << fixed(t, 0) << "</text>\n";
  }
  for (int i = 0; i <= 2; ++i)
    svg << "<text x=\"" << left - 6 << "\" y=\"" << sy_share(i / 2.0) + 4
        << "\" text-anchor=\"end\">" << 50 * i << "%</text>\n";
  svg << "<text x=\"" << left + plot_w / 2 << "\" y=\"" << height - 10
      << "\" text-anchor=\"middle\">step t</text>\n";
  svg << "<text x=\"16\" y=\"" << top + plot_h / 2 << "\" transform=\"rotate(-90 16 "
      << top + plot_h / 2 << ")\" text-anchor=\"middle\">h(b_t)</text>\n";
  svg << "<text x=\"" << left << "\" y=\"" << share_top - 8
      << "\">share of running missions with h(b_t) &lt; 0</text>\n";
  svg << "<line x1=\"" << left << "\" x2=\"" << left + plot_w << "\" y1=\"" << sy(0) << "\" y2=\""
      << sy(0) << "\" stroke=\"black\" stroke-dasharray=\"6,4\"/>\n";
  for (std::size_t k = 0; k < summaries.size(); ++k) {
    const PolicySummary& p = summaries[k];
    const char* colour = colours[k % 5];
    std::ostringstream band_top, band_bottom, median, minimum, share;
    bool first = true;
    for (std::size_t t = 0; t < p.h_quantiles.size(); ++t) {
      const auto& q = p.h_quantiles[t];
      if (!std::isfinite(q[0])) continue;
      const char* op = first ? "M" : "L";
      band_top << op << sx(static_cast<double>(t)) << "," << sy(q[3]) << " ";
      median << op << sx(static_cast<double>(t)) << "," << sy(q[2]) << " ";
      minimum << op << sx(static_cast<double>(t)) << "," << sy(q[0]) << " ";
      share << op << sx(static_cast<double>(t)) << "," << sy_share(p.unsafe_share[t]) << " ";
      first = false;
    }
    for (std::size_t t = p.h_quantiles.size(); t-- > 0;) {
      const auto& q = p.h_quantiles[t];
      if (!std::isfinite(q[0])) continue;
      band_bottom << "L" << sx(static_cast<double>(t)) << "," << sy(q[1]) << " ";
    }
    if (first) continue;
    svg << "<g clip-path=\"url(#plot)\">\n";
    svg << "<path d=\"" << band_top.str() << band_bottom.str() << "Z\" fill=\"" << colour
        << "\" fill-opacity=\"0.18\" stroke=\"none\"/>\n";
    svg << "<path d=\"" << minimum.str() << "\" fill=\"none\" stroke=\"" << colour
        << "\" stroke-width=\"0.8\" stroke-opacity=\"0.45\" stroke-dasharray=\"2,3\"/>\n";
    svg << "<path d=\"" << median.str() << "\" fill=\"none\" stroke=\"" << colour
        << "\" stroke-width=\"2\"/>\n";
    svg << "</g>\n";
    svg << "<path d=\"" << share.str() << "\" fill=\"none\" stroke=\"" << colour
        << "\" stroke-width=\"1.5\"/>\n";
    const double ly = top + 20.0 + 44.0 * static_cast<double>(k);
    svg << "<rect x=\"" << left + plot_w + 14 << "\" y=\"" << ly - 10
        << "\" width=\"14\" height=\"10\" fill=\"" << colour << "\"/>\n";
    svg << "<text x=\"" << left + plot_w + 34 << "\" y=\"" << ly << "\">" << to_string(p.policy)
        << "</text>\n";
    svg << "<text x=\"" << left + plot_w + 34 << "\" y=\"" << ly + 15
        << "\" font-size=\"10\">median, 10–90%, min (dotted)</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace beliefguard::sim
