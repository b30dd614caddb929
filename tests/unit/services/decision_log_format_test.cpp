// The decision log's one codec: every record kind written and read back equal, every malformed
// line named by FILE:LINE and its field, unknown event kinds refused.
#include "decision_log_format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace beliefguard::services {
namespace {

LogDecision checked_decision() {
  LogDecision d;
  d.step = 7;
  d.proposed = 4;
  d.source = "nominal-planner";
  d.command = 2;
  d.moves = {"north", "stay"};
  d.filtered = true;
  d.feasible = true;
  d.proposal_admissible = false;
  d.constraint_violation = false;
  d.h = {0.1, 1.0 / 3.0, -2.5e-17};
  d.h_min = -2.5e-17;
  d.margin = 0.30000000000000004;
  d.reason = "nominal rejected: \"quoted\"\n";
  d.belief_replica = 1;
  d.belief_digest = 0x00ff00ff00ff00ffULL;
  d.digests = {{0, 0x00ff00ff00ff00ffULL}, {1, 0x00ff00ff00ff00ffULL}};
  d.belief_safety_violations = 3;
  d.judged_through = 6;
  return d;
}

LogDecision fallback_decision() {
  LogDecision d;
  d.step = 8;
  d.command = 0;
  d.moves = {"stay", "stay"};
  d.fallback = true;
  d.filtered = true;
  d.reason = "late: the belief of step 8 did not arrive within 5000 ms";
  d.cause = FallbackCause::kLate;
  d.belief_safety_violations = 3;
  return d;
}

std::vector<DecisionLogRecord> every_kind() {
  LogStart start;
  start.scenario = "deploy/scenarios/subt-12x12.yaml";
  start.mission = "00000000000000aa";
  start.model = "grid";
  start.seed = 18446744073709551615ULL;
  start.algorithm = "filter";
  start.lookahead = "predicted";
  start.fallback = 0;
  start.step_timeout_ms = 5000;
  start.robots = {"uav", "segway"};
  LogEnd end{"success", 12, 12, 3, 0, 1, 2, 0, 1, 1};
  return {start,
          checked_decision(),
          fallback_decision(),
          LogResume{9, 9, 1},
          LogAgentLost{"uav", 9, 1200, 1100, -1, 5},
          LogAgentBack{"uav", 10, "its heartbeat, a new incarnation", "0000000000000abc"},
          LogAgentClash{"segway", 11, {"01", "02"}},
          LogArbiterClash{11, {"03", "04"}, "05"},
          end};
}

std::string error_of(const std::string& line) {
  try {
    (void)parse_decision_log_line(line, "decisions.jsonl:4");
  } catch (const DecisionLogError& e) {
    return e.what();
  }
  return "(parsed)";
}

TEST(DecisionLogFormat, EveryRecordKindRoundTrips) {
  std::ostringstream out;
  DecisionLogWriter writer(&out);
  for (const DecisionLogRecord& r : every_kind()) ASSERT_TRUE(writer.write(r));
  std::istringstream in(out.str());
  const std::vector<DecisionLogEntry> back = read_decision_log(in, "decisions.jsonl");
  const std::vector<DecisionLogRecord> expected = every_kind();
  ASSERT_EQ(back.size(), expected.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].line, i + 1);
    EXPECT_TRUE(back[i].record == expected[i])
        << "line " << i + 1 << ": " << to_json_line(expected[i]);
  }
}

TEST(DecisionLogFormat, TheBytesAreTheOnesTheArbiterAlwaysWrote) {
  // Field order, 17 significant digits, null for what is not there: as the hand-built lines were.
  EXPECT_EQ(
      to_json_line(fallback_decision()),
      R"({"step":8,"proposed":null,"source":null,"command":0,"moves":["stay","stay"],)"
      R"("fallback":true,"filtered":true,"feasible":null,)"
      R"("reason":"late: the belief of step 8 did not arrive within 5000 ms","cause":"late",)"
      R"("belief_digest":null,"digests":{},"belief_safety_violations":3,"judged_through":null})");
  LogDecision d = checked_decision();
  d.h = {0.1};
  d.margin.reset();
  const std::string line = to_json_line(d);
  EXPECT_NE(
      line.find(R"("h":[0.10000000000000001],"h_min":-2.4999999999999999e-17,"margin":null,)"),
      std::string::npos)
      << line;
  EXPECT_NE(line.find(R"("digests":{"0":"00ff00ff00ff00ff","1":"00ff00ff00ff00ff"})"),
            std::string::npos)
      << line;
  d.h = {std::nan("")};
  d.h_min = std::nan("");
  const std::string non_finite = to_json_line(d);
  EXPECT_NE(non_finite.find(R"("h":[null],"h_min":null,)"), std::string::npos) << non_finite;
}

