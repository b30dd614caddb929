// The `beliefguard` command line as other tools drive it: the real binary, real files, exit codes,
// stdout JSON lines and stderr messages exactly as the I/O contract says.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using beliefguard::testing::CliRun;
using beliefguard::testing::run_cli;

std::string fixture(const std::string& name) {
  return "'" + (beliefguard::testing::project_data_dir() / "cli" / name).string() + "'";
}

fs::path write_temp(const std::string& name, const std::string& text) {
  return beliefguard::testing::write_scratch(name, text);
}

// ------------------------------------------------------------------------------------------
// check-model
TEST(CheckModel, TextSummary) {
  const CliRun r = run_cli("check-model " + fixture("tiger.pomdp"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("states:             2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("listen open-left open-right"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("discount:           0.95"), std::string::npos) << r.out;
}

TEST(CheckModel, JsonSummaryOfAMultiAgentCostModel) {
  const CliRun r = run_cli("check-model --json " + fixture("relay.dpomdp"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["agents"].size(), 2u);
  EXPECT_EQ(j["agents"][0]["name"], "a");
  EXPECT_EQ(j["agents"][1]["actions"], json::array({"wait", "send"}));
  EXPECT_EQ(j["states"], 2);
  EXPECT_EQ(j["joint_actions"], 4);
  EXPECT_EQ(j["joint_observations"], 4);
  EXPECT_DOUBLE_EQ(j["discount"].get<double>(), 0.9);
  EXPECT_EQ(j["values"], "cost");
  EXPECT_EQ(j["nonzeros"]["T"], 16);  // 4 joint actions × 2 rows × 2 successors
  EXPECT_EQ(j["nonzeros"]["O"], 4 * (1 + 4));
}

TEST(CheckModel, StatesListsEveryIndexAndName) {
  const CliRun text = run_cli("check-model --states " + fixture("tiger.pomdp"));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("state names (index name):\n  0 tiger-left\n  1 tiger-right\n"),
            std::string::npos)
      << text.out;
  const CliRun plain = run_cli("check-model " + fixture("tiger.pomdp"));
  EXPECT_EQ(plain.out.find("tiger-left"), std::string::npos) << "listed without --states";
  const CliRun j = run_cli("check-model --json --states " + fixture("relay.dpomdp"));
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const json line = json::parse(j.out);
  EXPECT_EQ(line["state_names"], json::array({"clear", "jammed"}));
  EXPECT_EQ(line["agents"][0]["observations"].size(), 2u);
  EXPECT_FALSE(json::parse(run_cli("check-model --json " + fixture("relay.dpomdp")).out)
                   .contains("state_names"));
}

TEST(CheckModel, InvalidFileExitsTwoWithLocatedError) {
  const fs::path bad =
      write_temp("bad.pomdp",
                 "discount: 0.9\nvalues: reward\nstates: 2\nactions: 1\nobservations: 1\n"
                 "T: 0 : 0 : 1 0.5\nT: 0 : 1 : 1 1.0\nO: * : * : 0 1.0\n");
  const CliRun r = run_cli("check-model '" + bad.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad.string() + ":6:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(": error: "), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(CheckModel, MissingFileExitsTwo) {
  const CliRun r = run_cli("check-model /nonexistent/model.pomdp");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("FILE: /nonexistent/model.pomdp does not exist"), std::string::npos)
      << r.err;
}

// ------------------------------------------------------------------------------------------ filter
TEST(Filter, TigerTraceFromFile) {
  const CliRun r =
      run_cli("filter " + fixture("tiger.pomdp") + " --trace " + fixture("tiger.trace"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = r.lines();
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0]["step"], 0);
  EXPECT_FALSE(lines[0].contains("action"));
  EXPECT_EQ(lines[0]["belief"], json::array({0.5, 0.5}));
  EXPECT_EQ(lines[0]["rewards"], json::array({-1.0, -45.0, -45.0}));
  EXPECT_EQ(lines[1]["step"], 1);
  EXPECT_EQ(lines[1]["action"], 0);
  EXPECT_EQ(lines[1]["observation"], 0);
  EXPECT_DOUBLE_EQ(lines[1]["belief"][0].get<double>(), 0.85);
  EXPECT_DOUBLE_EQ(lines[1]["belief"][1].get<double>(), 0.15);
  EXPECT_DOUBLE_EQ(lines[1]["rewards"][1].get<double>(), 0.85 * -100 + 0.15 * 10);
  EXPECT_EQ(lines[2]["observation"], 1);
  EXPECT_DOUBLE_EQ(lines[2]["belief"][0].get<double>(), 0.5);
  EXPECT_EQ(lines[3]["step"], 3);
  // 17 significant digits on the wire.
  EXPECT_NE(r.out.find("0.84999999999999998"), std::string::npos) << r.out;
}

TEST(Filter, ReadsStandardInputAndJointIndices) {
  const CliRun r = run_cli("filter " + fixture("relay.dpomdp"), "send,wait ok,ok\n3 0\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = r.lines();
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1]["action"], 2);
  EXPECT_EQ(lines[2]["action"], 3);
  EXPECT_EQ(lines[1]["rewards"].size(), 4u);
}

TEST(Filter, ImpossibleObservationExitsThreeAfterEarlierLines) {
  const fs::path trace =
      write_temp("det.trace", "# comment\nlook see-red\n\nlook see-blue\nlook see-red\n");
  const CliRun r = run_cli("filter " + fixture("det.pomdp") + " --trace '" + trace.string() + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.lines().size(), 2u);  // start + the first data line
  EXPECT_NE(r.err.find(trace.string() +
                       ":4: error: impossible observation 1 (see-blue) after action 0 (look)"),
            std::string::npos)
      << r.err;
}

TEST(Filter, BadTraceLinesExitTwoNamingTheLine) {
  for (const auto& [text, phrase] : std::vector<std::pair<std::string, std::string>>{
           {"listen\n", "expected 'ACTION OBSERVATION'"},
           {"listen hear-left extra\n", "expected 'ACTION OBSERVATION'"},
           {"shout hear-left\n", "unknown action 'shout'"},
           {"listen hear-up\n", "unknown observation 'hear-up'"},
           {"7 0\n", "joint action index 7 out of range (there are 3)"},
           {"listen,listen hear-left\n",
            "'listen,listen' names more actions than there are agents (1)"}}) {
    const CliRun r = run_cli("filter " + fixture("tiger.pomdp"), "listen hear-left\n" + text);
    EXPECT_EQ(r.exit_code, 2) << text;
    EXPECT_NE(r.err.find("<stdin>:2: error: " + phrase), std::string::npos)
        << text << " → " << r.err;
    EXPECT_EQ(r.lines().size(), 2u) << text;
  }
  const CliRun missing =
      run_cli("filter " + fixture("tiger.pomdp") + " --trace /nonexistent.trace");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--trace: /nonexistent.trace does not exist"), std::string::npos)
      << missing.err;
}

// Issue 11: `filter --trace /dev/zero` exited 0, and /dev/zero as a model or spec ran out of
// memory. Each is refused at its first byte, exit 2.
TEST(Filter, DevZeroIsNeitherATraceNorAModelNorASpec) {
  const CliRun trace = run_cli("filter " + fixture("tiger.pomdp") + " --trace /dev/zero");
  EXPECT_EQ(trace.exit_code, 2) << trace.err;
  EXPECT_NE(trace.err.find("/dev/zero:1:1: error: control character 0x00: a trace is text"),
            std::string::npos)
      << trace.err;
  const CliRun model = run_cli("check-model /dev/zero");
  EXPECT_EQ(model.exit_code, 2) << model.err;
  EXPECT_NE(model.err.find("/dev/zero:1:1: error: NUL byte"), std::string::npos) << model.err;
  const CliRun spec = run_cli("shield " + fixture("tiger.pomdp") + " --spec /dev/zero");
  EXPECT_EQ(spec.exit_code, 2) << spec.err;
  EXPECT_NE(spec.err.find("/dev/zero:1:1: error: NUL byte"), std::string::npos) << spec.err;
}

// ------------------------------------------------------------------------------------------ shield
TEST(Shield, GreedyOnTigerReportsEveryCandidate) {
  const CliRun r =
      run_cli("shield " + fixture("tiger.pomdp") + " --spec " + fixture("tiger-safety.yaml"),
              "listen hear-left\nlisten hear-left\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = r.lines();
  ASSERT_EQ(lines.size(), 2u);  // one decision per data line, before applying it
  const json& d0 = lines[0];
  EXPECT_EQ(d0["step"], 0);
  EXPECT_EQ(d0["algorithm"], "greedy");
  EXPECT_TRUE(d0["nominal"].is_null());
  EXPECT_FALSE(d0["filtered"]);
  EXPECT_TRUE(d0["feasible"]);
  EXPECT_DOUBLE_EQ(d0["h"].get<double>(), 0.5 - 0.3);
  ASSERT_EQ(d0["candidates"].size(), 3u);
  for (std::size_t a = 0; a < 3; ++a) {
    EXPECT_EQ(d0["candidates"][a]["action"], a);
    EXPECT_TRUE(d0["candidates"][a]["rejected_by"].empty());
  }
  // Listening keeps the belief (predicted lookahead): margin = α·h.
  EXPECT_NEAR(d0["candidates"][0]["margin"].get<double>(), 0.2 * 0.2, 1e-15);
  EXPECT_EQ(d0["action"], 0);  // listen (-1) beats opening (-45)
  // After hearing left twice P(right) = 0.0302: h < 0, every candidate judged against α(h) < 0.
  EXPECT_LT(lines[1]["h"].get<double>(), 0.0);
}

TEST(Shield, FilterNeedsANominalAndReportsFiltering) {
  const std::string base =
      "shield " + fixture("tiger.pomdp") + " --spec " + fixture("tiger-safety.yaml");
  const CliRun missing = run_cli(base + " --algorithm filter", "listen hear-left\n");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("<stdin>:1: error: algorithm 'filter' needs a NOMINAL"),
            std::string::npos)
      << missing.err;
  const CliRun r = run_cli(base + " --algorithm filter",
                           "listen hear-left open-left\nlisten hear-right listen\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = r.lines();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["algorithm"], "filter");
  EXPECT_EQ(lines[0]["nominal"], 1);
  EXPECT_EQ(lines[0]["action"],
            1);  // opening a door resets to uniform: admissible, passes unchanged
  EXPECT_FALSE(lines[0]["filtered"]);
  // At step 1 (P(right)=0.15 < 0.3, h<0) nominal listen keeps h: margin = α·h < 0 → replaced.
  EXPECT_EQ(lines[1]["nominal"], 0);
  EXPECT_FALSE(lines[1]["candidates"][0]["admissible"]);
  EXPECT_TRUE(lines[1]["filtered"]);
  EXPECT_NE(lines[1]["action"], 0);
}

TEST(Shield, PerAgentNamesTheRejectingAgentsAndMinimisesCost) {
  const CliRun r = run_cli("shield " + fixture("relay.dpomdp") + " --spec " +
                               fixture("relay-safety.yaml") + " --trace /dev/stdin",
                           "wait,wait ok,ok wait,wait\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = r.lines();
  ASSERT_EQ(lines.size(), 1u);
  const json& d = lines[0];
  EXPECT_EQ(d["algorithm"], "per-agent");
  EXPECT_NEAR(d["h"].get<double>(), 0.15, 1e-15);  // min(0.25 − 0.1, 0.6 − 0.1)
  EXPECT_EQ(d["candidates"][0]["rejected_by"], json::array());
  EXPECT_EQ(d["candidates"][2]["rejected_by"], json::array({"a"}));
  EXPECT_EQ(d["candidates"][3]["rejected_by"], json::array({"a", "b"}));
  EXPECT_TRUE(d["candidates"][1]["admissible"]);
  EXPECT_DOUBLE_EQ(d["candidates"][0]["reward"].get<double>(), 2.0);  // costs as written
  EXPECT_EQ(d["action"], 1);  // wait,send: the cheapest admissible
  EXPECT_EQ(d["nominal"], 0);
  EXPECT_TRUE(d["filtered"]);
}

TEST(Shield, PaperLookaheadMarksCandidatesUnderWhichTheObservationIsImpossible) {
  const CliRun r =
      run_cli("shield " + fixture("det.pomdp") + " --spec " + fixture("det-safety.yaml"),
              "look see-red\nlook see-red\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = r.lines();
  ASSERT_EQ(lines.size(), 2u);
  // Step 0: no observation yet → predicted. Painting makes the lamp blue: h 0.5 → −0.5, rejected.
  EXPECT_FALSE(lines[0]["candidates"][1]["admissible"]);
  EXPECT_NEAR(lines[0]["candidates"][1]["h_next"].get<double>(), -0.5, 1e-15);
  EXPECT_EQ(lines[0]["action"], 0);
  // Step 1: judged from b⁰ with z¹ = see-red; under `paint` see-red is impossible.
  EXPECT_TRUE(lines[1]["candidates"][1]["h_next"].is_null());
  EXPECT_TRUE(lines[1]["candidates"][1]["margin"].is_null());
  EXPECT_FALSE(lines[1]["candidates"][1]["admissible"]);
  EXPECT_TRUE(lines[1]["candidates"][0]["admissible"]);
}

TEST(Shield, ImpossibleObservationAndBadInputs) {
  const std::string base =
      "shield " + fixture("det.pomdp") + " --spec " + fixture("det-safety.yaml");
  const CliRun impossible = run_cli(base, "look see-red\nlook see-blue\nlook see-red\n");
  EXPECT_EQ(impossible.exit_code, 3);
  EXPECT_EQ(impossible.lines().size(), 2u);  // the decision at line 2 is printed before applying it
  EXPECT_NE(impossible.err.find("<stdin>:2: error: impossible observation"), std::string::npos)
      << impossible.err;

  const CliRun bad_line = run_cli(base, "look\n");
  EXPECT_EQ(bad_line.exit_code, 2);
  EXPECT_NE(bad_line.err.find("<stdin>:1: error: expected 'EXECUTED OBSERVATION [NOMINAL]'"),
            std::string::npos);

  const fs::path spec =
      write_temp("bad-spec.yaml", "alpha: 1.5\nbarrier:\n  at_least: {states: [red], p: 0.5}\n");
  const CliRun bad_spec = run_cli(
      "shield " + fixture("det.pomdp") + " --spec '" + spec.string() + "'", "look see-red\n");
  EXPECT_EQ(bad_spec.exit_code, 2);
  EXPECT_NE(bad_spec.err.find(spec.string() + ":1:"), std::string::npos) << bad_spec.err;
  EXPECT_NE(bad_spec.err.find("alpha"), std::string::npos) << bad_spec.err;

  const CliRun bad_algorithm = run_cli(base + " --algorithm fastest", "look see-red\n");
  EXPECT_EQ(bad_algorithm.exit_code, 2);
  EXPECT_NE(bad_algorithm.err.find("unknown algorithm 'fastest'"), std::string::npos)
      << bad_algorithm.err;
}

TEST(Shield, ClosedLoopOnTheShippedModelKeepsTheBeliefSafe) {
  const fs::path models =
      fs::path(BELIEFGUARD_TEST_DATA_DIR).parent_path().parent_path() / "deploy" / "models";
  const CliRun r = run_cli("shield '" + (models / "two_lane.dpomdp").string() + "' --spec '" +
                           (models / "two_lane-safety.yaml").string() +
                           "' --closed-loop 25 --seed 3 --lookahead worst_case");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = r.lines();
  ASSERT_EQ(lines.size(), 26u);
  const json& summary = lines.back()["summary"];
  EXPECT_EQ(summary["steps"], 25);
  if (summary["infeasible_steps"] == 0) {
    EXPECT_EQ(summary["belief_safety_violations"], 0);  // Theorem 1
  }
  EXPECT_GT(summary["interventions"].get<int>(), 0);
  EXPECT_GT(summary["unshielded_belief_safety_violations"].get<int>(),
            0);  // the nominal alone is unsafe
}

// ------------------------------------------------------------------------------------------ usage
TEST(Usage, HelpForEverySubcommandAndUsageErrors) {
  for (const std::string sub : {"", "check-model ", "filter ", "shield "}) {
    const CliRun r = run_cli(sub + "--help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << r.out;
  }
  EXPECT_EQ(run_cli("").exit_code, 2);
  EXPECT_EQ(run_cli("frobnicate").exit_code, 2);
  EXPECT_EQ(run_cli("check-model").exit_code, 2);
  EXPECT_EQ(run_cli("shield " + fixture("det.pomdp")).exit_code, 2);  // --spec is required
  const CliRun both = run_cli("shield " + fixture("det.pomdp") + " --spec " +
                              fixture("det-safety.yaml") + " --closed-loop 3 --trace x");
  EXPECT_EQ(both.exit_code, 2);
}

}  // namespace
