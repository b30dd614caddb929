#include "beliefguard/io/model_loader.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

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

LoadedModel load_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(path, {}, "cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw_input_error(path, {}, "cannot read file");
  const std::string text = std::move(buffer).str();
  if (ends_with_ci(path, ".dpomdp") || looks_like_dpomdp(text)) return parse_dpomdp(text, path);
  return parse_pomdp(text, path);
}

}  // namespace beliefguard
