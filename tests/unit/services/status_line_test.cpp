// The status topic's typed lines: every event written and read back, the text a person reads with
// `ros2 topic echo`, and malformed lines refused with the token or field that is wrong.
#include "beliefguard/transport/status_line.hpp"

#include <gtest/gtest.h>

#include "status.hpp"

namespace beliefguard::services {
namespace {

constexpr std::uint64_t kMission = 0x00c0ffee12345678ULL;

std::optional<transport::StatusLine> read(const std::string& text, std::string* why = nullptr) {
  return transport::read_status(transport::StatusMsg{text}, why);
}

TEST(StatusLine, EveryEventReadsBackAsWritten) {
  const std::vector<transport::StatusLine> lines{
      {"belief-0", kMission, transport::BeliefDigest{0, 3, 0xfedcba9876543210ULL}},
      {"belief-1", kMission, transport::ReplicaBehind{1, 17}},
      {"belief-2", std::nullopt, transport::ReplicaCaughtUp{2, 0, 40, 41, 1}},
      {"belief-0", kMission,
       transport::ReplicaFailed{9, transport::ReplicaFailure::kImpossibleObservation}},
      {"arbiter", kMission, transport::ArbiterDone{1500, 12}},
  };
  for (const transport::StatusLine& line : lines) {
    const transport::StatusMsg text = transport::write_status(line);
    std::string why;
    const auto back = transport::read_status(text, &why);
    ASSERT_TRUE(back) << text.data << ": " << why;
    EXPECT_EQ(*back, line) << text.data;
  }
}

TEST(StatusLine, TheTextIsKeyValuePairsWithTheProcessFirst) {
  EXPECT_EQ(
      transport::write_status({"belief-0", kMission, transport::BeliefDigest{0, 3, 0xab}}).data,
      "process=belief-0 digest=00000000000000ab event=belief mission=00c0ffee12345678 "
      "replica=0 step=3");
  EXPECT_EQ(transport::write_status({"arbiter", std::nullopt, transport::ArbiterDone{2, 1}}).data,
            "process=arbiter decisions=2 event=done interventions=1");
  EXPECT_EQ(transport::write_status({"belief-1", kMission, transport::ReplicaFailed{4}}).data,
            "process=belief-1 event=error mission=00c0ffee12345678 reason=impossible-observation "
            "step=4");
}

TEST(StatusLine, MalformedLinesNameWhatIsWrong) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"this is not key=value text", "token 'this' is not key=value"},
      {"event=belief replica=0 step=1 digest=00000000000000aa", "field 'process' is missing"},
      {"process= event=done decisions=1 interventions=0", "field 'process' is empty"},
      {"process=x event=belief replica=0 step=1", "field 'digest' is missing"},
      {"process=x event=belief replica=0 step=one digest=00000000000000aa",
       "field 'step' is not a number: 'one'"},
      {"process=x event=belief replica=0 step=4294967296 digest=00000000000000aa",
       "field 'step' is not a number: '4294967296'"},
      {"process=x event=belief replica=0 step=1 digest=aa", "field 'digest' is not 16 hex digits"},
      {"process=x event=belief replica=0 step=1 digest=00000000000000zz",
       "field 'digest' is not a hex digest"},
      {"process=x event=dance", "unknown event 'dance'"},
      {"process=x event=error step=1 reason=boredom", "unknown reason 'boredom'"},
      {"process=x event=done decisions=1 interventions=0 extra=1",
       "field 'extra' is not one of this event's"},
      {"process=x process=y event=done decisions=1 interventions=0",
       "field 'process' appears twice"},
      {"process=x mission=12 event=done decisions=1 interventions=0",
       "field 'mission' is not 16 hex digits"},
  };
  for (const auto& [text, expected] : cases) {
    std::string why;
    EXPECT_FALSE(read(text, &why)) << text;
    EXPECT_NE(why.find(expected), std::string::npos) << text << " → " << why;
    EXPECT_NE(why.find(text), std::string::npos) << "the error quotes the line: " << why;
  }
}

TEST(MissionGate, AdmitsLinesOfItsMissionAndUnstampedOnes) {
  MissionGate gate("arbiter", kMission);
  EXPECT_TRUE(gate.admit(transport::StatusLine{"belief-0", kMission, transport::ReplicaBehind{}}));
  EXPECT_TRUE(
      gate.admit(transport::StatusLine{"watch-tool", std::nullopt, transport::ReplicaBehind{}}));
  EXPECT_FALSE(
      gate.admit(transport::StatusLine{"belief-0", kMission + 1, transport::ReplicaBehind{}}));
}

// A status sample is at most 4096 bytes on the wire, but the reader does not rely on receipt: a
// long line or token is cut in the reason, and bytes that are not UTF-8 are escaped.
TEST(StatusLine, LongAndBinaryTokensAreCutInTheReason) {
  std::string why;
  EXPECT_FALSE(read("process=x event=" + std::string(100000, 'e'), &why));
  EXPECT_LT(why.size(), 300u) << why;
  EXPECT_NE(why.find("unknown event 'eeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeee...'"),
            std::string::npos)
      << why;
  EXPECT_FALSE(read("process=x event=\xff\xfe", &why));
  EXPECT_NE(why.find("unknown event '\\xff\\xfe'"), std::string::npos) << why;
}

}  // namespace
}  // namespace beliefguard::services
