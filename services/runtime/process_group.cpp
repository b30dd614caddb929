#include "process_group.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <utility>

extern char** environ;

namespace beliefguard::services {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// posix_spawn's attributes and file actions as one RAII pair.
class SpawnSetup {
 public:
  SpawnSetup(const std::filesystem::path& log, bool append, bool stderr_to_log, pid_t group) {
    posix_spawn_file_actions_init(&actions_);
    posix_spawn_file_actions_addopen(&actions_, 1, log.c_str(),
                                     O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
    if (stderr_to_log) posix_spawn_file_actions_adddup2(&actions_, 1, 2);
    posix_spawnattr_init(&attr_);
    // One group for every child: one killpg stops them all, Ctrl-C or not.
    posix_spawnattr_setpgroup(&attr_, group);
    // The child must not inherit a mask that blocks the signals meant to stop it.
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr_, &none);
    posix_spawnattr_setflags(&attr_, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions_);
    posix_spawnattr_destroy(&attr_);
  }
  const posix_spawn_file_actions_t* actions() const { return &actions_; }
  const posix_spawnattr_t* attr() const { return &attr_; }

 private:
  posix_spawn_file_actions_t actions_;
  posix_spawnattr_t attr_;
};

// NULL-terminated char* views of strings that outlive the call.
std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  out.reserve(strings.size() + 1);
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

}  // namespace

ProcessGroup::~ProcessGroup() { stop(); }

void ProcessGroup::add(std::string name,
                       std::vector<std::string> argv,
                       std::filesystem::path log,
                       StartOptions options) {
  if (std::any_of(members_.begin(), members_.end(),
                  [&](const Member& m) { return m.name == name; }))
    throw std::invalid_argument("process group: " + name + " added twice");
  if (argv.empty()) throw std::invalid_argument("process group: " + name + " has no command");
  Member m;
  m.name = std::move(name);
  m.argv = std::move(argv);
  m.log = std::move(log);
  m.options = std::move(options);
  members_.push_back(std::move(m));
}

std::string ProcessGroup::start(const std::string& name,
                                std::vector<std::string> argv,
                                std::filesystem::path log,
                                StartOptions options) {
  add(name, std::move(argv), std::move(log), std::move(options));
  return start(name);
}

std::string ProcessGroup::start(const std::string& name) {
  Member& m = find(name);
  if (running(name)) return name + " is already running";
  // Once every member has been reaped the old group id may belong to somebody else: start anew.
  const bool group_alive = std::any_of(members_.begin(), members_.end(),
                                       [](const Member& x) { return x.pid > 0 && !x.exit; });
  if (!group_alive) group_ = 0;
  const SpawnSetup setup(m.log, m.starts > 0, m.options.stderr_to_log, group_);
  std::vector<std::string> argv = m.argv, env = m.options.environment;
  const std::vector<char*> args = c_strings(argv), envp = c_strings(env);
  char* const* environment = env.empty() ? environ : envp.data();
  pid_t pid = -1;
  const int rc =
      m.options.search_path
          ? posix_spawnp(&pid, args[0], setup.actions(), setup.attr(), args.data(), environment)
          : posix_spawn(&pid, args[0], setup.actions(), setup.attr(), args.data(), environment);
  if (rc != 0) return "cannot start " + m.argv[0] + ": " + std::strerror(rc);
  if (group_ == 0) group_ = pid;
  m.pid = pid;
  m.exit.reset();
  ++m.starts;
  m.rss_samples.emplace_back();
  return "";
}

void ProcessGroup::collect(Member& m, int status) {
  m.exit = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void ProcessGroup::reap() {
  for (Member& m : members_) {
    if (m.pid <= 0 || m.exit) continue;
    int status = 0;
    if (waitpid(m.pid, &status, WNOHANG) == m.pid) collect(m, status);
  }
}

bool ProcessGroup::wait_all(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    reap();
    if (all_exited()) return true;
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(20ms);
  }
}

std::optional<int> ProcessGroup::wait(const std::string& name, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  const Member& m = find(name);
  for (;;) {
    reap();
    if (m.exit || m.pid <= 0) return m.exit;
    if (Clock::now() > deadline) return std::nullopt;
    std::this_thread::sleep_for(20ms);
  }
}

bool ProcessGroup::kill(const std::string& name) {
  if (!running(name)) return false;
  Member& m = find(name);
  m.peak_rss_kb = std::max(m.peak_rss_kb, proc_status_kb(m.pid, "VmHWM"));
  ::kill(m.pid, SIGKILL);
  int status = 0;
  waitpid(m.pid, &status, 0);
  m.exit = 128 + SIGKILL;
  return true;
}

bool ProcessGroup::signal(const std::string& name, int signal) {
  if (!running(name)) return false;
  return ::kill(find(name).pid, signal) == 0;
}

void ProcessGroup::stop(std::chrono::milliseconds grace) {
  if (group_ <= 0) return;
  reap();
  if (all_exited()) return;
  killpg(group_, SIGTERM);
  if (wait_all(grace)) return;
  killpg(group_, SIGKILL);
  for (Member& m : members_) {
    if (m.pid <= 0 || m.exit) continue;
    int status = 0;
    waitpid(m.pid, &status, 0);
    m.exit = 128 + SIGKILL;
  }
}

void ProcessGroup::sample_memory(std::uint64_t step) {
  for (Member& m : members_) {
    if (m.pid <= 0 || m.exit) continue;
    const std::uint64_t rss = proc_status_kb(m.pid, "VmRSS");
    if (rss == 0) continue;
    m.rss_samples.back().push_back({step, rss});
    m.peak_rss_kb = std::max(m.peak_rss_kb, proc_status_kb(m.pid, "VmHWM"));
  }
}

void ProcessGroup::write_pid_file(const std::filesystem::path& file) const {
  std::ofstream out(file, std::ios::trunc);
  out << "group " << group_ << '\n';
  for (const Member& m : members_)
    if (m.pid > 0 && !m.exit) out << m.name << ' ' << m.pid << '\n';
}

bool ProcessGroup::running(const std::string& name) const {
  const Member& m = member(name);
  return m.pid > 0 && !m.exit;
}

bool ProcessGroup::all_exited() const {
  return std::all_of(members_.begin(), members_.end(),
                     [](const Member& m) { return m.pid <= 0 || m.exit; });
}

const ProcessGroup::Member& ProcessGroup::member(const std::string& name) const {
  const auto it = std::find_if(members_.begin(), members_.end(),
                               [&](const Member& m) { return m.name == name; });
  if (it == members_.end()) throw std::invalid_argument("process group: no member " + name);
  return *it;
}

ProcessGroup::Member& ProcessGroup::find(const std::string& name) {
  return const_cast<Member&>(std::as_const(*this).member(name));
}

std::uint64_t proc_status_kb(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + ":", 0) != 0) continue;
    try {
      return std::stoull(line.substr(key.size() + 1));
    } catch (const std::exception&) {
      return 0;
    }
  }
  return 0;
}

}  // namespace beliefguard::services
