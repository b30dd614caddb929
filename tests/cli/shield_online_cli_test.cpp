// `shield --online` driven through pipes as a live loop drives it: each decision is read before
// what was executed at its step is written, and every decision equals `shield --trace`'s on the
// same steps. Bad lines end the shield or, with --on-error skip, are reported and read again.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "piped_cli.hpp"
#include "test_paths.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

using beliefguard::testing::CliRun;
using beliefguard::testing::PipedCli;
using beliefguard::testing::run_cli;

// Long enough for a sanitizer build on a loaded machine; a decision that never comes fails.
constexpr auto kAnswerWithin = 30s;

std::string fixture(const std::string& name) {
  return (beliefguard::testing::project_data_dir() / "cli" / name).string();
}
std::string shipped(const std::string& name) {
  return (beliefguard::testing::project_data_dir().parent_path().parent_path() / "deploy" /
          "models" / name)
      .string();
}

struct Step {
  std::string executed, observed;
  std::optional<std::string> nominal;  // filter only
};

std::string trace_of(const std::vector<Step>& steps) {
  std::string text;
  for (const Step& s : steps)
    text += s.executed + " " + s.observed + (s.nominal ? " " + *s.nominal : "") + "\n";
  return text;
}

// `shield --trace`'s decisions over `steps`, with `args` (model, spec, overrides).
std::vector<json> trace_decisions(const std::string& args, const std::vector<Step>& steps) {
  const CliRun r = run_cli("shield " + args, trace_of(steps));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.lines();
}

json next_json(PipedCli& shield) {
  const std::optional<std::string> line = shield.read_line(kAnswerWithin);
  if (!line) {
    ADD_FAILURE() << "no line within the wait; stderr: " << shield.err();
    return json();
  }
  return json::parse(*line);
}

// Drives `shield --online` step by step: (the nominal,) read the decision, then the update. The
// decisions, one more than the steps: the one for the step after the last update.
std::vector<json> online_decisions(const std::vector<std::string>& args,
                                   const std::vector<Step>& steps) {
  std::vector<std::string> argv{"shield", "--online"};
  argv.insert(argv.end(), args.begin(), args.end());
  PipedCli shield(argv);
  std::vector<json> decisions;
  for (std::size_t t = 0; t <= steps.size(); ++t) {
    const bool last = t == steps.size();
    const std::optional<std::string> nominal = last ? steps.back().nominal : steps[t].nominal;
    if (nominal) {
      EXPECT_TRUE(shield.send(*nominal));
    }
    decisions.push_back(next_json(shield));
    if (!last) {
      EXPECT_TRUE(shield.send(steps[t].executed + " " + steps[t].observed));
    }
  }
  EXPECT_EQ(shield.wait(), 0) << shield.err();
  return decisions;
}

std::string joined(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += " '" + a + "'";
  return s;
}

void expect_online_is_trace(const std::vector<std::string>& args, const std::vector<Step>& steps) {
  const std::vector<json> online = online_decisions(args, steps);
  const std::vector<json> trace = trace_decisions(joined(args), steps);
  ASSERT_EQ(online.size(), steps.size() + 1);
  ASSERT_EQ(trace.size(), steps.size());
  for (std::size_t t = 0; t < steps.size(); ++t) EXPECT_EQ(online[t], trace[t]) << "step " << t;
  EXPECT_EQ(online.back()["step"], steps.size());
}

TEST(ShieldOnline, GreedyOnTigerDecidesBeforeEachUpdateAsTheTraceDoes) {
  // Names and joint indices, as in traces.
  expect_online_is_trace({fixture("tiger.pomdp"), "--spec", fixture("tiger-safety.yaml")},
                         {{"listen", "hear-left", {}},
                          {"0", "1", {}},
                          {"listen", "hear-left", {}},
                          {"open-left", "hear-right", {}}});
}

TEST(ShieldOnline, FilterReadsTheNominalFirst) {
  expect_online_is_trace(
      {fixture("tiger.pomdp"), "--spec", fixture("tiger-safety.yaml"), "--algorithm", "filter"},
      {{"open-left", "hear-left", "open-left"},
       {"listen", "hear-right", "listen"},
       {"open-right", "hear-left", "2"},
       {"listen", "hear-left", "listen"}});
}

TEST(ShieldOnline, AShippedMultiRobotMissionUnderEveryLookahead) {
  // The steps a closed loop lived (its executed actions, observations and nominals), fed back.
  const std::vector<std::string> model{shipped("two_lane.dpomdp"), "--spec",
                                       shipped("two_lane-safety.yaml")};
  const CliRun loop = run_cli("shield" + joined(model) + " --closed-loop 16 --seed 5");
  ASSERT_EQ(loop.exit_code, 0) << loop.err;
  std::vector<Step> steps;
  for (const json& d : loop.lines())
    if (d.contains("action"))
      steps.push_back({std::to_string(d["action"].get<int>()),
                       std::to_string(d["observation"].get<int>()),
                       std::to_string(d["nominal"].get<int>())});
  ASSERT_EQ(steps.size(), 16u);
  for (const std::string lookahead : {"predicted", "worst_case", "paper"}) {
    SCOPED_TRACE(lookahead);
    std::vector<std::string> args = model;
    args.insert(args.end(), {"--lookahead", lookahead});
    expect_online_is_trace(args, steps);
  }
}

