// `beliefguard simulate` as other tools drive it: the real binary on the shipped scenarios, the
// JSON-lines contract (one line per step, the exact final line), the picture and the error exits.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using beliefguard::testing::CliRun;
using beliefguard::testing::scratch_dir;
using beliefguard::testing::slurp;

CliRun simulate(const std::string& args) {
  return beliefguard::testing::run_cli("simulate " + args);
}

std::string scenario(const std::string& name) {
  return "'" +
         (fs::path(BELIEFGUARD_TEST_DATA_DIR).parent_path().parent_path() / "deploy" / "scenarios" /
          name)
             .string() +
         "'";
}

const std::regex kFinalLine(
    R"re(\{"outcome":"(success|failure|timeout)","steps":\d+,"interventions":\d+,"constraint_violations":\d+,)re"
    R"re("belief_safety_violations":\d+,"infeasible_steps":\d+\})re");

TEST(SimulateCli, JsonLinesContract) {
  const CliRun r =
      simulate("--scenario " + scenario("subt-12x12.yaml") + " --seed 3 --policy filter --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::vector<std::string> lines = r.text_lines();
  ASSERT_GE(lines.size(), 2u);
  EXPECT_TRUE(std::regex_match(lines.back(), kFinalLine)) << lines.back();
  const json final_line = json::parse(lines.back());
  ASSERT_EQ(final_line["steps"].get<std::size_t>(), lines.size() - 1);
  std::size_t interventions = 0, violations = 0, infeasible = 0;
  for (std::size_t t = 0; t + 1 < lines.size(); ++t) {
    const json step = json::parse(lines[t]);
    EXPECT_EQ(step["step"].get<std::size_t>(), t);
    for (const char* robot : {"uav", "flipper", "segway"}) {
      ASSERT_TRUE(step["positions"].contains(robot)) << lines[t];
      const json& xy = step["positions"][robot];
      ASSERT_EQ(xy.size(), 2u);
      EXPECT_GE(xy[0].get<int>(), 1);
      EXPECT_LE(xy[0].get<int>(), 10);  // interior of the 12×12 map
    }
    EXPECT_TRUE(step["proposed"].is_string());
    const std::string taken = step["taken"].get<std::string>();
    EXPECT_EQ(std::count(taken.begin(), taken.end(), ','), 2);
    EXPECT_TRUE(step["h"]["segway"].is_number());
    EXPECT_EQ(step["intervened"].get<bool>(), step["proposed"] != step["taken"]);
    interventions += step["intervened"].get<bool>();
    violations += step["constraint_violation"].get<bool>();
    infeasible += !step["feasible"].get<bool>();
  }
  EXPECT_EQ(final_line["interventions"].get<std::size_t>(), interventions);
  EXPECT_EQ(final_line["constraint_violations"].get<std::size_t>(), violations);
  EXPECT_EQ(final_line["constraint_violations"].get<std::size_t>(), 0u);
  EXPECT_EQ(final_line["infeasible_steps"].get<std::size_t>(), infeasible);
}

TEST(SimulateCli, SameSeedSameOutputAndTheNominalNeverIntervenes) {
  const std::string args =
      "--scenario " + scenario("subt-12x12.yaml") + " --seed 11 --json --policy ";
  const CliRun a = simulate(args + "nominal"), b = simulate(args + "nominal");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  const json final_line = json::parse(a.text_lines().back());
  EXPECT_EQ(final_line["interventions"].get<int>(), 0);
  const CliRun s = simulate(args + "synthesize --step-limit 15");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_LE(json::parse(s.text_lines().back())["steps"].get<int>(), 15);
}

TEST(SimulateCli, TwoSegwaysReportBothBarriers) {
  const CliRun r = simulate("--scenario " + scenario("subt-two-segways.yaml") +
                            " --seed 2 --json --step-limit 5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json first = json::parse(r.text_lines().front());
  EXPECT_TRUE(first["h"]["segway_a"].is_number());
  EXPECT_TRUE(first["h"]["segway_b"].is_number());
}

TEST(SimulateCli, SummaryAndPicture) {
  const fs::path svg = scratch_dir() / "mission.svg";
  const CliRun r = simulate("--scenario " + scenario("subt-12x12.yaml") +
                            " --seed 4 --policy filter --lookahead worst_case "
                            "--step-limit 20 --svg '" +
                            svg.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("policy filter, seed 4, lookahead worst_case"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("outcome:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("constraint violations:    0"), std::string::npos) << r.out;
  const std::string picture = slurp(svg);
  EXPECT_EQ(picture.rfind("<?xml", 0), 0u);
  EXPECT_NE(picture.find("</svg>"), std::string::npos);
}

TEST(SimulateCli, BadInputExitsTwoWithALocatedMessage) {
  CliRun r = simulate("--scenario /nonexistent/s.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--scenario: /nonexistent/s.yaml does not exist"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.out, "");

  const fs::path bad = scratch_dir() / "bad.yaml";
  std::string text = slurp(fs::path(BELIEFGUARD_TEST_DATA_DIR).parent_path().parent_path() /
                           "deploy" / "scenarios" / "subt-12x12.yaml");
  const std::string from = "move_success: 0.9";
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "move_success: 2");
  int line = 1 + static_cast<int>(std::count(text.begin(),
                                             text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  std::ofstream(bad) << text;
  r = simulate("--scenario '" + bad.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad.string() + ":" + std::to_string(line) +
                       ":17: error: motion.move_success: must be a probability"),
            std::string::npos)
      << r.err;

  r = simulate("--scenario " + scenario("subt-12x12.yaml") + " --policy greedy");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--policy"), std::string::npos) << r.err;
  r = simulate("--scenario " + scenario("subt-12x12.yaml") + " --lookahead optimistic");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--lookahead: error: unknown lookahead 'optimistic'"), std::string::npos)
      << r.err;
  r = simulate("--seed 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--scenario"), std::string::npos) << r.err;
  r = simulate("--scenario " + scenario("subt-12x12.yaml") + " --seed minus-one");
  EXPECT_EQ(r.exit_code, 2);
  r = simulate("--scenario " + scenario("subt-12x12.yaml") +
               " --svg /nonexistent/dir/x.svg --step-limit 2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--svg: /nonexistent/dir/x.svg cannot be created: /nonexistent/dir is not "
                       "an existing folder"),
            std::string::npos)
      << r.err;
}

TEST(SimulateCli, FactoredSearchAndEnumerationPrintTheSameMission) {
  // Issue 13's equality, as tools see it: byte for byte the same --json, every lookahead.
  struct Case {
    const char* scenario;
    const char* limit;
  };
  for (const Case c : {Case{"subt-12x12.yaml", ""}, Case{"subt-two-segways.yaml", ""},
                       Case{"subt-team-6.yaml", " --step-limit 20"}})
    for (const char* lookahead : {"predicted", "worst_case", "paper"})
      for (const char* policy : {"filter", "synthesize"}) {
        SCOPED_TRACE(std::string(c.scenario) + " " + lookahead + " " + policy);
        const std::string args = "--scenario " + scenario(c.scenario) + c.limit +
                                 " --seed 2 --json --lookahead " + lookahead + " --policy " +
                                 policy;
        const CliRun factored = simulate(args + " --search factored");
        const CliRun enumerated = simulate(args + " --search enumerate");
        ASSERT_EQ(factored.exit_code, 0) << factored.err;
        ASSERT_EQ(enumerated.exit_code, 0) << enumerated.err;
        EXPECT_GT(factored.text_lines().size(), 5u);
        EXPECT_EQ(factored.out, enumerated.out);
      }
}

TEST(SimulateCli, EnumerationOfATeamOfTenIsRefused) {
  const CliRun r = simulate("--scenario " + scenario("subt-team-10.yaml") + " --search enumerate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("9765625"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("use search factored"), std::string::npos) << r.err;
}

}  // namespace
