// Bad arguments (issue 11, item 6), the real binaries as a user runs them: every numeric option
// refuses a negative and an overflow (CLI11 alone turns `--seed -1` into 18446744073709551615), a
// folder given as a file says so, a destination is checked before any work, and check-log on a
// file that is no decision log says it cannot read it (exit 2).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.hpp"

namespace beliefguard {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::run_cli;

const std::string kScenario = testing::repo_file("deploy/scenarios/subt-12x12.yaml");
const std::string kTiger = "'" + std::string(BELIEFGUARD_TEST_DATA_DIR) + "/cli/tiger.pomdp'";
const std::string kTigerSpec =
    "'" + std::string(BELIEFGUARD_TEST_DATA_DIR) + "/cli/tiger-safety.yaml'";
constexpr const char* kHuge = "18446744073709551616";  // 2^64

fs::path fresh(const std::string& name) {
  const fs::path p = testing::scratch_dir() / name;
  fs::remove_all(p);
  return p;
}

void expect_refused(const CliRun& r, const std::string& message, const std::string& args) {
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
}

TEST(BadArguments, EveryNumericOptionOfTheCliRefusesNegativesAndOverflow) {
  // Each subcommand with what it needs besides the option under test.
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {"simulate --scenario " + kScenario, {"--seed", "--step-limit"}},
      {"evaluate --scenario " + kScenario + " --worlds 1", {"--seed", "--jobs"}},
      {"evaluate --scenario " + kScenario, {"--worlds"}},
      {"shield " + kTiger + " --spec " + kTigerSpec + " --closed-loop 2", {"--seed"}},
      {"shield " + kTiger + " --spec " + kTigerSpec, {"--closed-loop"}},
      {"run --scenario " + kScenario,
       {"--seed", "--replicas", "--domain", "--step-timeout-ms", "--timeout"}},
      {"run --model " + kTiger + " --spec " + kTigerSpec, {"--steps"}},
      {"soak",
       {"--seed", "--fault-seed", "--faults", "--minutes", "--replicas", "--domain",
        "--step-timeout-ms"}},
      {"watch", {"--domain", "--seconds"}},
  };
  for (const auto& [command, options] : cases) {
    for (const std::string& option : options) {
      const std::string negative = command + " " + option + " -1";
      expect_refused(run_cli(negative), option + ": '-1' is negative", negative);
      const std::string huge = command + " " + option + " " + kHuge;
      expect_refused(run_cli(huge), option + ": '" + kHuge + "' is too large", huge);
    }
  }
  // In range, in another spelling: decimal, as written, not octal.
  const CliRun leading_zero = run_cli("simulate --scenario " + kScenario + " --seed 010 --json");
  const CliRun ten = run_cli("simulate --scenario " + kScenario + " --seed 10 --json");
  ASSERT_EQ(leading_zero.exit_code, 0) << leading_zero.err;
  EXPECT_EQ(leading_zero.out, ten.out);
}

TEST(BadArguments, EveryServiceExecutableRefusesThemToo) {
  const fs::path bin = fs::path(BELIEFGUARD_CLI_PATH).parent_path();
  const std::string scenario = " --scenario " + kScenario;
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {"beliefguard-world",
       {"--seed", "--domain", "--step-timeout-ms", "--idle-timeout-ms", "--replicas",
        "--start-timeout-ms", "--hold-after"}},
      {"beliefguard-agent --agent uav", {"--seed", "--domain"}},
      {"beliefguard-belief", {"--seed", "--replica", "--republish-ms"}},
      {"beliefguard-planner", {"--seed", "--unsafe-every"}},
      {"beliefguard-arbiter", {"--seed", "--agent-lease-ms"}},
  };
  for (const auto& [exe, options] : cases) {
    for (const std::string& option : options) {
      for (const std::string& value : {std::string("-1"), std::string(kHuge)}) {
        const std::string command = "'" + (bin / exe.substr(0, exe.find(' '))).string() + "'" +
                                    exe.substr(std::min(exe.size(), exe.find(' '))) + scenario +
                                    " " + option + " " + value + " > /dev/null 2> '" +
                                    (testing::scratch_dir() / "service.err").string() + "'";
        const int status = std::system(command.c_str());
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << command;
        const std::string err = testing::slurp(testing::scratch_dir() / "service.err");
        EXPECT_NE(err.find(option + ": '" + value + "' is"), std::string::npos) << command << err;
      }
    }
  }
  const std::string steps = "'" + (bin / "beliefguard-world").string() + "' --model " + kTiger +
                            " --spec " + kTigerSpec + " --steps -1 > /dev/null 2>&1";
  const int status = std::system(steps.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << steps;
}