TEST(DecisionLogFormat, HValuesRoundTripBitForBit) {
  LogDecision d = checked_decision();
  d.h = {0.1 + 0.2, 1e-300, -std::nextafter(0.0, 1.0), 123456789.123456789};
  d.h_min = d.h[2];
  const auto back = std::get<LogDecision>(parse_decision_log_line(to_json_line(d), "x:1"));
  ASSERT_EQ(back.h.size(), d.h.size());
  for (std::size_t i = 0; i < d.h.size(); ++i) EXPECT_EQ(back.h[i], d.h[i]);  // exact, not near
  EXPECT_EQ(*back.h_min, *d.h_min);
}

TEST(DecisionLogFormat, AMalformedLineOfEachKindNamesTheLineAndTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"event":"start","scenario":"s","mission":"aa","seed":-1,"algorithm":"f","lookahead":"p"})",
       R"(decisions.jsonl:4: error: "seed" is -1, expected an unsigned integer in the start line)"},
      {R"({"event":"start","scenario":"s","seed":1,"algorithm":"f","lookahead":"p"})",
       R"(decisions.jsonl:4: error: no "mission" in the start line)"},
      {R"({"step":"3","command":1})",
       R"(decisions.jsonl:4: error: "step" is "3", expected an unsigned integer in a decision line)"},
      {R"({"step":3,"command":1,"fallback":"yes"})",
       R"(decisions.jsonl:4: error: "fallback" is "yes", expected true or false in a decision line)"},
      {R"({"step":3,"command":1,"belief_digest":"xyz"})",
       R"(decisions.jsonl:4: error: "belief_digest" is "xyz", expected 16 hex digits in a decision line)"},
      {R"({"step":3,"command":1,"fallback":true,"cause":"tired"})",
       "decisions.jsonl:4: error: \"cause\" is \"tired\", expected one of late, lost, "
       "inconsistent, "
       "belief_mismatch, agent_clash, arbiter_clash in a decision line"},
      {R"({"step":3,"command":1,"h":[0.1,"x"]})",
       R"(decisions.jsonl:4: error: "h" is [0.1,"x"], expected an array of numbers in a decision line)"},
      {R"({"step":4294967296,"command":1})",
       "decisions.jsonl:4: error: \"step\" is 4294967296, expected an unsigned integer up to "
       "4294967295 in a decision line"},
      {R"({"event":"resume","next_step":2,"decisions":2})",
       R"(decisions.jsonl:4: error: no "resumes" in the resume line)"},
      {R"({"event":"agent_lost","agent":7,"step":1})",
       R"(decisions.jsonl:4: error: "agent" is 7, expected a string in the agent_lost line)"},
      {R"({"event":"agent_back","agent":"uav"})",
       R"(decisions.jsonl:4: error: no "step" in the agent_back line)"},
      {R"({"event":"agent_clash","agent":"uav","step":1,"incarnations":"a"})",
       R"(decisions.jsonl:4: error: "incarnations" is "a", expected an array of strings in the agent_clash line)"},
      {R"({"event":"arbiter_clash","step":true})",
       R"(decisions.jsonl:4: error: "step" is true, expected an unsigned integer in the arbiter_clash line)"},
      {R"({"event":"end","outcome":"success","steps":1.5})",
       R"(decisions.jsonl:4: error: "steps" is 1.5, expected an unsigned integer in the end line)"},
      {R"({"event":3})", R"(decisions.jsonl:4: error: "event" is 3, expected a string)"},
      {R"([1,2])", "decisions.jsonl:4: error: not a JSON object"},
  };
  for (const auto& [line, expected] : cases) EXPECT_EQ(error_of(line), expected) << line;
  EXPECT_EQ(error_of("{not json").rfind("decisions.jsonl:4: error: not a JSON line (", 0), 0u)
      << error_of("{not json");
}

