#include "beliefguard/model/diagnostic.hpp"

namespace beliefguard {

std::string Diagnostic::to_string() const {
  std::string out = file.empty() ? std::string("<input>") : file;
  if (where.line > 0) {
    out += ':' + std::to_string(where.line);
    if (where.column > 0) out += ':' + std::to_string(where.column);
  }
  out += severity == Severity::kError ? ": error: " : ": warning: ";
  out += message;
  return out;
}

InputError::InputError(Diagnostic diagnostic)
    : std::runtime_error(diagnostic.to_string()), diagnostic_(std::move(diagnostic)) {}

void throw_input_error(const std::string& file, SourceLocation where, const std::string& message) {
  throw InputError(Diagnostic{Severity::kError, file, where, message});
}

}  // namespace beliefguard
