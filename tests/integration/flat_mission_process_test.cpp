// Your model over DDS: `beliefguard run --model M --spec S --steps N` lives the mission of
// `beliefguard shield M --spec S --closed-loop N` — per step the decision log's proposed, command,
// filtered, feasible and h_min equal the shield's nominal, action, filtered, feasible and h, bit
// for bit — over Fast DDS, Cyclone DDS and mixed vendors, for MADP and Cassandra models, Algorithms
// 1-3, every lookahead, and with the owner replica killed mid-mission. Each test its own domain id.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace beliefguard {
namespace {

namespace fs = std::filesystem;

struct FlatCase {
  std::string model;  // a path
  std::string spec;
  std::size_t steps = 12;
  std::uint64_t seed = 1;
  std::string vendor = "cyclonedds";
  std::uint32_t domain = 0;
  std::string algorithm;  // "": the spec's
  std::string lookahead;  // "": the spec's
  std::string fault;      // e.g. kill:belief-0@step=4
};

std::string spec_with_lookahead(const FlatCase& c) {
  if (c.lookahead.empty()) return c.spec;
  return testing::write_scratch(fs::path(c.spec).stem().string() + "-" + c.lookahead + ".yaml",
                                "lookahead: " + c.lookahead + "\n" + testing::slurp(c.spec))
      .string();
}

std::vector<nlohmann::json> json_lines(const std::string& text, const char* key) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains(key)) out.push_back(std::move(j));
  }
  return out;
}

