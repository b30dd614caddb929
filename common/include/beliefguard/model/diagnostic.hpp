// Source locations and the errors/warnings that name them.
// Every parser error and warning in beliefguard is printed as `FILE:LINE:COL: error: message`.
#pragma once

#include <stdexcept>
#include <string>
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

[[noreturn]] void throw_input_error(const std::string& file,
                                    SourceLocation where,
                                    const std::string& message);

}  // namespace beliefguard
