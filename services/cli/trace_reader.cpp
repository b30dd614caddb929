#include "trace_reader.hpp"

#include "beliefguard/model/diagnostic.hpp"

namespace beliefguard::cli {

TraceReader::TraceReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

bool TraceReader::read_line(std::string& text) {
  text.clear();
  const int number = line_ + 1;
  bool any = false;
  char c = 0;
  while (in_.get(c)) {
    any = true;
    if (c == '\n') break;
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\t' && c != '\r') || u == 0x7f) {
      static constexpr char kHex[] = "0123456789abcdef";
      const std::string code = {'0', 'x', kHex[u >> 4], kHex[u & 0xf]};
      throw_input_error(name_, {number, static_cast<int>(text.size()) + 1},
                        "control character " + code + ": a trace is text");
    }
    if (text.size() == kMaxLineBytes)
      throw_input_error(name_, {number, 0},
                        "line longer than " + std::to_string(kMaxLineBytes) +
                            " bytes (a trace line is a joint action and a joint observation)");
    text.push_back(c);
  }
  if (in_.bad()) throw_input_error(name_, {number, 0}, "cannot read the trace");
  if (!any) return false;
  line_ = number;
  return true;
}

std::optional<TraceLine> TraceReader::next() {
  std::string text;
  while (read_line(text)) {
    const std::size_t first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos || text[first] == '#') continue;
    TraceLine out;
    out.line = line_;
    std::size_t pos = first;
    while (pos < text.size()) {
      const std::size_t end = text.find_first_of(" \t\r", pos);
      out.fields.push_back(
          text.substr(pos, end == std::string::npos ? std::string::npos : end - pos));
      if (end == std::string::npos) break;
      pos = text.find_first_not_of(" \t\r", end);
      if (pos == std::string::npos) break;
    }
    return out;
  }
  return std::nullopt;
}

}  // namespace beliefguard::cli
