#include "beliefguard/io/model_loader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <string_view>

#include "beliefguard/io/text_file.hpp"

namespace beliefguard {
namespace {

bool ends_with_ci(const std::string& s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.begin(), suffix.end(),
                    s.end() - static_cast<std::ptrdiff_t>(suffix.size()), [](char a, char b) {
                      return std::tolower(static_cast<unsigned char>(a)) ==
                             std::tolower(static_cast<unsigned char>(b));
                    });
}

// True when an `agents:` line comes before the first T/O/R entry (MADP files without the
// extension).
bool looks_like_dpomdp(std::string_view text) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first != std::string_view::npos) {
      line.remove_prefix(first);
      if (line.starts_with("agents")) return true;
      if (line.starts_with("T") || line.starts_with("O") || line.starts_with("R")) return false;
    }
    pos = end + 1;
  }
  return false;
}

}  // namespace

ModelLimits model_limits_from_environment() {
  ModelLimits limits;
  const char* mb = std::getenv("BELIEFGUARD_MAX_MODEL_MB");
  if (mb == nullptr || *mb == '\0') return limits;
  const std::string_view text(mb);
  std::size_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value == 0 ||
      value > (std::size_t{1} << 24))
    throw_input_error("BELIEFGUARD_MAX_MODEL_MB", {},
                      "expected a whole number of MB in 1..16777216, found " + quote(text));
  limits.max_bytes = value << 20;
  return limits;
}

LoadedModel load_model(const std::string& path, const ModelLimits& limits) {
  // The text is held beside the model it becomes: it counts against the same limit.
  const std::string text = io::read_text_file(path, limits.max_bytes, "file",
                                              "the model memory limit of " + limits.describe());
  ModelLimits rest = limits;
  rest.max_bytes -= text.size();
  if (ends_with_ci(path, ".dpomdp") || looks_like_dpomdp(text))
    return parse_dpomdp(text, path, rest);
  return parse_pomdp(text, path, rest);
}

LoadedModel load_model(const std::string& path) {
  return load_model(path, model_limits_from_environment());
}

}  // namespace beliefguard
