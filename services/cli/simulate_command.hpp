// `beliefguard simulate`: one closed-loop mission of the grid case study in one process, with
// JSON lines per step, a readable summary, and the mission picture (SVG).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

namespace beliefguard::cli {

struct SimulateOptions {
  std::string scenario;                   // scenario file (YAML)
  std::uint64_t seed = 1;                 // world and noise
  std::string policy = "filter";          // nominal | filter | synthesize
  std::optional<std::string> svg;         // write the mission picture here
  bool json = false;                      // one line per step and a final summary line
  std::optional<std::string> lookahead;   // predicted | worst_case | paper (overrides the scenario)
  std::optional<std::size_t> step_limit;  // overrides the scenario
  std::string search = "factored";        // factored | enumerate
};

/// Exit codes as commands.hpp: 0 ok (whatever the mission's outcome), 2 bad scenario or argument.
int run_simulate(const SimulateOptions& options, std::ostream& out, std::ostream& err);

}  // namespace beliefguard::cli
