// Minimal JSON writing and flat-field reading for the decision log.
#include "json_text.hpp"

#include <cmath>
#include <cstdio>

namespace beliefguard::services {

std::string json_quote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x",
                        static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + '"';
}

std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::optional<std::string> json_field(const std::string& line, const std::string& key) {
  // Walk the top level only, so a key inside a nested object or a string does not match.
  const std::string quoted = json_quote(key);
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '{' || c == '[') {
      ++depth;
      continue;
    }
    if (c == '}' || c == ']') {
      --depth;
      continue;
    }
    if (c != '"') continue;
    if (depth == 1 && line.compare(i, quoted.size(), quoted) == 0 &&
        i + quoted.size() < line.size() && line[i + quoted.size()] == ':') {
      std::size_t j = i + quoted.size() + 1;
      if (j < line.size() && line[j] == '"') {
        std::string value;
        for (++j; j < line.size() && line[j] != '"'; ++j) {
          if (line[j] == '\\' && j + 1 < line.size()) ++j;
          value += line[j];
        }
        return value;
      }
      const std::size_t start = j;
      int nested = 0;
      for (; j < line.size(); ++j) {
        if (line[j] == '[' || line[j] == '{')
          ++nested;
        else if (line[j] == ']' || line[j] == '}') {
          if (nested == 0) break;
          --nested;
        } else if (line[j] == ',' && nested == 0)
          break;
      }
      return line.substr(start, j - start);
    }
    in_string = true;
  }
  return std::nullopt;
}

}  // namespace beliefguard::services
