// `beliefguard evaluate` as other tools drive it: one JSON line per policy with the contract's
// keys, the same output for any --jobs, the Markdown and SVG reports, and located errors with
// exit 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using beliefguard::testing::CliRun;
using beliefguard::testing::repo_file;
using beliefguard::testing::run_cli;
using nlohmann::json;

const std::string kScenario = repo_file("deploy/scenarios/subt-12x12.yaml");

TEST(EvaluateCli, JsonLinePerPolicyWithTheContractKeys) {
  const CliRun r =
      run_cli("evaluate --scenario " + kScenario + " --worlds 6 --seed 5 --json --jobs 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = r.lines();
  ASSERT_EQ(lines.size(), 3u);
  const std::vector<std::string> policies{"nominal", "filter", "synthesize"};
  for (std::size_t i = 0; i < 3; ++i) {
    const json& p = lines[i];
    EXPECT_EQ(p["policy"], policies[i]);
    EXPECT_EQ(p["worlds"], 6);
    EXPECT_EQ(p["lookahead"], "predicted");
    for (const char* key : {"success_rate", "failure_rate", "timeout_rate", "constraint_violations",
                            "belief_safety_violations", "infeasible_steps", "mean_steps_to_success",
                            "interventions_per_mission", "min_h"})
      EXPECT_TRUE(p.contains(key)) << key;
    EXPECT_NEAR(p["success_rate"].get<double>() + p["failure_rate"].get<double>() +
                    p["timeout_rate"].get<double>(),
                1.0, 1e-12);
  }
  EXPECT_EQ(lines[1]["constraint_violations"], 0);
  EXPECT_EQ(lines[2]["constraint_violations"], 0);
}

TEST(EvaluateCli, DeterministicWhateverTheNumberOfJobs) {
  const std::string args =
      "evaluate --scenario " + kScenario + " --worlds 8 --seed 11 --json --policies nominal,filter";
  const CliRun one = run_cli(args + " --jobs 1");
  const CliRun two = run_cli(args + " --jobs 2");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(one.out, two.out);
  EXPECT_EQ(one.lines().size(), 2u);
  const CliRun other_seed =
      run_cli("evaluate --scenario " + kScenario +
              " --worlds 8 --seed 12 --json --policies nominal,filter --jobs 2");
  EXPECT_NE(one.out, other_seed.out);
}

TEST(EvaluateCli, TableAndReports) {
  const fs::path out = beliefguard::testing::scratch_dir() / "evaluation";
  fs::remove_all(out);
  const CliRun r =
      run_cli("evaluate --scenario " + kScenario +
              " --worlds 4 --lookahead worst_case --policies filter --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("lookahead worst_case"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("filter     4"), std::string::npos) << r.out;
  const std::string md = beliefguard::testing::slurp(out / "evaluation.md");
  EXPECT_NE(md.find("| filter | worst_case | 4 |"), std::string::npos) << md;
  const std::string svg = beliefguard::testing::slurp(out / "h_distribution.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
}

TEST(EvaluateCli, BadInputsExitTwoWithLocatedMessages) {
  const fs::path bad =
      beliefguard::testing::write_scratch("bad-scenario.yaml", "name: x\nalpha_typo: 0.3\n");
  CliRun r = run_cli("evaluate --scenario '" + bad.string() + "' --worlds 2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad.string() + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("error: "), std::string::npos) << r.err;

  r = run_cli("evaluate --scenario /nonexistent.yaml --worlds 2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent.yaml"), std::string::npos) << r.err;

  r = run_cli("evaluate --scenario " + kScenario + " --worlds 2 --lookahead optimistic");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown lookahead 'optimistic'"), std::string::npos) << r.err;

  r = run_cli("evaluate --scenario " + kScenario + " --worlds 2 --policies nominal,greedy");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown policy 'greedy'"), std::string::npos) << r.err;

  EXPECT_EQ(run_cli("evaluate --worlds 2").exit_code, 2);  // --scenario is required
  EXPECT_EQ(run_cli("evaluate --scenario " + kScenario + " --worlds 0").exit_code, 2);
  EXPECT_EQ(run_cli("evaluate --scenario " + kScenario + " --jobs 0").exit_code, 2);
  EXPECT_EQ(run_cli("evaluate --help").exit_code, 0);
}

}  // namespace
