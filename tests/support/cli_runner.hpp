// Runs the real `beliefguard` binary for the CLI tests: arguments through the shell, optional
// standard input, stdout/stderr captured to files in a per-process scratch folder. Processes
// started beside it use services::ProcessGroup.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

// Processes a test starts beside the CLI go through the launcher's own process group.
#include "process_group.hpp"

namespace beliefguard::testing {

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;

  /// Non-empty stdout lines.
  std::vector<std::string> text_lines() const {
    std::vector<std::string> result;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) result.push_back(line);
    return result;
  }
  /// Non-empty stdout lines parsed as JSON.
  std::vector<nlohmann::json> lines() const {
    std::vector<nlohmann::json> result;
    for (const std::string& line : text_lines()) result.push_back(nlohmann::json::parse(line));
    return result;
  }
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A scratch folder private to this test process.
inline std::filesystem::path scratch_dir() {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("beliefguard-cli-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes `text` to a scratch file and returns its path.
inline std::filesystem::path write_scratch(const std::string& name, const std::string& text) {
  const std::filesystem::path p = scratch_dir() / name;
  std::ofstream(p) << text;
  return p;
}

/// Runs the CLI with `args` (already shell-quoted) and `stdin_text` on standard input. Several
/// threads may run it at once (each call has its own files).
inline CliRun run_cli(const std::string& args, const std::string& stdin_text = "") {
  static std::atomic<unsigned> calls{0};
  const std::filesystem::path dir = scratch_dir() / ("call-" + std::to_string(calls++));
  std::filesystem::create_directories(dir);
  const std::filesystem::path in = dir / "stdin", out = dir / "stdout", err = dir / "stderr";
  std::ofstream(in) << stdin_text;
  const std::string command = std::string("'") + BELIEFGUARD_CLI_PATH + "' " + args + " < '" +
                              in.string() + "' > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(command.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove_all(dir);
  return r;
}

/// The mission identity of the run writing to `out`: its decision log's first line, written before
/// step 0 (AGENT.md, "Who you are"). Waits for it; nullopt once `finished` is set without one.
inline std::optional<std::uint64_t> mission_identity_from(const std::filesystem::path& out,
                                                          const std::atomic<bool>& finished) {
  while (!finished) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::ifstream in(out / "decisions.jsonl");
    std::string line;
    if (std::getline(in, line) && !line.empty())
      return std::stoull(nlohmann::json::parse(line)["mission"].get<std::string>(), nullptr, 16);
  }
  return std::nullopt;
}

/// A path inside the checkout, unquoted (for argv).
inline std::string repo_path_unquoted(const std::string& relative) {
  return (std::filesystem::path(BELIEFGUARD_TEST_DATA_DIR).parent_path().parent_path() / relative)
      .string();
}

/// A path inside the checkout, quoted for the shell.
inline std::string repo_file(const std::string& relative) {
  return "'" +
         (std::filesystem::path(BELIEFGUARD_TEST_DATA_DIR).parent_path().parent_path() / relative)
             .string() +
         "'";
}

}  // namespace beliefguard::testing
