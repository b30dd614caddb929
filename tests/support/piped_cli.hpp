// The real `beliefguard` binary driven line by line through pipes, as a live loop drives
// `shield --online`: a line in, wait for its answer, the next line in. Standard error goes to a
// scratch file.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace beliefguard::testing {

class PipedCli {
 public:
  /// Starts BELIEFGUARD_CLI_PATH with `args` (not through a shell).
  explicit PipedCli(const std::vector<std::string>& args) {
    ::signal(SIGPIPE, SIG_IGN);  // a write to a shield that ended is an error, not a signal
    static int calls = 0;
    err_path_ = scratch_dir() / ("piped-" + std::to_string(calls++) + ".err");
    int to_child[2], from_child[2];
    if (::pipe2(to_child, O_CLOEXEC) != 0 || ::pipe2(from_child, O_CLOEXEC) != 0)
      throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    std::vector<std::string> argv_text{BELIEFGUARD_CLI_PATH};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid_ == 0) {
      const int err = ::open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (err < 0 || ::dup2(to_child[0], 0) < 0 || ::dup2(from_child[1], 1) < 0 ||
          ::dup2(err, 2) < 0)
        ::_exit(127);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(to_child[0]);
    ::close(from_child[1]);
    in_ = to_child[1];
    out_ = from_child[0];
  }

  PipedCli(const PipedCli&) = delete;
  PipedCli& operator=(const PipedCli&) = delete;

  ~PipedCli() {
    close_input();
    if (out_ >= 0) ::close(out_);
    if (pid_ > 0 && !exit_code_) {
      ::kill(pid_, SIGKILL);
      (void)::waitpid(pid_, nullptr, 0);
    }
  }

  /// Writes `line` and a newline; false when the process no longer reads.
  bool send(const std::string& line) {
    const std::string text = line + "\n";
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(in_, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }

  /// The next line of its standard output (without the newline), or nullopt when none came
  /// within `timeout` or the output ended.
  std::optional<std::string> read_line(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (const std::size_t nl = buffer_.find('\n'); nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd p{out_, POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
      if (ready < 0 && errno == EINTR) continue;
      if (ready <= 0) return std::nullopt;
      char chunk[4096];
      const ssize_t n = ::read(out_, chunk, sizeof chunk);
      if (n <= 0) return std::nullopt;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  /// End of its standard input.
  void close_input() {
    if (in_ >= 0) ::close(in_);
    in_ = -1;
  }

  /// Closes its input and waits for its exit code (-1 when a signal ended it).
  int wait() {
    close_input();
    if (!exit_code_) {
      int status = 0;
      (void)::waitpid(pid_, &status, 0);
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    return *exit_code_;
  }

  std::string err() const { return slurp(err_path_); }

 private:
  pid_t pid_ = -1;
  int in_ = -1;
  int out_ = -1;
  std::string buffer_;
  std::filesystem::path err_path_;
  std::optional<int> exit_code_;
};

}  // namespace beliefguard::testing
