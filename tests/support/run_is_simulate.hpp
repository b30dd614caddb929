// `beliefguard run` of a scenario compared with the single-process mission of the same seed:
// the outcome and counters, every process's exit, the decision log and the executed log step for
// step, and the picture byte for byte.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission.hpp"
#include "cli_runner.hpp"

namespace beliefguard::testing {

inline const std::string kScenario =
    std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/scenarios/subt-12x12.yaml";

/// The run's report line (`run --json`'s last) has run_mission's outcome and counters.
inline void expect_report_is(const nlohmann::json& last, const sim::MissionResult& ref) {
  EXPECT_EQ(last["outcome"], sim::to_string(ref.outcome));
  EXPECT_EQ(last["steps"], ref.steps);
  EXPECT_EQ(last["interventions"], ref.interventions);
  EXPECT_EQ(last["constraint_violations"], ref.constraint_violations);
  EXPECT_EQ(last["belief_safety_violations"], ref.belief_safety_violations);
}

/// The run's decision log (in `out`) is run_mission's, step for step, without a fallback.
inline void expect_decision_log_is(const std::filesystem::path& out,
                                   const sim::MissionResult& ref) {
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
}

inline std::filesystem::path out_of(const std::string& vendor, std::uint32_t domain) {
  return scratch_dir() / ("run-" + vendor + "-" + std::to_string(domain));
}

// `extra`: more arguments for run (--secure DIR, --fault …). The run's folder is `out_dir`, by
// default out_of(vendor, domain).
inline void expect_run_is_simulate(const std::string& vendor,
                                   std::uint32_t domain,
                                   std::uint64_t seed,
                                   std::uint32_t replicas,
                                   const std::string& extra = "",
                                   const std::string& scenario = kScenario,
                                   const std::filesystem::path& out_dir = {}) {
  const GridScenario sc = load_scenario(scenario);
  const grid::GridModel model(sc.params);
  const sim::MissionResult ref = sim::run_mission(model, sc.mission, sim::Policy::kFilter, seed);
  const std::filesystem::path out = out_dir.empty() ? out_of(vendor, domain) : out_dir;
  const CliRun run = run_cli(
      "run --scenario " + scenario + " --seed " + std::to_string(seed) + " --dds " + vendor +
      " --domain " + std::to_string(domain) + " --replicas " + std::to_string(replicas) +
      // Generous step and start deadlines: this test compares with simulate, so a slow sanitizer
      // build on a loaded machine (DDS Security handshakes too) must not trigger fallbacks.
      " --step-timeout-ms 30000 --start-timeout-ms 120000 --timeout 400 --json --out " +
      out.string() + " " + extra);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto lines = run.lines();
  ASSERT_FALSE(lines.empty());
  const nlohmann::json& last = lines.back();
  expect_report_is(last, ref);
  EXPECT_EQ(last["processes"].size(),
            3 + model.num_robots() + replicas);  // world, planner, arbiter
  // Every process ends 0 but those a fault killed (SIGKILL: 137).
  std::vector<std::string> killed;
  if (last.contains("faults"))
    for (const auto& f : last["faults"]) {
      const std::string spec = f["spec"];
      if (spec.rfind("kill:", 0) == 0) killed.push_back(spec.substr(5, spec.find('@') - 5));
    }
  for (const auto& p : last["processes"]) {
    const bool was_killed = std::find(killed.begin(), killed.end(), p["name"]) != killed.end();
    EXPECT_EQ(p["exit"], was_killed ? 137 : 0) << p["name"];
  }
  expect_decision_log_is(out, ref);
  // What the world executed (its --executed-log: "STEP JOINT_ACTION" lines) is what it decided.
  std::ifstream executed(out / "executed.txt");
  std::size_t t = 0;
  for (std::uint64_t step = 0, joint = 0; executed >> step >> joint; ++t) {
    ASSERT_LT(t, ref.steps_taken.size());
    EXPECT_EQ(step, t);
    EXPECT_EQ(joint, ref.steps_taken[t].taken) << "executed at step " << t;
  }
  EXPECT_EQ(t, ref.steps_taken.size()) << "executed steps";
  // The picture is the mission, drawn once: byte for byte what simulate draws for the seed.
  const std::filesystem::path simulated = out / "simulate.svg";
  const CliRun sim_run =
      run_cli("simulate --scenario " + scenario + " --seed " + std::to_string(seed) +
              " --policy filter --svg " + simulated.string());
  ASSERT_EQ(sim_run.exit_code, 0) << sim_run.err;
  const std::string picture = slurp(out / "mission.svg");
  EXPECT_NE(picture.find(std::string("outcome: <tspan font-weight=\"bold\">") +
                         sim::to_string(ref.outcome)),
            std::string::npos);
  EXPECT_TRUE(picture == slurp(simulated)) << "run's mission.svg differs from simulate --svg";
}

}  // namespace beliefguard::testing
