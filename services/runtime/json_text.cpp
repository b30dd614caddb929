// The one printer of the project's JSON lines.
#include "json_text.hpp"

#include <cmath>
#include <cstdio>

namespace beliefguard::services {
namespace {

using nlohmann::ordered_json;

void append_quoted(const std::string& text, std::string& out) {
  out += '"';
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
  out += '"';
}

void append_number(double x, std::string& out) {
  if (!std::isfinite(x)) {
    out += "null";
    return;
  }
  // %.17g writes -0.0 as "-0", which every JSON reader takes for the integer 0: the sign would be
  // lost on the way back (found by fuzz_decision_log).
  if (x == 0.0 && std::signbit(x)) {
    out += "-0.0";
    return;
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  out += buf;
}

// nlohmann's own dump prints the shortest round-trip form of a double and throws on invalid
// UTF-8 (a model file's state name, say); this keeps %.17g and passes bytes through.
void append(const ordered_json& j, std::string& out) {
  switch (j.type()) {
    case ordered_json::value_t::object: {
      out += '{';
      bool first = true;
      for (const auto& [key, value] : j.items()) {
        if (!first) out += ',';
        first = false;
        append_quoted(key, out);
        out += ':';
        append(value, out);
      }
      out += '}';
      return;
    }
    case ordered_json::value_t::array: {
      out += '[';
      for (std::size_t i = 0; i < j.size(); ++i) {
        if (i) out += ',';
        append(j[i], out);
      }
      out += ']';
      return;
    }
    case ordered_json::value_t::string:
      append_quoted(j.get_ref<const std::string&>(), out);
      return;
    case ordered_json::value_t::number_float:
      append_number(j.get<double>(), out);
      return;
    default:
      out += j.dump();
      return;  // null, booleans, integers
  }
}

}  // namespace

std::string json_line(const ordered_json& value) {
  std::string out;
  append(value, out);
  return out;
}

}  // namespace beliefguard::services
