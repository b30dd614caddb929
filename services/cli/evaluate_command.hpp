// `beliefguard evaluate`: Monte Carlo evaluation of the grid case study over K seeded worlds per
// policy, as a table (or JSON lines), with an optional Markdown table and h(b_t) plot in --out.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

namespace beliefguard::cli {

/// --jobs is capped at this many worker threads per core: the missions are CPU-bound, so more only
/// add memory (a stack and a mission each) and switching, never speed (results do not depend on
/// it).
inline constexpr std::size_t kJobsPerCore = 4;

struct EvaluateOptions {
  std::string scenario;
  std::size_t worlds = 100;
  std::uint64_t seed = 1;
  std::size_t jobs = 1;
  bool json = false;
  std::optional<std::string> out_dir;
  std::optional<std::string> lookahead;  // overrides the scenario
  std::optional<std::string> policies;   // comma-separated subset, default all three
  std::string search = "factored";       // factored | enumerate
  bool progress = true;                  // a progress bar when stderr is a terminal
};

int run_evaluate(const EvaluateOptions& options, std::ostream& out, std::ostream& err);

}  // namespace beliefguard::cli
