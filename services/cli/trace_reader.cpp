#include "trace_reader.hpp"

namespace beliefguard::cli {

TraceReader::TraceReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

std::optional<TraceLine> TraceReader::next() {
  std::string text;
  while (std::getline(in_, text)) {
    ++line_;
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
