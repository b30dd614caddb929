// JSON lines as this project prints them: values built with nlohmann::ordered_json (keys in the
// order written) and printed compactly by json_line(), doubles with 17 significant digits so they
// read back bit for bit. The decision log and every command's --json output use it.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace beliefguard::services {

/// One compact line of JSON: doubles as %.17g (non-finite ones as null), strings with ", \ and
/// control characters escaped and every other byte passed through unchanged.
std::string json_line(const nlohmann::ordered_json& value);

/// `value`, or null when absent.
template <class T>
nlohmann::ordered_json nullable(const std::optional<T>& value) {
  return value ? nlohmann::ordered_json(*value) : nlohmann::ordered_json();
}

}  // namespace beliefguard::services
