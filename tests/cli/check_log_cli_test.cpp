// `beliefguard check-log` on decision logs written the way the arbiter writes them: a clean log
// passes, and each broken promise (replicas disagreeing, a step missing or decided twice
// differently, a command without a check, an executed action nobody checked) is named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using beliefguard::testing::CliRun;
using beliefguard::testing::run_cli;
using beliefguard::testing::scratch_dir;

const std::string kStart =
    R"({"event":"start","scenario":"s.yaml","mission":"00000000000000aa","seed":1,"algorithm":"filter","lookahead":"predicted","alpha":0.5,"fallback":0,"step_timeout_ms":5000,"robots":["uav","segway"]})";

std::string decision(int step,
                     int command,
                     const std::string& d0 = "00000000000000aa",
                     const std::string& d1 = "00000000000000aa") {
  return R"({"step":)" + std::to_string(step) + R"(,"proposed":)" + std::to_string(command) +
         R"(,"source":"nominal-planner","command":)" + std::to_string(command) +
         R"(,"moves":["stay","stay"],"fallback":false,"filtered":false,"feasible":true,"proposal_admissible":true,"constraint_violation":false,"h":[0.05],"h_min":0.05,"margin":0.02,"reason":"nominal admissible","belief_replica":0,"belief_digest":")" +
         d0 + R"(","digests":{"0":")" + d0 + R"(","1":")" + d1 + R"("}})";
}

std::string fallback(int step, const std::string& reason) {
  return R"({"step":)" + std::to_string(step) +
         R"(,"proposed":null,"source":null,"command":0,"moves":["stay","stay"],"fallback":true,"filtered":true,"feasible":null,"reason":")" +
         reason + R"(","belief_digest":null,"digests":{}})";
}

const std::string kEnd =
    R"({"event":"end","outcome":"success","steps":3,"decisions":3,"interventions":0,"constraint_violations":0,"belief_safety_violations":0,"fallbacks":0,"dropped_proposals":0})";

fs::path write_run(const std::string& name,
                   const std::vector<std::string>& lines,
                   const std::string& executed) {
  const fs::path dir = scratch_dir() / name;
  fs::create_directories(dir);
  std::ofstream log(dir / "decisions.jsonl");
  for (const std::string& l : lines) log << l << '\n';
  if (!executed.empty()) std::ofstream(dir / "executed.txt") << executed;
  return dir;
}

nlohmann::json check(const fs::path& dir, int expected_exit) {
  const CliRun r = run_cli("check-log --json '" + dir.string() + "'");
  EXPECT_EQ(r.exit_code, expected_exit) << r.out << r.err;
  return nlohmann::json::parse(r.out);
}

bool mentions(const nlohmann::json& report, const std::string& text) {
  for (const auto& p : report["problems"])
    if (p.get<std::string>().find(text) != std::string::npos) return true;
  return false;
}

TEST(CheckLog, ACleanLogWithAFallbackAndARestartedArbiterPasses) {
  const fs::path dir =
      write_run("clean",
                {kStart, decision(0, 4), fallback(1, "late: the belief of step 1 did not arrive"),
                 kStart, decision(1, 0), decision(2, 7), kEnd},
                "0 4\n1 0\n2 7\n");
  // decision(1, 0) after the fallback of step 1 names the same command: a re-logged step.
  const nlohmann::json r = check(dir, 0);
  EXPECT_EQ(r["decisions"], 3);
  EXPECT_EQ(r["fallbacks"], 1);
  EXPECT_EQ(r["relogged"], 1);
  EXPECT_EQ(r["executed_steps"], 3);
  EXPECT_EQ(r["unchecked_commands"], 0);
  EXPECT_EQ(r["outcome"], "success");
  EXPECT_TRUE(r["problems"].empty()) << r.dump();
  const CliRun text = run_cli("check-log '" + dir.string() + "/decisions.jsonl'");
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("every step decided once, every command checked, replicas agree"),
            std::string::npos);
}

TEST(CheckLog, DisagreeingReplicasAreNamed) {
  const nlohmann::json r = check(
      write_run(
          "digests",
          {kStart, decision(0, 4), decision(1, 2, "00000000000000aa", "00000000000000bb"), kEnd},
          ""),
      1);
  EXPECT_TRUE(
      mentions(r,
               "decisions.jsonl:3 (step 1): replicas disagree on the belief (0=00000000000000aa, "
               "1=00000000000000bb, used=00000000000000aa)"))
      << r.dump();
}

TEST(CheckLog, MissingAndTwiceDecidedStepsAreNamed) {
  const nlohmann::json gap =
      check(write_run("gap", {kStart, decision(0, 4), decision(3, 2), kEnd}, ""), 1);
  EXPECT_TRUE(mentions(gap, "(step 3): steps 1..2 were never decided")) << gap.dump();
  const nlohmann::json twice =
      check(write_run("twice", {kStart, decision(0, 4), decision(0, 5), kEnd}, ""), 1);
  EXPECT_TRUE(
      mentions(twice, "(step 0): step decided twice with different commands (4 at line 2, now 5)"))
      << twice.dump();
  const nlohmann::json late_start =
      check(write_run("late-start", {kStart, decision(1, 4), kEnd}, ""), 1);
  EXPECT_TRUE(mentions(late_start, "the first decision is not for step 0")) << late_start.dump();
}

TEST(CheckLog, CommandsWithoutACheckAreCounted) {
  const std::string unchecked =
      R"({"step":1,"command":3,"fallback":false,"reason":"","digests":{}})";  // no check, not a
                                                                              // fallback
  const nlohmann::json r =
      check(write_run("unchecked", {kStart, decision(0, 4), unchecked, fallback(2, "")},
                      "0 4\n1 3\n2 0\n3 9\n"),
            1);
  EXPECT_EQ(r["unchecked_commands"],
            3);  // step 1 unchecked, step 2's fallback has no reason, step 3 never logged
  EXPECT_TRUE(mentions(
      r, "decisions.jsonl:3 (step 1): command 3 with neither a check nor a fallback reason"))
      << r.dump();
  EXPECT_TRUE(mentions(
      r,
      "executed.txt:4: step 3: the robots executed joint action 9, which the decision log does not "
      "show checked"))
      << r.dump();
  EXPECT_EQ(r["outcome"], nullptr);
}

TEST(CheckLog, BadInputIsNamed) {
  const nlohmann::json r =
      check(write_run("garbage", {kStart, "{not json", decision(0, 1)}, "0 1\nzero one\n"), 1);
  EXPECT_TRUE(mentions(r, "decisions.jsonl:2: not a JSON line")) << r.dump();
  EXPECT_TRUE(mentions(r, "executed.txt:2: expected \"STEP JOINT_ACTION\", got 'zero one'"))
      << r.dump();
  const CliRun missing = run_cli("check-log '" + (scratch_dir() / "no-such-run").string() + "'");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no-such-run: cannot open the decision log"), std::string::npos)
      << missing.err;
}

}  // namespace
