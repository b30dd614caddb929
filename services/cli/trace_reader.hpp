// Reads trace files line by line: blank lines and lines starting with `#` are skipped, the rest
// split on whitespace, each data line remembering its line number for error messages.
#pragma once

#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace beliefguard::cli {

struct TraceLine {
  int line = 0;                     // 1-based line number in the file
  std::vector<std::string> fields;  // whitespace-separated
};

class TraceReader {
 public:
  /// `name` is used in messages ("-" or "<stdin>" for standard input).
  TraceReader(std::istream& in, std::string name);
  /// The next data line, or nullopt at end of input.
  std::optional<TraceLine> next();
  const std::string& name() const { return name_; }

 private:
  std::istream& in_;
  std::string name_;
  int line_ = 0;
};

}  // namespace beliefguard::cli
