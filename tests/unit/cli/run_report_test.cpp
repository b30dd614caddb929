// `beliefguard run`'s report alone: a given outcome and process records → the JSON line and the
// text the user reads; the kill count; the outcome read back from a decision log.
#include "run_report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace beliefguard::cli {
namespace {

namespace fs = std::filesystem;

RunReport clean_run() {
  RunReport r;
  r.mission_name = "subt-12x12";
  r.dds = "fastdds";
  r.domain = 7;
  r.seed = 3;
  r.replicas = 2;
  r.picture = true;
  r.out_dir = "/tmp/run";
  r.memory_judged_after_steps = 1200;
  r.end = MissionEnd{"success", 27, 4, 0, 0};
  r.processes = {{"world", 0, 1, 0, false, false, 2000, std::nullopt},
                 {"belief-0", 0, 1, 0, false, false, 3000, std::nullopt}};
  r.executed_steps = 27;
  return r;
}

RunReport run_with_faults() {
  RunReport r = clean_run();
  r.replicas = 1;
  r.processes[1] = {"belief-0", 0, 2, 1, false, false, 3100, std::nullopt};
  r.processes.push_back({"belief-1", 137, 1, 1, true, true, 2900, std::nullopt});
  r.faults = {{"kill:belief-0@step=5", 5, 812, ""},
              {"restart:belief-0@after=500", std::nullopt, 1312, ""},
              {"kill:planner@step=90", 20, 2000, "planner had already exited"}};
  r.kills = {1, 1};
  return r;
}

TEST(RunReport, JsonOfACleanRun) {
  EXPECT_EQ(run_report_json(clean_run()),
            "{\"outcome\":\"success\",\"steps\":27,\"interventions\":4,\"constraint_violations\":0,"
            "\"belief_safety_violations\":0,\"processes\":["
            "{\"name\":\"world\",\"exit\":0,\"starts\":1,\"killed\":0,\"peak_rss_kb\":2000,"
            "\"memory\":null},"
            "{\"name\":\"belief-0\",\"exit\":0,\"starts\":1,\"killed\":0,\"peak_rss_kb\":3000,"
            "\"memory\":null}],"
            "\"faults\":[],\"executed_steps\":27,\"unchecked_commands\":0,\"kills\":0,"
            "\"kills_survived\":0}\n");
}

TEST(RunReport, TextOfACleanRun) {
  EXPECT_EQ(run_report_text(clean_run()),
            "subt-12x12 over fastdds (domain 7, seed 3, 2 replicas): success after 27 steps, 4 "
            "interventions, 0 constraint violations, 0 belief-safety violations\n"
            "  world: exit 0\n"
            "  belief-0: exit 0\n"
            "logs, decisions.jsonl and mission.svg in /tmp/run\n");
}

TEST(RunReport, JsonOfFaultsAndAProcessStillUnaccountedFor) {
  RunReport r = run_with_faults();
  r.processes[0].exit = std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(run_report_json(r));
  EXPECT_TRUE(j["processes"][0]["exit"].is_null());
  EXPECT_EQ(j["processes"][1]["starts"], 2);
  EXPECT_EQ(j["processes"][1]["killed"], 1);
  EXPECT_EQ(j["processes"][2]["exit"], 137);
  ASSERT_EQ(j["faults"].size(), 3u);
  EXPECT_EQ(j["faults"][0], nlohmann::json::parse(R"({"spec":"kill:belief-0@step=5","fired":true,
            "step":5,"ms":812,"carried_out":true})"));
  EXPECT_TRUE(j["faults"][1]["step"].is_null());
  EXPECT_EQ(j["faults"][2]["carried_out"], false);
  EXPECT_EQ(j["kills"], 1);
  EXPECT_EQ(j["kills_survived"], 1);
}

TEST(RunReport, TextOfFaults) {
  EXPECT_EQ(run_report_text(run_with_faults()),
            "subt-12x12 over fastdds (domain 7, seed 3, 1 replica): success after 27 steps, 4 "
            "interventions, 0 constraint violations, 0 belief-safety violations\n"
            "  world: exit 0\n"
            "  belief-0: exit 0 (started 2×, killed 1× by faults)\n"
            "  belief-1: exit 137 (started 1×, killed 1× by faults)\n"
            "steps executed 27, kills 1 (survived 1), commands executed without a check 0\n"
            "  fault kill:belief-0@step=5: carried out at 812 ms, after step 5\n"
            "  fault restart:belief-0@after=500: carried out at 1312 ms\n"
            "  fault kill:planner@step=90: not carried out: planner had already exited at 2000 ms, "
            "after step 20\n"
            "logs, decisions.jsonl and mission.svg in /tmp/run\n");
}

TEST(RunReport, ATimeBoundStopBeforeTheEndLineReadsAsStoppedWithTheExecutedSteps) {
  RunReport r = clean_run();
  r.bounded_stop = true;
  r.end = MissionEnd{};
  r.executed_steps = 4321;
  const nlohmann::json j = nlohmann::json::parse(run_report_json(r));
  EXPECT_EQ(j["outcome"], "stopped");
  EXPECT_EQ(j["steps"], 4321);
  r.end.outcome = "success";
  r.end.steps = 5000;
  EXPECT_EQ(nlohmann::json::parse(run_report_json(r))["steps"], 5000);  // the end line's
}

TEST(RunReport, AFaultWhoseTriggerNeverCameIsListedAsNotFired) {
  RunReport r = clean_run();
  r.not_fired = {"kill:belief-1@step=150"};
  const nlohmann::json j = nlohmann::json::parse(run_report_json(r));
  ASSERT_EQ(j["faults"].size(), 1u);
  EXPECT_EQ(j["faults"][0], nlohmann::json::parse(R"({"spec":"kill:belief-1@step=150",
            "fired":false,"step":null,"ms":null,"carried_out":false})"));
  EXPECT_NE(run_report_text(r).find(
                "  fault kill:belief-1@step=150: not fired (the run ended before its trigger)\n"),
            std::string::npos)
      << run_report_text(r);
}

TEST(RunReport, WithoutAnEndLineTheStepsAreTheStepsDecided) {
  RunReport r = clean_run();
  r.end = MissionEnd{};
  r.steps_decided = 1001;
  EXPECT_EQ(nlohmann::json::parse(run_report_json(r))["steps"], 1001);
  EXPECT_EQ(run_report_text(r).substr(0, run_report_text(r).find('\n')),
            "subt-12x12 over fastdds (domain 7, seed 3, 2 replicas): no outcome (no end line in "
            "the decision log) after 1001 steps decided, 0 interventions, 0 constraint violations, "
            "0 belief-safety violations");
}

TEST(RunReport, ASoakReportsMemory) {
  RunReport r = clean_run();
  r.soak = true;
  r.picture = false;
  r.processes[0].memory = services::MemoryGrowth{1200, 9000, 51000, 51200, 51300, 12.3456, 390};
  const nlohmann::json j = nlohmann::json::parse(run_report_json(r));
  EXPECT_EQ(j["processes"][0]["memory"],
            nlohmann::json::parse(R"({"from_step":1200,"to_step":9000,"rss_kb_filled":51000,
              "rss_kb_mid":51200,"rss_kb_end":51300,"growth_kb_per_1000_steps":12.35,
              "samples":390})"));
  EXPECT_TRUE(j["processes"][1]["memory"].is_null());
  EXPECT_EQ(run_report_text(r),
            "subt-12x12 over fastdds (domain 7, seed 3, 2 replicas): success after 27 steps, 4 "
            "interventions, 0 constraint violations, 0 belief-safety violations\n"
            "  world: exit 0\n"
            "  belief-0: exit 0\n"
            "steps executed 27, kills 0 (survived 0), commands executed without a check 0\n"
            "memory (RSS, kB) over each process's longest incarnation, from 1200 steps into it "
            "(the DDS histories filled) to its end: process | peak | steps judged | RSS at their "
            "start | 50% | end | growth in kB per 1000 steps (fit over the second half)\n"
            "  world | 2000 | 1200–9000 | 51000 | 51200 | 51300 | +12.3\n"
            "  belief-0 | 3000 | no incarnation long enough to judge\n"
            "logs, decisions.jsonl in /tmp/run\n");
}

// ---- kills survived

std::vector<FaultSpec> plan(const std::vector<std::string>& texts) {
  std::vector<FaultSpec> p;
  for (const std::string& t : texts) p.push_back(parse_fault(t));
  return p;
}

TEST(CountKills, AKillIsSurvivedWhenTheMissionDecidesStepsAfterTheRestart) {
  const auto p = plan({"kill:belief-0@step=5", "restart:belief-0@after=500"});
  const std::vector<FiredFault> fired{{p[0].text, 5, 100, ""}, {p[1].text, 6, 600, ""}};
  EXPECT_EQ(count_kills(p, fired, 20, "success").survived, 1u);
  EXPECT_EQ(count_kills(p, fired, 6, "success").survived,
            0u);  // nothing decided after it came back
  EXPECT_EQ(count_kills(p, fired, std::nullopt, "success").survived, 0u);
  EXPECT_EQ(count_kills(p, fired, 6, "success").kills, 1u);
}

TEST(CountKills, WithoutARestartTheMissionMustGoOnToItsEnd) {
  const auto p = plan({"kill:agent-uav@step=5", "restart:agent-uav@after=500"});
  const std::vector<FiredFault> only_kill{{p[0].text, 5, 100, ""}};
  EXPECT_EQ(count_kills(p, only_kill, 20, "success").survived, 1u);
  EXPECT_EQ(count_kills(p, only_kill, 20, "none").survived, 0u);
  const std::vector<FiredFault> not_carried_out{
      {p[0].text, 5, 100, "agent-uav had already exited"}};
  EXPECT_EQ(count_kills(p, not_carried_out, 20, "success").kills, 0u);
}

// ---- the decision log read back

TEST(ReadDecisionLog, TheEndLineAndEveryCommand) {
  const fs::path log = fs::temp_directory_path() /
                       ("beliefguard-run-report-" + std::to_string(::getpid()) + ".jsonl");
  std::ofstream(log)
      << "{\"step\":0,\"command\":3,\"proposed\":3}\n"
         "\n"
         "{\"step\":1,\"command\":1,\"proposed\":null,\"fallback\":true}\n"
         "{\"event\":\"end\",\"outcome\":\"success\",\"steps\":2,\"interventions\":1,"
         "\"constraint_violations\":0,\"belief_safety_violations\":2}\n";
  const DecisionLogRead r = read_decision_log(log);
  EXPECT_EQ(r.end.outcome, "success");
  EXPECT_EQ(r.end.steps, 2u);
  EXPECT_EQ(r.end.interventions, 1u);
  EXPECT_EQ(r.end.belief_safety_violations, 2u);
  ASSERT_EQ(r.logged.size(), 2u);
  EXPECT_EQ(r.logged[0].commanded, 3u);
  EXPECT_EQ(r.logged[0].proposed, 3u);
  EXPECT_EQ(r.logged[1].commanded, 1u);
  EXPECT_FALSE(r.logged[1].proposed);
  fs::remove(log);
  EXPECT_EQ(read_decision_log(log).end.outcome, "none");  // no file: no mission
}

}  // namespace
}  // namespace beliefguard::cli
