// The teardown watchdog of the service executables: a process whose DDS teardown hangs after its
// work is done still exits with its code; one that exits on its own is not cut short. Real child
// processes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <thread>

#include "process_main.hpp"

namespace beliefguard::services {
namespace {

using namespace std::chrono_literals;

/// The child's exit code, or nullopt if it is still running after `limit` (then it is killed).
std::optional<int> exit_code_within(pid_t child, std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(child, &status, WNOHANG) == child)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(10ms);
  }
  kill(child, SIGKILL);
  waitpid(child, &status, 0);
  return std::nullopt;
}

TEST(TeardownWatchdog, AProcessWhoseTeardownHangsStillExitsWithItsCode) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    arm_teardown_watchdog(3, 200ms);
    for (;;) pause();  // a teardown that never returns
  }
  EXPECT_EQ(exit_code_within(child, 10s), 3)
      << "the watchdog did not end the hung process with its code";
}

TEST(TeardownWatchdog, AProcessThatExitsOnItsOwnIsNotCutShort) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    arm_teardown_watchdog(3, 5000ms);
    std::this_thread::sleep_for(100ms);  // a teardown that returns
    _exit(0);
  }
  EXPECT_EQ(exit_code_within(child, 10s), 0);
}

}  // namespace
}  // namespace beliefguard::services
