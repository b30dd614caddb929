// Strict number reading shared by the model parsers: decimal and scientific forms such as
// `1`, `-0.5`, `1.`, `.5`, `1e-3`, `+2`; no `inf`, `nan`, hex or trailing junk.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

namespace beliefguard::io {

std::optional<double> parse_number(std::string_view token);
/// A non-negative decimal integer that fits in size_t, nothing else.
std::optional<std::size_t> parse_index(std::string_view token);

}  // namespace beliefguard::io