void expect_run_is_shield(const FlatCase& c) {
  const std::string spec = spec_with_lookahead(c);
  const std::string algorithm = c.algorithm.empty() ? "" : " --algorithm " + c.algorithm;
  const std::string common =
      c.model + " --spec " + spec + " --seed " + std::to_string(c.seed) + algorithm;
  const testing::CliRun shield =
      testing::run_cli("shield " + common + " --closed-loop " + std::to_string(c.steps));
  ASSERT_EQ(shield.exit_code, 0) << shield.err;
  const std::vector<nlohmann::json> reference = json_lines(shield.out, "nominal");
  ASSERT_EQ(reference.size(), c.steps);

  const fs::path out = testing::scratch_dir() / ("flat-" + std::to_string(c.domain));
  const testing::CliRun run =
      testing::run_cli("run --model " + common + " --steps " + std::to_string(c.steps) + " --dds " +
                       c.vendor + " --domain " + std::to_string(c.domain) + " --replicas 2" +
                       (c.fault.empty() ? "" : " --fault " + c.fault) +
                       // A generous step deadline: a slow sanitizer build on a loaded machine must
                       // not trigger fallbacks.
                       " --step-timeout-ms 30000 --timeout 150 --json --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json last = run.lines().back();
  EXPECT_EQ(last["outcome"], "completed");
  EXPECT_EQ(last["steps"], c.steps);
  EXPECT_EQ(last["unchecked_commands"], 0);
  if (!c.fault.empty()) {
    EXPECT_EQ(last["faults"][0]["carried_out"], true) << last.dump();
    EXPECT_LT(last["faults"][0]["step"].get<std::size_t>() + 20, c.steps)
        << "the fault must land mid-mission";
  }

  const std::vector<nlohmann::json> decisions =
      json_lines(testing::slurp(out / "decisions.jsonl"), "command");
  ASSERT_EQ(decisions.size(), c.steps) << "every step decided once";
  for (std::size_t t = 0; t < c.steps; ++t) {
    const nlohmann::json& d = decisions[t];
    const nlohmann::json& r = reference[t];
    SCOPED_TRACE("step " + std::to_string(t));
    EXPECT_EQ(d["step"], t);
    EXPECT_EQ(d["fallback"], false) << d["reason"];
    EXPECT_EQ(d["proposed"], r["nominal"]);
    EXPECT_EQ(d["command"], r["action"]);
    EXPECT_EQ(d["filtered"], r["filtered"]);
    EXPECT_EQ(d["feasible"], r["feasible"]);
    // Both print 17 significant digits: equal text is equal bits.
    EXPECT_EQ(d["h_min"].get<double>(), r["h"].get<double>());
  }
}

std::string madp(const std::string& name) {
  const fs::path dir = testing::shared_data_dir();
  return dir.empty() ? std::string() : (dir / "dpomdp" / "madp" / (name + ".dpomdp")).string();
}
std::string spec(const std::string& name) {
  return (testing::project_data_dir() / "spec" / (name + "-safety.yaml")).string();
}

FlatCase shipped_two_lane(const std::string& vendor, std::uint32_t domain) {
  return {testing::repo_file("deploy/models/two_lane.dpomdp"),
          testing::repo_file("deploy/models/two_lane-safety.yaml"),
          16,
          3,
          vendor,
          domain,
          "",
          "",
          ""};
}
FlatCase tiger(const std::string& vendor, std::uint32_t domain) {
  return {(testing::project_data_dir() / "cli" / "tiger.pomdp").string(),
          (testing::project_data_dir() / "cli" / "tiger-safety.yaml").string(),
          20,
          1,
          vendor,
          domain,
          "filter",
          "",
          ""};
}

#define REQUIRE_MADP(name) \
  if (madp(name).empty())  \
  GTEST_SKIP() << "../shared/data not found (set BELIEFGUARD_SHARED_DATA): " name " skipped"

const char* const kVendors[] = {"fastdds", "cyclonedds", "mixed"};

class FlatMissionProcesses : public ::testing::TestWithParam<int> {
 protected:
  std::string vendor() const { return kVendors[GetParam()]; }
  std::uint32_t domain(std::uint32_t base) const {
    return base + static_cast<std::uint32_t>(GetParam());
  }
};

TEST_P(FlatMissionProcesses, TwoLaneShipped) {
  expect_run_is_shield(shipped_two_lane(vendor(), domain(100)));
}

TEST_P(FlatMissionProcesses, TigerCassandraSingleAgent) {
  expect_run_is_shield(tiger(vendor(), domain(103)));
}

TEST_P(FlatMissionProcesses, Dectiger) {
  REQUIRE_MADP("dectiger");
  expect_run_is_shield(
      {madp("dectiger"), spec("dectiger"), 20, 2, vendor(), domain(106), "", "", ""});
}

TEST_P(FlatMissionProcesses, Mars) {
  REQUIRE_MADP("Mars");
  expect_run_is_shield({madp("Mars"), spec("Mars"), 12, 2, vendor(), domain(109), "", "", ""});
}

TEST_P(FlatMissionProcesses, FireFighting2025States) {
  REQUIRE_MADP("fireFighting_2_4_3");
  expect_run_is_shield({madp("fireFighting_2_4_3"), spec("fireFighting_2_4_3"), 12, 1, vendor(),
                        domain(112), "", "", ""});
}

TEST_P(FlatMissionProcesses, MarsAlgorithm1) {
  REQUIRE_MADP("Mars");
  expect_run_is_shield(
      {madp("Mars"), spec("Mars"), 12, 3, vendor(), domain(115), "greedy", "", ""});
}

TEST_P(FlatMissionProcesses, MarsAlgorithm2) {
  REQUIRE_MADP("Mars");
  expect_run_is_shield(
      {madp("Mars"), spec("Mars"), 12, 3, vendor(), domain(118), "per-agent", "", ""});
}

TEST_P(FlatMissionProcesses, MarsWorstCase) {
  REQUIRE_MADP("Mars");
  expect_run_is_shield(
      {madp("Mars"), spec("Mars"), 12, 2, vendor(), domain(121), "", "worst_case", ""});
}

TEST_P(FlatMissionProcesses, MarsPaperLookahead) {
  REQUIRE_MADP("Mars");
  expect_run_is_shield({madp("Mars"), spec("Mars"), 12, 2, vendor(), domain(124), "", "paper", ""});
}

TEST_P(FlatMissionProcesses, OwnerReplicaKilledMidMissionChangesNothing) {
  // Long enough that the kill lands mid-mission: unpaced, a step takes about a millisecond.
  FlatCase c = shipped_two_lane(vendor(), domain(127));
  c.steps = 600;
  c.fault = "kill:belief-0@step=60";
  expect_run_is_shield(c);
}

// A process started with other files (here the spec with another α) is never merged into the
// mission: the world refuses it by name with both identities, it exits 2 saying so, and the mission
// is the one its own files describe.
TEST_P(FlatMissionProcesses, AProcessOfAnotherSpecIsRefusedAndChangesNothing) {
  const FlatCase c = shipped_two_lane(vendor(), domain(90));
  std::string other =
      testing::slurp(testing::repo_path_unquoted("deploy/models/two_lane-safety.yaml"));
  other.replace(other.find("alpha: 0.3"), 10, "alpha: 0.2");
  const fs::path other_spec =
      testing::write_scratch("two_lane-other-alpha-" + vendor() + ".yaml", other);
  const std::string agent_vendor = vendor() == "mixed" ? "fastdds" : vendor();
  const fs::path log = testing::scratch_dir() / ("foreign-agent-" + vendor() + ".log");
  const fs::path bin = fs::path(BELIEFGUARD_CLI_PATH).parent_path();
  const pid_t foreign = testing::spawn_to_file(
      {(bin / "beliefguard-agent").string(), "--model",
       testing::repo_path_unquoted("deploy/models/two_lane.dpomdp"), "--spec", other_spec.string(),
       "--steps", "16", "--agent", "uav", "--dds", agent_vendor, "--domain",
       std::to_string(c.domain), "--loopback", "--qos",
       testing::repo_path_unquoted("deploy/qos/" + agent_vendor + ".xml")},
      log, true);
  ASSERT_GT(foreign, 0);
  expect_run_is_shield(c);
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  pid_t done = 0;
  while ((done = waitpid(foreign, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (done == 0) {
    ::kill(foreign, SIGKILL);
    waitpid(foreign, &status, 0);
    FAIL() << "the agent of the other spec was never refused\n" << testing::slurp(log);
  }
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << testing::slurp(log);
  const std::string text = testing::slurp(log);
  EXPECT_TRUE(
      std::regex_search(text, std::regex("the world of mission [0-9a-f]{16} refused this process: "
                                         "it was started for mission [0-9a-f]{16}")))
      << text;
}

INSTANTIATE_TEST_SUITE_P(Vendors,
                         FlatMissionProcesses,
                         ::testing::Range(0, 3),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::string(kVendors[i.param]) == "fastdds"
                                      ? std::string("FastDds")
                                  : std::string(kVendors[i.param]) == "cyclonedds"
                                      ? std::string("CycloneDds")
                                      : std::string("Mixed");
                         });

}  // namespace
}  // namespace beliefguard
