// How a mission ended: the one vocabulary of simulate, the world process, the decision log and run.
#pragma once

#include <optional>
#include <string_view>

namespace beliefguard::sim {

/// success / failure: a grid carrier reached the sample / stood on uninhabitable ground; timeout:
/// the grid's step limit passed first; completed: a flat model (no terminal states) ran its N
/// steps.
enum class Outcome { kSuccess, kFailure, kTimeout, kCompleted };
const char* to_string(Outcome o);  // "success" | "failure" | "timeout" | "completed"
std::optional<Outcome> outcome_from_string(std::string_view text);

}  // namespace beliefguard::sim
