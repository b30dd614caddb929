// Just enough JSON for the decision log: writing strings and exact doubles, and reading one
// top-level field of a flat line this project wrote itself (the launcher's summary).
#pragma once

#include <optional>
#include <string>

namespace beliefguard::services {

std::string json_quote(const std::string& text);
/// Round-trips exactly (17 significant digits); non-finite values become null.
std::string json_number(double x);
/// The raw text of top-level field `key` in a one-line object ("12", "\"success\"", "[…]"),
/// nullopt when absent. Strings are returned unquoted and unescaped.
std::optional<std::string> json_field(const std::string& line, const std::string& key);

}  // namespace beliefguard::services
