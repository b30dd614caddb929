#include "number.hpp"

#include <charconv>
#include <cmath>

namespace beliefguard::io {

std::optional<double> parse_number(std::string_view token) {
  if (token.empty()) return std::nullopt;
  if (token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return std::nullopt;
  // from_chars would also take "inf", "nan" and hex floats: allow only digits, sign, dot, exponent.
  bool digit = false;
  for (char c : token) {
    if (c >= '0' && c <= '9') {
      digit = true;
    } else if (c != '-' && c != '.' && c != 'e' && c != 'E' && c != '+') {
      return std::nullopt;
    }
  }
  if (!digit) return std::nullopt;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size() || !std::isfinite(value))
    return std::nullopt;
  return value;
}

std::optional<std::size_t> parse_index(std::string_view token) {
  if (token.empty()) return std::nullopt;
  for (char c : token)
    if (c < '0' || c > '9') return std::nullopt;
  std::size_t value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

}  // namespace beliefguard::io
