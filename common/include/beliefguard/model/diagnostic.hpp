// Source locations and the errors/warnings that name them.
// Every parser error and warning in beliefguard is printed as `FILE:LINE:COL: error: message`.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace beliefguard {

/// A place in an input file; line and column count from 1 (0 = unknown).
struct SourceLocation {
  int line = 0;
  int column = 0;
};

enum class Severity { kWarning, kError };

struct Diagnostic {
  Severity severity = Severity::kError;
  std::string file;
  SourceLocation where;
  std::string message;

  /// `FILE:LINE:COL: error: message` (line/column left out when unknown).
  std::string to_string() const;
};

/// Thrown for bad user input (model files, traces, specs): carries the diagnostic.
class InputError : public std::runtime_error {
 public:
  explicit InputError(Diagnostic diagnostic);
  const Diagnostic& diagnostic() const { return diagnostic_; }

 private:
  Diagnostic diagnostic_;
};

/// How many characters of an input's text a diagnostic quotes: a hostile token may be megabytes.
inline constexpr std::size_t kQuotedChars = 40;

/// `text` as a diagnostic shows it: cut after `max_chars` characters (then "..."), valid UTF-8
/// kept, control characters and bytes that are not UTF-8 written as \xNN. Every reader of outside
/// input quotes through this, so no message echoes a token whole or breaks a UTF-8 terminal or log.
std::string excerpt(std::string_view text, std::size_t max_chars = kQuotedChars);
/// excerpt() in single quotes.
std::string quote(std::string_view text, std::size_t max_chars = kQuotedChars);

[[noreturn]] void throw_input_error(const std::string& file,
                                    SourceLocation where,
                                    const std::string& message);

}  // namespace beliefguard
