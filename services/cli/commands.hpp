// The `beliefguard` subcommands on flat models: check-model, filter and shield. Each returns
// the process exit code (0 ok, 2 bad input, 3 impossible observation) and never throws.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

namespace beliefguard::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;     // internal error (a bug): never expected
inline constexpr int kExitBadInput = 2;    // bad model, spec, trace or arguments
inline constexpr int kExitImpossible = 3;  // an observation the model says cannot happen

struct CheckModelOptions {
  std::string file;
  bool json = false;
  bool states = false;  // list every state's index and name (what a spec's `states:` can name)
};
int run_check_model(const CheckModelOptions& options, std::ostream& out, std::ostream& err);

struct FilterOptions {
  std::string file;
  std::optional<std::string> trace;  // stdin when absent
};
int run_filter(const FilterOptions& options,
               std::istream& in,
               std::ostream& out,
               std::ostream& err);

enum class OutputFormat { kJson, kTable };

struct ShieldOptions {
  std::string file;
  std::string spec;
  std::optional<std::string> algorithm;  // overrides the spec
  std::optional<std::string> lookahead;  // overrides the spec
  std::optional<std::string> trace;      // stdin when absent (and not closed loop)
  std::string search = "factored";       // accepted for every model; a flat model enumerates
  OutputFormat format = OutputFormat::kJson;
  /// Closed loop instead of a trace: sample the true state and observations from the model,
  /// execute the shield's action, for this many steps.
  std::optional<std::size_t> closed_loop_steps;
  std::uint64_t seed = 1;
  /// In a live loop, from standard input: each step reads the NOMINAL (filter only), prints the
  /// decision at once, then reads 'EXECUTED OBSERVATION' and updates the belief.
  bool online = false;
  /// What a malformed or impossible online line does: end the shield, or be reported (stderr and,
  /// in JSON, an {"error":…} line) and read again.
  bool skip_bad_lines = false;
};
int run_shield(const ShieldOptions& options,
               std::istream& in,
               std::ostream& out,
               std::ostream& err);

}  // namespace beliefguard::cli