TEST(DecisionLogFormat, AnUnknownEventKindIsAnError) {
  // Every kind is written by this codec: an unknown one is a log this project did not write.
  EXPECT_EQ(error_of(R"({"event":"agent_dreamt","agent":"uav","step":1})"),
            "decisions.jsonl:4: error: \"event\" is \"agent_dreamt\", expected start, resume, "
            "agent_lost, agent_back, agent_clash, arbiter_clash or end");
}

TEST(DecisionLogFormat, TheReaderNamesTheLineOfTheFirstBadOne) {
  std::istringstream in(to_json_line(every_kind()[0]) + "\n\n" + R"({"step":0,"command":-2})" +
                        "\n");
  try {
    (void)read_decision_log(in, "run/decisions.jsonl");
    FAIL() << "a bad line was read";
  } catch (const DecisionLogError& e) {
    EXPECT_EQ(e.place(), "run/decisions.jsonl:3");
    EXPECT_EQ(e.detail(), "\"command\" is -2, expected an unsigned integer in a decision line");
  }
  EXPECT_THROW((void)read_decision_log(std::filesystem::path("/no/such/decisions.jsonl")),
               DecisionLogError);
}

TEST(DecisionLogFormat, TheCauseHasItsTextAndSaysWhetherItLatches) {
  for (const FallbackCause c :
       {FallbackCause::kLate, FallbackCause::kLost, FallbackCause::kInconsistent,
        FallbackCause::kBeliefMismatch, FallbackCause::kAgentClash, FallbackCause::kArbiterClash})
    EXPECT_EQ(fallback_cause_from_string(to_string(c)), c);
  EXPECT_FALSE(fallback_cause_from_string("inconsistent: replicas disagree"));
  // Which causes latch is the fallback policy's rule: FallbackPolicy.WhichCausesFailClosed.
}

// ---- bounds and quoting (issue 11 item 5; the fuzz_decision_log target)

std::string log_error(std::istream& in) {
  try {
    (void)read_decision_log(in, "decisions.jsonl");
  } catch (const DecisionLogError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a DecisionLogError";
  return {};
}

// Found by fuzz_decision_log: -0.0 was written "-0", which reads back as the integer 0.
TEST(DecisionLogFormat, NegativeZeroKeepsItsSign) {
  std::ifstream in(std::string(BELIEFGUARD_TEST_DATA_DIR) + "/fuzz/log-negative-zero.jsonl");
  const std::vector<DecisionLogEntry> read = read_decision_log(in, "log-negative-zero.jsonl");
  ASSERT_EQ(read.size(), 1u);
  const auto& d = std::get<LogDecision>(read[0].record);
  ASSERT_EQ(d.h.size(), 2u);
  EXPECT_TRUE(d.h[0] == 0.0 && std::signbit(d.h[0]));  // an underflow to -0
  EXPECT_TRUE(d.h[1] == 0.0 && std::signbit(d.h[1]));
  const std::string line = to_json_line(d);
  EXPECT_NE(line.find(R"("h":[-0.0,-0.0])"), std::string::npos) << line;
  const auto back = std::get<LogDecision>(parse_decision_log_line(line, "x:1"));
  EXPECT_TRUE(std::signbit(back.h[0]) && std::signbit(back.h[1])) << line;
}

TEST(DecisionLogBounds, DevZeroIsRefusedAtItsFirstByte) {
  std::ifstream zero("/dev/zero", std::ios::binary);
  EXPECT_EQ(log_error(zero), "decisions.jsonl:1: error: NUL byte: a decision log is text");
}

TEST(DecisionLogBounds, ALineLongerThanTheBoundIsRefused) {
  std::istringstream in(R"({"step":1,"command":0})"
                        "\n" +
                        std::string(kMaxLogLineBytes + 1, ' '));
  EXPECT_EQ(log_error(in), "decisions.jsonl:2: error: line longer than 1048576 bytes");
}

TEST(DecisionLogBounds, HugeValuesAreCutInMessages) {
  const std::string big(5 << 20, 'v');
  EXPECT_EQ(error_of(R"({"step":")" + big + R"(","command":1})"),
            "decisions.jsonl:4: error: \"step\" is \"" + std::string(59, 'v') +
                "..., expected an unsigned integer in a decision line");
  EXPECT_LT(error_of(R"({"event":")" + big + R"("})").size(), 300u);
  EXPECT_LT(error_of("[" + big).size(), 300u);
}

}  // namespace
}  // namespace beliefguard::services
