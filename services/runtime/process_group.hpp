// Child processes started together in one OS process group: each one's output in its log file,
// reaped without blocking, stopped together (SIGTERM, then SIGKILL), its memory sampled from /proc.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "memory_growth.hpp"

namespace beliefguard::services {

struct ProcessStartOptions {
  bool search_path = false;              // argv[0] looked up on PATH (posix_spawnp)
  std::vector<std::string> environment;  // replaces the environment when not empty
  bool stderr_to_log = true;             // false: standard error stays this process's
};

class ProcessGroup {
 public:
  // Outside the class: a nested struct's member initialisers cannot feed a default argument here.
  using StartOptions = ProcessStartOptions;

  /// One child under a name; a restart is a new incarnation of the same member.
  struct Member {
    std::string name;
    std::vector<std::string> argv;
    std::filesystem::path log;
    StartOptions options;
    pid_t pid = -1;           // of the current incarnation; -1 before the first start
    std::optional<int> exit;  // of the current incarnation: exit code, or 128 + signal
    int starts = 0;
    std::uint64_t peak_rss_kb = 0;                    // VmHWM, the largest over every incarnation
    std::vector<std::vector<RssSample>> rss_samples;  // one list per incarnation
  };

  ProcessGroup() = default;
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;
  ~ProcessGroup();  // stops whatever still runs

  /// Registers a member without starting it. Throws std::invalid_argument on a name used before
  /// or an empty argv (as every method does on a name never added).
  void add(std::string name,
           std::vector<std::string> argv,
           std::filesystem::path log,
           StartOptions options = {});
  /// Starts member `name` (again): its first start truncates the log, a restart appends to it, so
  /// a crash and the recovery read as one story. Returns "" or why it could not start.
  std::string start(const std::string& name);
  /// add() then start().
  std::string start(const std::string& name,
                    std::vector<std::string> argv,
                    std::filesystem::path log,
                    StartOptions options = {});

  /// Collects the exit of every member that has ended, without waiting.
  void reap();
  /// Reaps until every started member has exited or `timeout` passed; true when all did.
  bool wait_all(std::chrono::milliseconds timeout);
  /// Reaps until member `name` has exited or `timeout` passed; its exit code, nullopt if running.
  std::optional<int> wait(const std::string& name, std::chrono::milliseconds timeout);
  /// SIGKILL to one member, and its exit collected. False when it was not running.
  bool kill(const std::string& name);
  /// Sends `signal` to one running member. False when it was not running.
  bool signal(const std::string& name, int signal);
  /// SIGTERM to the group, then SIGKILL to whatever still runs after `grace`; every exit collected.
  void stop(std::chrono::milliseconds grace = std::chrono::seconds(3));

  /// Records VmRSS (and the VmHWM peak) of every running member against `step`.
  void sample_memory(std::uint64_t step);
  /// "group PGID" then "NAME PID" for each running member, so a user (or a test) can signal them.
  void write_pid_file(const std::filesystem::path& file) const;

  bool running(const std::string& name) const;
  bool all_exited() const;  // of the started members
  const Member& member(const std::string& name) const;
  const std::vector<Member>& members() const { return members_; }
  pid_t group_id() const { return group_; }

 private:
  Member& find(const std::string& name);
  void collect(Member& m, int status);

  pid_t group_ = 0;  // 0 until the first start: that child's pid becomes the group's
  std::vector<Member> members_;
};

/// "VmRSS" → 1234 from "VmRSS:  1234 kB" in /proc/PID/status; 0 when the process is gone.
std::uint64_t proc_status_kb(pid_t pid, const std::string& key);

}  // namespace beliefguard::services
