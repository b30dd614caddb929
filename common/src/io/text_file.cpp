#include "beliefguard/io/text_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include "beliefguard/model/diagnostic.hpp"

namespace beliefguard::io {
namespace {

constexpr std::size_t kChunk = std::size_t{1} << 16;

// 1-based line and column of byte `at` of `text`.
SourceLocation location_of(const std::string& text, std::size_t at) {
  const auto line =
      1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  const std::size_t newline = at == 0 ? std::string::npos : text.rfind('\n', at - 1);
  const std::size_t column = newline == std::string::npos ? at + 1 : at - newline;
  return {static_cast<int>(std::min<std::ptrdiff_t>(line, 1 << 30)),
          static_cast<int>(std::min<std::size_t>(column, 1 << 30))};
}

}  // namespace

std::string read_text_file(const std::string& path,
                           std::size_t max_bytes,
                           const std::string& what,
                           const std::string& limit) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(path, {}, "cannot open " + what + ": " + std::strerror(errno));
  std::string text;
  std::vector<char> chunk(kChunk);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto n = static_cast<std::size_t>(in.gcount());
    if (n == 0) break;
    if (const void* nul = std::memchr(chunk.data(), '\0', n); nul != nullptr) {
      text.append(chunk.data(),
                  static_cast<std::size_t>(static_cast<const char*>(nul) - chunk.data()));
      throw_input_error(path, location_of(text, text.size()),
                        "NUL byte: a " + what + " is text (is this a binary file or a device?)");
    }
    if (n > max_bytes - std::min(max_bytes, text.size()))
      throw_input_error(path, {},
                        "larger than " + limit + ": refused after reading " +
                            std::to_string(text.size() + n) + " bytes");
    text.append(chunk.data(), n);
  }
  if (in.bad()) throw_input_error(path, {}, "cannot read " + what);
  return text;
}

}  // namespace beliefguard::io
