// `beliefguard run --model`: what is wrong with the files or the arguments is refused before any
// process starts (exit 2, the message naming FILE:LINE:COL and the value, no --out folder made).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_runner.hpp"

namespace beliefguard {
namespace {

namespace fs = std::filesystem;

const std::string kTiger = std::string(BELIEFGUARD_TEST_DATA_DIR) + "/cli/tiger.pomdp";

testing::CliRun run_with_spec(const std::string& name,
                              const std::string& spec,
                              const std::string& more) {
  const fs::path file = testing::write_scratch(name + ".yaml", spec);
  return testing::run_cli("run --model " + kTiger + " --spec " + file.string() + " --domain 99 " +
                          more + " --out " + (testing::scratch_dir() / ("out-" + name)).string());
}

TEST(RunModelCli, ASpecNamingAStateTheModelLacksIsRefusedBeforeAnyProcessStarts) {
  const testing::CliRun r = run_with_spec(
      "unknown-state",
      "alpha: 0.3\nalgorithm: filter\nbarrier:\n  at_least: {states: [tiger-middle], p: 0.3}\n",
      "--steps 3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown-state.yaml:4:23: error: states: unknown state 'tiger-middle'"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(testing::scratch_dir() / "out-unknown-state")) << "nothing may start";
}

TEST(RunModelCli, AFallbackThatIsNotAJointActionIsRefused) {
  const testing::CliRun r = run_with_spec("bad-fallback",
                                          "alpha: 0.3\nalgorithm: filter\nbarrier:\n  at_least: "
                                          "{states: [tiger-left], p: 0.3}\nfallback: \"jump\"\n",
                                          "--steps 3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad-fallback.yaml:5:11: error: fallback: unknown action 'jump'"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(testing::scratch_dir() / "out-bad-fallback"));
}

TEST(RunModelCli, TheExternalWorldNeedsAModelAndTheRobotsAsAgents) {
  const std::string spec =
      "alpha: 0.3\nalgorithm: filter\nbarrier:\n  at_least: {states: [tiger-left], p: 0.3}\n";
  testing::CliRun r = run_with_spec("external-no-agents", spec, "--steps 3 --world external");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--world external: the robots sense and act themselves, so they are the "
                       "agents: add --external-agents"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(testing::scratch_dir() / "out-external-no-agents"));
  const fs::path out = testing::scratch_dir() / "out-external-grid";
  r = testing::run_cli("run --world external --external-agents --domain 99 --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--world external: the grid's world is the case study's simulator"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  r = testing::run_cli("run --world moon --domain 99");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--world"), std::string::npos) << r.err;
}

TEST(RunModelCli, AFlatModelNeedsItsLengthAndASpecAndNotAScenarioToo) {
  const std::string spec =
      "alpha: 0.3\nalgorithm: filter\nbarrier:\n  at_least: {states: [tiger-left], p: 0.3}\n";
  testing::CliRun r = run_with_spec("no-steps", spec, "");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("tiger.pomdp: error: a flat model has no terminal states"),
            std::string::npos)
      << r.err;
  r = testing::run_cli("run --model " + kTiger + " --steps 3 --domain 99");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--spec"), std::string::npos) << r.err;
  r = testing::run_cli("run --model " + kTiger + " --scenario " + kTiger + " --steps 3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--scenario excludes --model"), std::string::npos) << r.err;
  r = testing::run_cli("run --model /nonexistent/model.dpomdp --spec x.yaml --steps 3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/model.dpomdp"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace beliefguard
