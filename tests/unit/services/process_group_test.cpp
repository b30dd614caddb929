// The process group the launcher, the bench and the tests start children with: real processes
// (/bin/sh, /bin/sleep), their exit codes, their logs, and a stop that does not wait forever.
#include "process_group.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace beliefguard::services {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("beliefguard-process-group-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> sh(const std::string& script) { return {"/bin/sh", "-c", script}; }

// Waits (bounded) until `log` holds `text`: the child has got that far in its script.
bool log_holds(const fs::path& log, const std::string& text) {
  for (const auto until = Clock::now() + 10s; Clock::now() < until;) {
    if (slurp(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

TEST(ProcessGroup, StdoutAndStderrGoToTheLogAndTheExitCodeIsKept) {
  const fs::path log = scratch("exit.log");
  std::ofstream(log) << "a previous run's output\n";
  ProcessGroup g;
  ASSERT_EQ(g.start("child", sh("echo to-stdout; echo to-stderr >&2; exit 3"), log), "");
  EXPECT_EQ(g.wait("child", 10s), 3);
  EXPECT_FALSE(g.running("child"));
  EXPECT_TRUE(g.all_exited());
  EXPECT_EQ(slurp(log), "to-stdout\nto-stderr\n");  // the first start truncates
  EXPECT_EQ(g.member("child").starts, 1);
}

TEST(ProcessGroup, ADeathBySignalReadsAs128PlusTheSignal) {
  ProcessGroup g;
  ASSERT_EQ(g.start("child", sh("kill -9 $$"), scratch("signal.log")), "");
  EXPECT_EQ(g.wait("child", 10s), 128 + SIGKILL);
}

TEST(ProcessGroup, ARestartAppendsToTheLog) {
  const fs::path log = scratch("restart.log");
  ProcessGroup g;
  g.add("child", sh("echo started"), log);
  ASSERT_EQ(g.start("child"), "");
  ASSERT_EQ(g.wait("child", 10s), 0);
  ASSERT_EQ(g.start("child"), "");
  ASSERT_EQ(g.wait("child", 10s), 0);
  EXPECT_EQ(slurp(log), "started\nstarted\n");
  EXPECT_EQ(g.member("child").starts, 2);
  EXPECT_EQ(g.member("child").rss_samples.size(), 2u);  // one list per incarnation
}

TEST(ProcessGroup, AMemberNotStartedIsNeitherRunningNorWaitedFor) {
  ProcessGroup g;
  g.add("later", {"/bin/sleep", "30"}, scratch("later.log"));
  EXPECT_FALSE(g.running("later"));
  EXPECT_TRUE(g.all_exited());
  EXPECT_EQ(g.member("later").pid, -1);
  EXPECT_FALSE(g.kill("later"));
}

TEST(ProcessGroup, AProgramThatCannotStartSaysWhy) {
  ProcessGroup g;
  EXPECT_EQ(g.start("ghost", {"/nonexistent/beliefguard-ghost"}, scratch("ghost.log")),
            "cannot start /nonexistent/beliefguard-ghost: No such file or directory");
  EXPECT_FALSE(g.running("ghost"));
}

TEST(ProcessGroup, UnknownNamesAndNamesTwiceAreRefused) {
  ProcessGroup g;
  g.add("child", {"/bin/true"}, scratch("twice.log"));
  EXPECT_THROW(g.add("child", {"/bin/true"}, scratch("twice.log")), std::invalid_argument);
  EXPECT_THROW(g.add("empty", {}, scratch("empty.log")), std::invalid_argument);
  EXPECT_THROW((void)g.running("nobody"), std::invalid_argument);
}

TEST(ProcessGroup, KillEndsOneMemberAndLeavesTheOthers) {
  ProcessGroup g;
  ASSERT_EQ(g.start("victim", {"/bin/sleep", "30"}, scratch("victim.log")), "");
  ASSERT_EQ(g.start("bystander", {"/bin/sleep", "30"}, scratch("bystander.log")), "");
  EXPECT_TRUE(g.kill("victim"));
  EXPECT_EQ(g.member("victim").exit, 128 + SIGKILL);
  EXPECT_FALSE(g.kill("victim"));  // already gone
  g.reap();
  EXPECT_TRUE(g.running("bystander"));
}

TEST(ProcessGroup, StopTermsTheGroupAndKillsWhatIgnoresSigterm) {
  const fs::path term_ignored_log = scratch("ignores-term.log");
  ProcessGroup g;
  ASSERT_EQ(g.start("ignores-term", sh("trap '' TERM; echo ready; sleep 30"), term_ignored_log),
            "");
  ASSERT_EQ(g.start("polite", {"/bin/sleep", "30"}, scratch("polite.log")), "");
  ASSERT_TRUE(log_holds(term_ignored_log, "ready"));  // SIGTERM is ignored from here on
  const auto before = Clock::now();
  g.stop(300ms);
  EXPECT_GE(Clock::now() - before, 300ms);  // it had its grace period
  EXPECT_LT(Clock::now() - before, 10s);
  EXPECT_EQ(g.member("polite").exit, 128 + SIGTERM);
  EXPECT_EQ(g.member("ignores-term").exit, 128 + SIGKILL);
  EXPECT_TRUE(g.all_exited());
}

TEST(ProcessGroup, StopDoesNotWaitTheGraceWhenEveryoneLeavesOnSigterm) {
  ProcessGroup g;
  ASSERT_EQ(g.start("a", {"/bin/sleep", "30"}, scratch("a.log")), "");
  ASSERT_EQ(g.start("b", {"/bin/sleep", "30"}, scratch("b.log")), "");
  const auto before = Clock::now();
  g.stop(20s);
  EXPECT_LT(Clock::now() - before, 10s);
  EXPECT_EQ(g.member("a").exit, 128 + SIGTERM);
  EXPECT_EQ(g.member("b").exit, 128 + SIGTERM);
}

TEST(ProcessGroup, TheDestructorStopsWhatStillRuns) {
  pid_t pid = -1;
  {
    ProcessGroup g;
    ASSERT_EQ(g.start("child", {"/bin/sleep", "30"}, scratch("destructor.log")), "");
    pid = g.member("child").pid;
  }
  errno = 0;
  EXPECT_EQ(::kill(pid, 0), -1);  // stopped and reaped: no such process, not even a zombie
  EXPECT_EQ(errno, ESRCH);
}

TEST(ProcessGroup, EveryMemberIsInOneGroupThePidFileNames) {
  ProcessGroup g;
  ASSERT_EQ(g.start("first", {"/bin/sleep", "30"}, scratch("first.log")), "");
  ASSERT_EQ(g.start("second", {"/bin/sleep", "30"}, scratch("second.log")), "");
  g.add("never", {"/bin/sleep", "30"}, scratch("never.log"));
  const pid_t first = g.member("first").pid, second = g.member("second").pid;
  EXPECT_EQ(g.group_id(), first);
  EXPECT_EQ(::getpgid(first), g.group_id());
  EXPECT_EQ(::getpgid(second), g.group_id());
  EXPECT_NE(g.group_id(), ::getpgrp());  // not this process's group: a killpg spares the caller
  const fs::path pids = scratch("pids.txt");
  g.write_pid_file(pids);
  EXPECT_EQ(slurp(pids), "group " + std::to_string(first) + "\nfirst " + std::to_string(first) +
                             "\nsecond " + std::to_string(second) + "\n");
  ASSERT_TRUE(g.kill("first"));
  g.write_pid_file(pids);
  EXPECT_EQ(slurp(pids), "group " + std::to_string(first) + "\nsecond " + std::to_string(second) +
                             "\n");  // the group outlives its first member
}

TEST(ProcessGroup, AfterEveryMemberIsGoneANewStartOpensANewGroup) {
  ProcessGroup g;
  ASSERT_EQ(g.start("child", {"/bin/true"}, scratch("regroup.log")), "");
  ASSERT_EQ(g.wait("child", 10s), 0);
  ASSERT_EQ(g.start("child"), "");
  EXPECT_EQ(g.group_id(), g.member("child").pid);
}

TEST(ProcessGroup, SamplesTheMemoryOfRunningMembersAgainstTheStep) {
  ProcessGroup g;
  ASSERT_EQ(g.start("child", {"/bin/sleep", "30"}, scratch("memory.log")), "");
  g.sample_memory(7);
  g.sample_memory(9);
  const ProcessGroup::Member& m = g.member("child");
  ASSERT_EQ(m.rss_samples.size(), 1u);
  ASSERT_EQ(m.rss_samples[0].size(), 2u);
  EXPECT_EQ(m.rss_samples[0][0].step, 7u);
  EXPECT_EQ(m.rss_samples[0][1].step, 9u);
  EXPECT_GT(m.rss_samples[0][0].kb, 0u);
  EXPECT_GE(m.peak_rss_kb, m.rss_samples[0][0].kb);
  ASSERT_TRUE(g.kill("child"));
  g.sample_memory(11);  // nothing runs: nothing sampled
  EXPECT_EQ(g.member("child").rss_samples[0].size(), 2u);
}

TEST(ProcessGroup, SearchesPathAndReplacesTheEnvironmentWhenAsked) {
  const fs::path log = scratch("env.log");
  ProcessGroup g;
  ProcessGroup::StartOptions options;
  options.search_path = true;
  options.environment = {"PATH=/usr/bin:/bin", "BELIEFGUARD_PROCESS_GROUP_TEST=42"};
  ASSERT_EQ(g.start("child", sh("echo $BELIEFGUARD_PROCESS_GROUP_TEST; echo ${HOME:-no-home}"), log,
                    options),
            "");
  ASSERT_EQ(g.wait("child", 10s), 0);
  EXPECT_EQ(slurp(log), "42\nno-home\n");
  options.environment.clear();
  ASSERT_EQ(g.start("by-name", {"sh", "-c", "exit 4"}, scratch("by-name.log"), options), "");
  EXPECT_EQ(g.wait("by-name", 10s), 4);
}

TEST(ProcessGroup, StandardErrorCanStayTheCallers) {
  const fs::path log = scratch("stdout-only.log");
  ProcessGroup g;
  ProcessGroup::StartOptions options;
  options.stderr_to_log = false;
  ASSERT_EQ(g.start("child", sh("echo to-stdout; echo to-stderr >&2"), log, options), "");
  ASSERT_EQ(g.wait("child", 10s), 0);
  EXPECT_EQ(slurp(log), "to-stdout\n");
}

TEST(ProcessGroup, SignalReachesOneMember) {
  ProcessGroup g;
  ASSERT_EQ(g.start("child", {"/bin/sleep", "30"}, scratch("signal-one.log")), "");
  EXPECT_TRUE(g.signal("child", SIGINT));
  EXPECT_EQ(g.wait("child", 10s), 128 + SIGINT);
  EXPECT_FALSE(g.signal("child", SIGINT));
}

// ---- the memory record

std::vector<RssSample> ramp(std::uint64_t from, std::uint64_t to, double kb0, double kb_per_step) {
  std::vector<RssSample> r;
  for (std::uint64_t s = from; s <= to; s += 10)
    r.push_back({s, static_cast<std::uint64_t>(kb0 + kb_per_step * static_cast<double>(s - from))});
  return r;
}

TEST(MemoryGrowth, APlateauAfterTheHistoriesFillReadsAsNoGrowth) {
  // Filling for 1200 steps, then flat: the judged span starts where the filling ends.
  std::vector<RssSample> r = ramp(0, 1200, 10000, 5);
  for (RssSample s : ramp(1210, 5000, 16000, 0)) r.push_back(s);
  const auto g = fit_memory_growth(r, 1200);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->from_step, 1200u);
  EXPECT_EQ(g->to_step, 5000u);
  EXPECT_EQ(g->rss_kb_filled, 16000u);
  EXPECT_EQ(g->rss_kb_end, 16000u);
  EXPECT_NEAR(g->kb_per_1000_steps, 0.0, 1e-9);
  EXPECT_EQ(g->samples, 191u);  // steps 3100..5000
}

TEST(MemoryGrowth, ALeakReadsAsItsSlope) {
  const auto g = fit_memory_growth(ramp(0, 6000, 10000, 0.5), 1200);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->kb_per_1000_steps, 500.0, 1.0);  // integer kB: within rounding
  EXPECT_EQ(g->rss_kb_mid, 10000u + 1800u);       // at step 3600
}

TEST(MemoryGrowth, AStepUpIsNotALeakButALeakAfterOneStillIs) {
  // Flat, then one 4.8 MB step-up (a new high-water mark of the DDS pools) in the judged half.
  std::vector<RssSample> r = ramp(0, 8000, 20000, 0);
  for (RssSample s : ramp(8010, 10000, 24800, 0)) r.push_back(s);
  const auto stepped = fit_memory_growth(r, 1200);
  ASSERT_TRUE(stepped);
  EXPECT_NEAR(stepped->kb_per_1000_steps, 0.0, 1e-9);
  EXPECT_EQ(stepped->rss_kb_end, 24800u);
  // The same step-up on top of a leak of 0.5 kB a step: the leak's rate is still read.
  std::vector<RssSample> leaking = ramp(0, 8000, 20000, 0.5);
  for (RssSample s : ramp(8010, 10000, 24800 + 4005, 0.5)) leaking.push_back(s);
  const auto g = fit_memory_growth(leaking, 1200);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->kb_per_1000_steps, 500.0, 1.0);
}

TEST(MemoryGrowth, SamplesOfTheShutdownAreDroppedAndShortSpansNotJudged) {
  std::vector<RssSample> r = ramp(0, 3000, 10000, 0);
  r.push_back({3000, 1});  // the last step again, the process going away
  const auto g = fit_memory_growth(r, 1200);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->rss_kb_end, 10000u);
  EXPECT_FALSE(fit_memory_growth(ramp(0, 2100, 10000, 0), 1200));  // under 1000 steps judged
  EXPECT_FALSE(fit_memory_growth({{0, 1}}, 0));
}

TEST(MemoryGrowth, TheLongestJudgedIncarnationIsKept) {
  const auto g = longest_memory_growth(
      {ramp(0, 3000, 100, 0), ramp(0, 6000, 200, 0), ramp(0, 6000, 300, 0), {}}, 1200);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->to_step, 6000u);
  EXPECT_EQ(g->rss_kb_end, 200u);  // the earlier of two as long
  EXPECT_FALSE(longest_memory_growth({}, 1200));
}

}  // namespace
}  // namespace beliefguard::services
