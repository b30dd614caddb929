// The distributed mission as real OS processes: `beliefguard run` over Fast DDS, Cyclone DDS and
// mixed vendors (each test its own domain id, loopback), compared with the single-process mission.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission.hpp"
#include "cli_runner.hpp"

namespace beliefguard {
namespace {

const std::string kScenario =
    std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/scenarios/subt-12x12.yaml";

// A keyring for the scenario (`beliefguard keys`), made once per test process.
const std::string& keyring() {
  static const std::string dir = [] {
    const std::filesystem::path d = testing::scratch_dir() / "mission-keyring";
    std::filesystem::remove_all(d);
    const testing::CliRun r =
        testing::run_cli("keys --scenario " + kScenario + " --replicas 2 --out " + d.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d.string();
  }();
  return dir;
}

// `extra`: more arguments for run (--secure DIR).
void expect_run_is_simulate(const std::string& vendor,
                            std::uint32_t domain,
                            std::uint64_t seed,
                            std::uint32_t replicas,
                            const std::string& extra = "") {
  const GridScenario sc = load_scenario(kScenario);
  const grid::GridModel model(sc.params);
  const sim::MissionResult ref = sim::run_mission(model, sc.mission, sim::Policy::kFilter, seed);
  const std::filesystem::path out =
      testing::scratch_dir() / ("run-" + vendor + "-" + std::to_string(domain));
  const testing::CliRun run = testing::run_cli(
      "run --scenario " + kScenario + " --seed " + std::to_string(seed) + " --dds " + vendor +
      " --domain " + std::to_string(domain) + " --replicas " + std::to_string(replicas) +
      // A generous step deadline: this test compares with simulate, so a
      // slow sanitizer build on a loaded machine must not trigger fallbacks.
      " --step-timeout-ms 30000 --timeout 90 --json --out " + out.string() + " " + extra);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto lines = run.lines();
  ASSERT_FALSE(lines.empty());
  const nlohmann::json& last = lines.back();
  EXPECT_EQ(last["outcome"], sim::to_string(ref.outcome));
  EXPECT_EQ(last["steps"], ref.steps);
  EXPECT_EQ(last["interventions"], ref.interventions);
  EXPECT_EQ(last["constraint_violations"], ref.constraint_violations);
  EXPECT_EQ(last["belief_safety_violations"], ref.belief_safety_violations);
  EXPECT_EQ(last["processes"].size(),
            3 + model.num_robots() + replicas);  // world, planner, arbiter
  for (const auto& p : last["processes"]) EXPECT_EQ(p["exit"], 0) << p["name"];
  // The decision log is run_mission's, step for step.
  std::vector<nlohmann::json> decisions;
  std::ifstream in(out / "decisions.jsonl");
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("command")) decisions.push_back(j);
  }
  ASSERT_EQ(decisions.size(), ref.steps_taken.size());
  for (std::size_t t = 0; t < decisions.size(); ++t) {
    EXPECT_EQ(decisions[t]["command"], ref.steps_taken[t].taken) << "step " << t;
    EXPECT_EQ(decisions[t]["proposed"], ref.steps_taken[t].proposed) << "step " << t;
    EXPECT_EQ(decisions[t]["fallback"], false) << "step " << t;
  }
  // The picture is the mission, drawn once: byte for byte what simulate draws for the seed.
  const std::filesystem::path simulated = out / "simulate.svg";
  const testing::CliRun sim_run =
      testing::run_cli("simulate --scenario " + kScenario + " --seed " + std::to_string(seed) +
                       " --policy filter --svg " + simulated.string());
  ASSERT_EQ(sim_run.exit_code, 0) << sim_run.err;
  const std::string picture = testing::slurp(out / "mission.svg");
  EXPECT_NE(picture.find(std::string("outcome: <tspan font-weight=\"bold\">") +
                         sim::to_string(ref.outcome)),
            std::string::npos);
  EXPECT_TRUE(picture == testing::slurp(simulated))
      << "run's mission.svg differs from simulate --svg";
}

TEST(MissionProcesses, FastDds) { expect_run_is_simulate("fastdds", 81, 3, 1); }
TEST(MissionProcesses, CycloneDds) { expect_run_is_simulate("cyclonedds", 82, 3, 1); }
TEST(MissionProcesses, MixedWithTwoReplicas) { expect_run_is_simulate("mixed", 83, 1, 2); }

// DDS Security: authenticated, access-controlled and encrypted, the same mission.
TEST(SecureMissionProcesses, FastDds) {
  expect_run_is_simulate("fastdds", 212, 3, 1, "--secure " + keyring());
}
TEST(SecureMissionProcesses, CycloneDds) {
  expect_run_is_simulate("cyclonedds", 213, 3, 1, "--secure " + keyring());
}
// Mixed vendors under DDS Security are refused before anything starts, with the reason
// (docs/security.md); the transports themselves interoperate (secure_transport_test).
TEST(SecureMissionProcesses, MixedIsRefusedWithTheReason) {
  const std::filesystem::path out = testing::scratch_dir() / "run-secure-mixed";
  const testing::CliRun run =
      testing::run_cli("run --scenario " + kScenario + " --dds mixed --domain 214 --secure " +
                       keyring() + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("--secure with --dds mixed: secure handshakes between"), std::string::npos)
      << run.err;
  EXPECT_FALSE(std::filesystem::exists(out / "world.log")) << "nothing may start";
}

}  // namespace
}  // namespace beliefguard
