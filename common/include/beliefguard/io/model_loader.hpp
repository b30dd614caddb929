// Reading model files: Cassandra `.pomdp` (one agent) and MADP `.dpomdp` (several agents).
// Never crashes on any byte sequence: bad input throws InputError naming FILE:LINE:COL.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "beliefguard/model/diagnostic.hpp"
#include "beliefguard/model/mpomdp.hpp"

namespace beliefguard {

struct LoadedModel {
  Mpomdp model;
  /// Non-standard dialect accepted (e.g. `values: rewards`, a start line naming states): each names
  /// its line.
  std::vector<Diagnostic> warnings;
};

/// Cassandra's format (docs/design.md §6). `file` names the input in diagnostics.
LoadedModel parse_pomdp(std::string_view text, const std::string& file);
/// MADP's format (docs/design.md §6).
LoadedModel parse_dpomdp(std::string_view text, const std::string& file);

/// Reads a file and picks the parser: `.dpomdp` (any case) → MADP, anything else with an
/// `agents:` line before the first T/O/R entry → MADP, otherwise Cassandra.
LoadedModel load_model(const std::string& path);

}  // namespace beliefguard
