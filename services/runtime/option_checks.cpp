// Whole numbers and files for the command lines (option_checks.hpp).
#include "option_checks.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "beliefguard/transport/ros_names.hpp"

namespace beliefguard::services {
namespace {

namespace fs = std::filesystem;

std::string range_text(std::uint64_t min, std::uint64_t max) {
  return "expected a whole number from " + std::to_string(min) + " to " + std::to_string(max);
}

std::string errno_text(int e) { return std::generic_category().message(e); }

// Creating (then removing) a file in `dir` is the only test that every cause of refusal answers
// truthfully: permissions, a read-only mount, an immutable folder, root's exemptions.
std::string why_not_creatable_in(const fs::path& dir) {
  std::string probe = (dir / ".beliefguard-write-probe-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) return errno_text(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return "";
}

}  // namespace

std::optional<std::uint64_t> parse_whole_number(std::string_view text,
                                                std::uint64_t min,
                                                std::uint64_t max,
                                                std::string* why) {
  const auto fail = [&](const std::string& what) -> std::optional<std::uint64_t> {
    if (why) *why = "'" + std::string(text) + "' " + what + ": " + range_text(min, max);
    return std::nullopt;
  };
  if (text.empty()) return fail("is empty");
  if (text.front() == '-') return fail("is negative");
  for (const char c : text)
    if (c < '0' || c > '9') return fail("is not a whole number in decimal digits");
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc::result_out_of_range || value > max) return fail("is too large");
  if (ec != std::errc() || end != text.data() + text.size()) return fail("is not a whole number");
  if (value < min) return fail("is too small");
  return value;
}

CLI::Validator whole_number(std::uint64_t min, std::uint64_t max) {
  return CLI::Validator(
      [min, max](std::string& text) {
        std::string why;
        const std::optional<std::uint64_t> value = parse_whole_number(text, min, max, &why);
        if (!value) return why;
        text = std::to_string(*value);
        return std::string();
      },
      "[" + std::to_string(min) + ".." + std::to_string(max) + "]", "WHOLE_NUMBER");
}

std::string why_not_readable_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status s = fs::status(path, ec);
  if (ec || !fs::exists(s)) return path + " does not exist";
  if (fs::is_directory(s)) return path + " is a directory, not a file";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return path + " cannot be read (" + errno_text(errno) + ")";
  ::close(fd);
  return "";
}

std::string why_not_writable_file(const std::string& path) {
  if (path.empty()) return "an empty path is not a file";
  std::error_code ec;
  const fs::file_status s = fs::status(path, ec);
  if (fs::exists(s)) {
    if (fs::is_directory(s)) return path + " is a directory, not a file";
    // Opened without O_TRUNC: the check changes nothing (and O_NONBLOCK: a FIFO does not block).
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0 && errno != ENXIO) return path + " cannot be written (" + errno_text(errno) + ")";
    if (fd >= 0) ::close(fd);
    return "";
  }
  const fs::path parent =
      fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  if (!fs::is_directory(parent, ec))
    return path + " cannot be created: " + parent.string() + " is not an existing folder";
  if (const std::string why = why_not_creatable_in(parent); !why.empty())
    return path + " cannot be created (" + why + ")";
  return "";
}

std::string why_not_writable_dir(const std::string& path) {
  if (path.empty()) return "an empty path is not a folder";
  std::error_code ec;
  fs::path existing = fs::absolute(path, ec);
  if (ec) return path + ": " + ec.message();
  // The nearest existing ancestor is where the folders would be created.
  while (!fs::exists(fs::symlink_status(existing, ec)) && existing.has_relative_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    return path + " cannot be a folder: " + existing.string() + " is a file";
  if (const std::string why = why_not_creatable_in(existing); !why.empty())
    return existing.lexically_normal() == fs::absolute(path).lexically_normal()
               ? path + " is not writable (" + why + ")"
               : path + " cannot be created in " + existing.string() + " (" + why + ")";
  return "";
}

CLI::Validator readable_file() {
  return CLI::Validator([](std::string& path) { return why_not_readable_file(path); }, "FILE",
                        "READABLE_FILE");
}

CLI::Validator writable_file() {
  return CLI::Validator([](std::string& path) { return why_not_writable_file(path); }, "FILE",
                        "WRITABLE_FILE");
}

CLI::Validator writable_dir() {
  return CLI::Validator([](std::string& path) { return why_not_writable_dir(path); }, "DIR",
                        "WRITABLE_DIR");
}

CLI::Option* add_search_option(CLI::App& cmd, std::string& search) {
  return cmd
      .add_option("--search", search,
                  "how each grid decision is found: factored (default; searches the team's "
                  "structure) | enumerate (judges every joint action, at most 78125: the "
                  "reference). The same decision either way; a flat model always enumerates")
      ->check(CLI::IsMember({"factored", "enumerate"}));
}

CLI::Option* add_answer_in_option(CLI::App& cmd, std::string& answer_in) {
  return cmd
      .add_option("--answer-in", answer_in,
                  "where a service answers what it receives: callback (default; on the DDS "
                  "vendor's delivery thread, one thread wake-up less on every hop) | loop (on the "
                  "process's own thread, woken by the vendor's: the vendor's thread never runs a "
                  "step's compute)")
      ->check(CLI::IsMember({"callback", "loop"}));
}

CLI::Option* add_namespace_option(CLI::App& cmd, std::string& ros_namespace) {
  return cmd
      .add_option("--namespace", ros_namespace,
                  "ROS 2 namespace of every topic: rt/NS/beliefguard/<name> (missions under "
                  "different namespaces share a domain); default none: rt/beliefguard/<name>")
      ->check(
          CLI::Validator([](std::string& ns) { return transport::ros_namespace_error(ns); }, "NS"));
}

}  // namespace beliefguard::services