TEST(ShieldOnline, ABadLineStopsTheShieldByDefault) {
  PipedCli shield(
      {"shield", "--online", fixture("tiger.pomdp"), "--spec", fixture("tiger-safety.yaml")});
  EXPECT_EQ(next_json(shield)["step"], 0);
  EXPECT_TRUE(shield.send("listen"));
  const json error = next_json(shield);
  EXPECT_EQ(error["error"]["line"], 1);
  EXPECT_EQ(error["error"]["message"],
            "<stdin>:1: error: expected 'EXECUTED OBSERVATION', found 1 fields");
  EXPECT_EQ(shield.wait(), 2);
  EXPECT_NE(shield.err().find("<stdin>:1: error: expected 'EXECUTED OBSERVATION'"),
            std::string::npos)
      << shield.err();

  PipedCli filter({"shield", "--online", fixture("tiger.pomdp"), "--spec",
                   fixture("tiger-safety.yaml"), "--algorithm", "filter"});
  EXPECT_TRUE(filter.send("# the nominal comes first"));
  EXPECT_TRUE(filter.send("jump"));
  const json unknown = next_json(filter);
  EXPECT_EQ(unknown["error"]["line"], 2);
  EXPECT_NE(unknown["error"]["message"].get<std::string>().find("<stdin>:2: error: "),
            std::string::npos);
  EXPECT_EQ(filter.wait(), 2);
}

TEST(ShieldOnline, AnImpossibleObservationStopsWithThreeOrIsSkipped) {
  const std::vector<std::string> det{fixture("det.pomdp"), "--spec", fixture("det-safety.yaml")};
  std::vector<std::string> argv{"shield", "--online"};
  argv.insert(argv.end(), det.begin(), det.end());
  {
    PipedCli shield(argv);
    (void)next_json(shield);
    EXPECT_TRUE(shield.send("look see-blue"));  // the lamp is red
    EXPECT_NE(next_json(shield)["error"]["message"].get<std::string>().find(
                  "<stdin>:1: error: impossible observation"),
              std::string::npos);
    EXPECT_EQ(shield.wait(), 3);
  }
  // Skipped: reported, the belief as it was, and the lines after it lived as in the trace.
  argv.insert(argv.end(), {"--on-error", "skip"});
  PipedCli shield(argv);
  std::vector<json> decisions{next_json(shield)};
  EXPECT_TRUE(shield.send("look see-red"));
  decisions.push_back(next_json(shield));
  EXPECT_TRUE(shield.send("look see-blue"));
  const json impossible = next_json(shield);
  EXPECT_EQ(impossible["error"]["line"], 2);
  EXPECT_TRUE(shield.send("look"));
  EXPECT_EQ(next_json(shield)["error"]["line"], 3);
  EXPECT_TRUE(shield.send("look see-red"));
  decisions.push_back(next_json(shield));
  EXPECT_EQ(shield.wait(), 0);
  EXPECT_NE(shield.err().find("<stdin>:2: error: impossible observation"), std::string::npos);
  EXPECT_NE(shield.err().find("(skipped)"), std::string::npos);
  const std::vector<json> trace = trace_decisions(
      joined(det), {{"look", "see-red", {}}, {"look", "see-red", {}}, {"look", "see-red", {}}});
  ASSERT_EQ(trace.size(), 3u);
  EXPECT_EQ(decisions, trace);
}

TEST(ShieldOnline, TheEndOfInputEndsTheShieldCleanly) {
  PipedCli shield({"shield", "--online", fixture("tiger.pomdp"), "--spec",
                   fixture("tiger-safety.yaml"), "--format", "table"});
  EXPECT_NE(shield.read_line(kAnswerWithin).value_or("").find("step"), std::string::npos);
  EXPECT_NE(shield.read_line(kAnswerWithin).value_or("").find("listen"), std::string::npos);
  EXPECT_EQ(shield.wait(), 0) << shield.err();
}

TEST(ShieldOnline, OptionsThatDoNotGoWithIt) {
  const std::string base =
      "shield '" + fixture("tiger.pomdp") + "' --spec '" + fixture("tiger-safety.yaml") + "'";
  for (const std::string bad : {" --online --closed-loop 3", " --online --trace /dev/null",
                                " --on-error skip", " --online --on-error later"}) {
    const CliRun r = run_cli(base + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.err;
  }
}

}  // namespace
