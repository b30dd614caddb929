// One top-level field of a JSON line, as text, for tests that check a few fields of the decision
// log or a command's --json output: a string's value unquoted, any other value as compact JSON
// ("12", "true", "[1,2]"); nullopt when the line has no such field or is not a JSON object.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace beliefguard::testing {

inline std::optional<std::string> json_field(const std::string& line, const std::string& key) {
  const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return std::nullopt;
  const auto it = j.find(key);
  if (it == j.end()) return std::nullopt;
  return it->is_string() ? it->get<std::string>() : it->dump();
}

}  // namespace beliefguard::testing