TEST(BadArguments, AFolderGivenAsAFileSaysSo) {
  const fs::path dir = fresh("a-folder");
  fs::create_directories(dir);
  const std::string d = "'" + dir.string() + "'";
  const std::string is_dir = dir.string() + " is a directory, not a file";
  for (const std::string& args :
       {"check-model " + d, "filter " + d, "filter " + kTiger + " --trace " + d,
        "shield " + kTiger + " --spec " + d,
        "shield " + kTiger + " --spec " + kTigerSpec + " --trace " + d, "simulate --scenario " + d,
        "evaluate --scenario " + d, "run --scenario " + d,
        "run --model " + kTiger + " --spec " + d + " --steps 2", "run --placement " + d,
        "check-log " + d + " --executed " + d, "simulate --scenario " + kScenario + " --svg " + d,
        "watch --qos " + d})
    expect_refused(run_cli(args), is_dir, args);
}

TEST(BadArguments, DestinationsAreCheckedBeforeAnyWork) {
  const fs::path file = testing::write_scratch("not-a-folder", "x");
  const fs::path missing = fresh("no-such-folder") / "mission.svg";
  const auto t0 = std::chrono::steady_clock::now();
  // Ten million worlds would take hours: the refusal must come first.
  expect_refused(run_cli("evaluate --scenario " + kScenario + " --worlds 10000000 --out '" +
                         (file / "report").string() + "'"),
                 file.string() + " is a file", "evaluate --out FILE/report");
  expect_refused(run_cli("evaluate --scenario " + kScenario + " --worlds 10000000 --out '" +
                         file.string() + "'"),
                 "is a file", "evaluate --out FILE");
  expect_refused(run_cli("simulate --scenario " + kScenario + " --svg '" + missing.string() + "'"),
                 "is not an existing folder", "simulate --svg in a missing folder");
  expect_refused(
      run_cli("run --scenario " + kScenario + " --domain 99 --out '" + file.string() + "'"),
      "is a file", "run --out FILE");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(20));
  EXPECT_FALSE(fs::exists(missing.parent_path())) << "a refused destination is not created";
}

// Root writes through permission bits: the folder is made immutable instead (ext4, xfs).
TEST(BadArguments, AReadOnlyRunFolderIsRefusedBeforeAnyProcessStarts) {
  const fs::path out = fresh("read-only-run");
  fs::create_directories(out);
  fs::permissions(out, fs::perms::owner_read | fs::perms::owner_exec);
  const bool immutable = ::geteuid() == 0 &&
                         std::system(("chattr +i '" + out.string() + "' 2>/dev/null").c_str()) == 0;
  const bool writable = static_cast<bool>(std::ofstream(out / "probe"));
  if (!writable) {
    const CliRun r =
        run_cli("run --scenario " + kScenario + " --domain 99 --out '" + out.string() + "'");
    expect_refused(r, "--out: " + out.string() + " is not writable", "run --out READ-ONLY");
    EXPECT_EQ(r.out, "") << "no summary of a run that did not happen";
    EXPECT_FALSE(fs::exists(out / "pids.txt")) << "a process was started";
  }
  if (immutable) (void)std::system(("chattr -i '" + out.string() + "'").c_str());
  fs::permissions(out, fs::perms::owner_all);
  fs::remove(out / "probe");
  if (writable) GTEST_SKIP() << "cannot make a folder read-only here (root without chattr)";
}

TEST(BadArguments, CheckLogOfAFileThatIsNoDecisionLogCannotReadIt) {
  const fs::path yaml = fs::path(BELIEFGUARD_TEST_DATA_DIR) / "cli" / "tiger-safety.yaml";
  CliRun r = run_cli("check-log '" + yaml.string() + "'");
  expect_refused(r, yaml.string() + ":1: not a decision log", "check-log YAML");
  const fs::path empty = testing::write_scratch("empty.jsonl", "");
  r = run_cli("check-log '" + empty.string() + "'");
  expect_refused(r, "not a decision log", "check-log EMPTY");
  const fs::path json = testing::write_scratch("other.jsonl", "{\"step\":0,\"command\":1}\n");
  r = run_cli("check-log '" + json.string() + "'");
  expect_refused(r, "other.jsonl:1: not a decision log: the first line is not the start line",
                 "check-log JSON");
}

TEST(BadArguments, EvaluateCapsItsJobsAtAFewPerCoreAndSaysSo) {
  const CliRun r = run_cli("evaluate --scenario " + kScenario + " --worlds 2 --jobs 1024 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  EXPECT_NE(r.err.find("--jobs 1024 capped at " + std::to_string(4 * cores)), std::string::npos)
      << r.err;
  const CliRun one = run_cli("evaluate --scenario " + kScenario + " --worlds 2 --jobs 1 --json");
  EXPECT_EQ(r.out, one.out) << "the results do not depend on --jobs";
}

}  // namespace
}  // namespace beliefguard
