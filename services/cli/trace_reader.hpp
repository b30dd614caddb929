// Reads trace files line by line: blank lines and lines starting with `#` are skipped, the rest
// split on whitespace, each data line remembering its line number for error messages. Lines are
// bounded and the stream is checked: /dev/zero or an unreadable file is an error, not a hang.
#pragma once

#include <cstddef>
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
  /// Longer lines are refused: a line names one joint action and one joint observation.
  static constexpr std::size_t kMaxLineBytes = 65536;

  /// `name` is used in messages ("-" or "<stdin>" for standard input).
  TraceReader(std::istream& in, std::string name);
  /// The next data line, or nullopt at end of input. Throws InputError at NAME:LINE[:COL] for a
  /// line longer than kMaxLineBytes, a control character (NUL: /dev/zero, a binary file) or a read
  /// error.
  std::optional<TraceLine> next();
  const std::string& name() const { return name_; }

 private:
  /// The next raw line into `text` (without its newline); false at end of input.
  bool read_line(std::string& text);

  std::istream& in_;
  std::string name_;
  int line_ = 0;
};

}  // namespace beliefguard::cli
