// Reading model files: Cassandra `.pomdp` (one agent) and MADP `.dpomdp` (several agents).
// Never crashes on any byte sequence: bad input throws InputError naming FILE:LINE:COL.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "beliefguard/model/diagnostic.hpp"
#include "beliefguard/model/model_builder.hpp"
#include "beliefguard/model/mpomdp.hpp"

namespace beliefguard {

struct LoadedModel {
  Mpomdp model;
  /// Non-standard dialect accepted (e.g. `values: rewards`, a start line naming states): each names
  /// its line.
  std::vector<Diagnostic> warnings;
};

/// Cassandra's format (docs/design.md §6). `file` names the input in diagnostics; a model that
/// needs more memory than `limits` allow is refused at the line that passes them.
LoadedModel parse_pomdp(std::string_view text,
                        const std::string& file,
                        const ModelLimits& limits = {});
/// MADP's format (docs/design.md §6).
LoadedModel parse_dpomdp(std::string_view text,
                         const std::string& file,
                         const ModelLimits& limits = {});

/// The limits load_model() uses: ModelLimits' defaults, or BELIEFGUARD_MAX_MODEL_MB (a whole
/// number of MB, ≥ 1) when that is set. Throws InputError naming the variable when it is not a
/// number.
ModelLimits model_limits_from_environment();

/// Reads a file and picks the parser: `.dpomdp` (any case) → MADP, anything else with an
/// `agents:` line before the first T/O/R entry → MADP, otherwise Cassandra. A file larger than
/// the memory limit, or one with a NUL byte (not text: /dev/zero), is refused before it is read
/// whole.
LoadedModel load_model(const std::string& path, const ModelLimits& limits);
/// load_model() with model_limits_from_environment().
LoadedModel load_model(const std::string& path);

}  // namespace beliefguard
