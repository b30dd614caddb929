// The Cassandra `.pomdp` parser on hand-worked models: every entry form, overwrite order, start
// forms, every error it reports (with its FILE:LINE:COL), and seeded garbage that must never crash
// it.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "beliefguard/io/model_loader.hpp"
#include "test_paths.hpp"

namespace beliefguard {
namespace {

constexpr const char* kFile = "m.pomdp";

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return std::move(buffer).str();
}

LoadedModel parse(const std::string& text) { return parse_pomdp(text, kFile); }

/// The error message parsing `text` throws (the test fails when it loads).
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostic().severity, Severity::kError);
    return e.what();
  }
  ADD_FAILURE() << "loaded, but should have been rejected:\n" << text;
  return {};
}

Eigen::MatrixXd dense(const TransitionMatrix& m) { return Eigen::MatrixXd(m); }
Eigen::MatrixXd dense(const ObservationMatrix& m) { return Eigen::MatrixXd(m); }

Eigen::MatrixXd rows(std::initializer_list<std::initializer_list<double>> values) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(values.size()),
                    static_cast<Eigen::Index>(values.begin()->size()));
  Eigen::Index r = 0;
  for (const auto& row : values) {
    Eigen::Index c = 0;
    for (double v : row) m(r, c++) = v;
    ++r;
  }
  return m;
}

// Five lines; entries start on line 6.
const std::string kPreamble =
    "discount: 0.9\n"
    "values: reward\n"
    "states: a b\n"
    "actions: x y\n"
    "observations: u v\n";
const std::string kBody =
    "T: * identity\n"
    "O: * uniform\n"
    "R: * : * : * : * 1\n";

// ---- hand-worked models ----

TEST(PomdpParser, AllFormsFixture) {
  const LoadedModel loaded =
      parse_pomdp(read_text(testing::project_data_dir() / "pomdp/all_forms.pomdp"), kFile);
  EXPECT_TRUE(loaded.warnings.empty());
  const Mpomdp& m = loaded.model;
  EXPECT_DOUBLE_EQ(m.discount, 0.9);
  EXPECT_EQ(m.values, ValueSense::kCost);
  EXPECT_EQ(m.utility_sign(), -1.0);
  EXPECT_EQ(m.states, (std::vector<std::string>{"s0", "s1", "s2"}));
  ASSERT_EQ(m.agents.size(), 1u);
  EXPECT_EQ(m.agents[0].name, "0");
  EXPECT_EQ(m.agents[0].actions, (std::vector<std::string>{"go", "stay"}));
  EXPECT_EQ(m.agents[0].observations, (std::vector<std::string>{"0", "1"}));
  EXPECT_EQ(m.start, Eigen::Vector3d(0.5, 0.0, 0.5));

  EXPECT_EQ(dense(m.transitions[0]), rows({{0.5, 0.5, 0}, {0, 0.25, 0.75}, {0, 0, 1}}));
  const double third = 1.0 / 3.0;
  EXPECT_EQ(dense(m.transitions[1]), rows({{0, 1, 0}, {0, 1, 0}, {third, third, third}}));
  EXPECT_EQ(dense(m.observations[0]), rows({{0.5, 0.5}, {0.5, 0.5}, {0, 1}}));
  EXPECT_EQ(dense(m.observations[1]), rows({{0.2, 0.8}, {0.5, 0.5}, {0.5, 0.5}}));

  // R(q,a) = Σ_q' T Σ_z O R:
  //   go,s0:   .5·1 + .5·10                      = 5.5
  //   go,s1:   .25·(.5·3 + .5·4) + .75·(0·5 + 1·6) = 5.375
  //   go,s2:   1·1                               = 1
  //   stay,s0: 1·(.5·-.5 + .5·.5)                = 0  (and stay,s1 the same)
  //   stay,s2: ⅓·1 + ⅓·0 + ⅓·1                   = ⅔
  Eigen::MatrixXd r(3, 2);
  r << 5.5, 0, 5.375, 0, 1, 2.0 / 3.0;
  EXPECT_TRUE(m.reward.isApprox(r, 1e-15)) << m.reward;
}

TEST(PomdpParser, TigerWrittenWithRows) {
  const Mpomdp m =
      parse_pomdp(read_text(testing::project_data_dir() / "pomdp/tiger_rows.pomdp"), kFile).model;
  EXPECT_EQ(m.start, Eigen::Vector2d(0.5, 0.5));
  EXPECT_EQ(dense(m.transitions[0]), rows({{1, 0}, {0, 1}}));
  EXPECT_EQ(dense(m.transitions[1]), rows({{0.5, 0.5}, {0.5, 0.5}}));
  EXPECT_EQ(dense(m.transitions[2]), rows({{0.5, 0.5}, {0.5, 0.5}}));
  EXPECT_EQ(dense(m.observations[0]), rows({{0.85, 0.15}, {0.15, 0.85}}));
  EXPECT_EQ(dense(m.observations[2]), rows({{0.5, 0.5}, {0.5, 0.5}}));
  EXPECT_EQ(m.reward, rows({{-1, -100, 10}, {-1, 10, -100}}));
  EXPECT_EQ(m.joint_action_name(1), "open-left");
}

TEST(PomdpParser, LaterEntriesOverwriteEarlierOnesWhateverTheirWildcards) {
  const Mpomdp m = parse(kPreamble +
                         "T: x : a : a 0.9\n"
                         "T: x : a : b 0.1\n"
                         "T: x : * : * 0.5\n"  // later wildcard beats earlier specifics
                         "T: y : * : * 0.5\n"
                         "T: y : b : b 1\n"  // later specifics beat an earlier wildcard
                         "T: y : b : a 0\n"
                         "O: * : * : * 0.5\n"
                         "R: * : * : * : * 1\n"
                         "R: x : a : * : * 7\n"
                         "R: * : a : * : * 3\n"
                         "R: y : b : b : * 5\n")
                       .model;
  EXPECT_EQ(dense(m.transitions[0]), rows({{0.5, 0.5}, {0.5, 0.5}}));
  EXPECT_EQ(dense(m.transitions[1]), rows({{0.5, 0.5}, {0, 1}}));
  // R(a,x)=3 (the later `*` rule), R(b,x)=1, R(a,y)=3, R(b,y)=1·5.
  EXPECT_EQ(m.reward, rows({{3, 3}, {1, 5}}));
}

TEST(PomdpParser, RewardIsReducedWithTheRowMassAsWritten) {
  // T(a,x,·) sums to 0.999999 (within tolerance): R(a,x) = 10 · 0.999999, not 10.
  const Mpomdp m = parse(
                       "discount: 1\nvalues: reward\nstates: 2\nactions: 1\nobservations: 1\n"
                       "T: 0\n0.5 0.499999\n0 1\n"
                       "O: 0\n1\n1\n"
                       "R: 0 : * : * : * 10\n")
                       .model;
  EXPECT_DOUBLE_EQ(m.reward(0, 0), 9.99999);
  EXPECT_DOUBLE_EQ(m.reward(1, 0), 10.0);
}

TEST(PomdpParser, RowAndMatrixFormsOfObservationsAndRewards) {
  const Mpomdp m = parse(kPreamble +
                         "T: * uniform\n"
                         "O: x\n0.1 0.9\n0.3 0.7\n"
                         "O: y : a uniform\n"
                         "O: y : b 1 0\n"
                         "R: x : a\n1 2\n3 4\n"  // s' x o
                         "R: x : b : a 5 6\n"    // row over o
                         "R: y : * : * : v 8\n")
                       .model;
  EXPECT_EQ(dense(m.transitions[0]), rows({{0.5, 0.5}, {0.5, 0.5}}));
  EXPECT_EQ(dense(m.observations[0]), rows({{0.1, 0.9}, {0.3, 0.7}}));
  EXPECT_EQ(dense(m.observations[1]), rows({{0.5, 0.5}, {1, 0}}));
  // R(a,x) = .5(.1·1 + .9·2) + .5(.3·3 + .7·4) = 2.8;  R(b,x) = .5(.1·5 + .9·6) + 0 = 2.95
  // R(a,y) = .5(.5·8) + .5(0·8) = 2;  R(b,y) the same.
  EXPECT_TRUE(m.reward.isApprox(rows({{2.8, 2}, {2.95, 2}}), 1e-15)) << m.reward;
}

TEST(PomdpParser, FreeFormTokensCommentsAndNumbers) {
  const Mpomdp m = parse(
                       "# comment\n discount:0.5 values:reward#glued\n"
                       "states:\n a\n b # names on following lines\n"
                       "actions: 1 observations:\n1\n"
                       "T:0:*:a 1.\n"
                       "T:*:b:b:+0 T:0:b:a 1e0\n"
                       "O:*:*:*:1\n"
                       "R:*:*:*:*:-.5\n"
                       "R:0:b:*:* .25E1")
                       .model;
  EXPECT_DOUBLE_EQ(m.discount, 0.5);
  EXPECT_EQ(dense(m.transitions[0]), rows({{1, 0}, {1, 0}}));
  EXPECT_EQ(m.reward, rows({{-0.5}, {2.5}}));
}

TEST(PomdpParser, ByteOrderMarkAndCrLfAreBlank) {
  std::string text = "\xEF\xBB\xBF" + kPreamble + kBody;
  for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 2))
    text.insert(at, "\r");
  const Mpomdp m = parse(text).model;
  EXPECT_EQ(m.states, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(error_of("\xEF\xBB\xBF" + std::string("agents: 2")).rfind("m.pomdp:1:1: error: ", 0),
            0u);
}

TEST(PomdpParser, StartForms) {
  auto start_of = [](const std::string& start) {
    return parse("discount: 1\nvalues: reward\nstates: p q r\nactions: 1\nobservations: 1\n" +
                 start + "\nT: 0 identity\nO: 0 : * : 0 1\n")
        .model.start;
  };
  const double third = 1.0 / 3.0;
  EXPECT_EQ(start_of(""), Eigen::Vector3d(third, third, third));
  EXPECT_EQ(start_of("start: uniform"), Eigen::Vector3d(third, third, third));
  EXPECT_EQ(start_of("start:\n0.25 0 0.75"), Eigen::Vector3d(0.25, 0, 0.75));
  EXPECT_EQ(start_of("start: q"), Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(start_of("start: 2"), Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(start_of("start include: p 2"), Eigen::Vector3d(0.5, 0, 0.5));
  EXPECT_EQ(start_of("start include: * p"), Eigen::Vector3d(third, third, third));
  EXPECT_EQ(start_of("start exclude: q"), Eigen::Vector3d(0.5, 0, 0.5));
  EXPECT_EQ(start_of("start exclude: q r"), Eigen::Vector3d(1, 0, 0));
}

TEST(PomdpParser, StartListingSeveralStatesWarnsAndIsUniformOverThem) {
  const LoadedModel loaded = parse(
      "discount: 1\nvalues: reward\nstates: p q r\nactions: 1\nobservations: 1\n"
      "start: p r\n"
      "T: 0 identity\nO: 0 : * : 0 1\n");
  EXPECT_EQ(loaded.model.start, Eigen::Vector3d(0.5, 0, 0.5));
  ASSERT_EQ(loaded.warnings.size(), 1u);
  EXPECT_EQ(loaded.warnings[0].to_string(),
            "m.pomdp:6:1: warning: 'start:' lists 2 states (the grammar allows one); read as "
            "uniform over them");
}

TEST(PomdpParser, DialectWarningsNameTheirLines) {
  const LoadedModel loaded = parse(
      "values: rewards\nstates: 1\nactions: 1\nobservations: 1\n\nT: 0 identity\n"
      "O: 0 uniform\nR: 0 : 0 : 0 : 0 -2\n");
  ASSERT_EQ(loaded.warnings.size(), 2u);
  EXPECT_EQ(
      loaded.warnings[0].to_string(),
      "m.pomdp:1:9: warning: 'values: rewards' is not in the grammar; read as 'values: reward'");
  EXPECT_EQ(loaded.warnings[1].to_string(),
            "m.pomdp:6:1: warning: no 'discount:' in the preamble; using discount 1.0");
  EXPECT_EQ(loaded.model.values, ValueSense::kReward);
  EXPECT_EQ(loaded.model.discount, 1.0);
  EXPECT_EQ(loaded.model.reward(0, 0), -2.0);
}

TEST(PomdpParser, CountsNameThingsByIndex) {
  const Mpomdp m = parse(
                       "discount: 1\nvalues: cost\nstates: 3\nactions: 2\nobservations: 1\n"
                       "T: * identity\nO: * uniform\n")
                       .model;
  EXPECT_EQ(m.states, (std::vector<std::string>{"0", "1", "2"}));
  EXPECT_EQ(m.agents[0].actions, (std::vector<std::string>{"0", "1"}));
  EXPECT_EQ(m.reward, Eigen::MatrixXd::Zero(3, 2));  // no R entries: unspecified = 0
}

// ---- errors: each names FILE:LINE:COL and says what was expected and found ----

struct ErrorCase {
  const char* name;
  std::string text;
  const char* prefix;  // "m.pomdp:L:C: error: "
  const char* phrase;
};

// gtest would otherwise print the case as raw bytes.
void PrintTo(const ErrorCase& c, std::ostream* os) { *os << c.name; }

class PomdpParserError : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(PomdpParserError, NamesThePlaceAndTheProblem) {
  const ErrorCase& c = GetParam();
  const std::string what = error_of(c.text);
  EXPECT_EQ(what.rfind(c.prefix, 0), 0u) << what;
  EXPECT_NE(what.find(c.phrase), std::string::npos) << what;
}

const std::string kSmallModel = kPreamble + kBody;

INSTANTIATE_TEST_SUITE_P(
    Cases,
    PomdpParserError,
    ::testing::Values(
        ErrorCase{"UnknownState", kPreamble + "T: x : c : a 1\n",
                  "m.pomdp:6:8: error: ", "unknown state 'c'"},
        ErrorCase{"UnknownAction", kPreamble + "T: z : a : a 1\n",
                  "m.pomdp:6:4: error: ", "unknown action 'z'"},
        ErrorCase{"UnknownObservation", kPreamble + "O: x : a : w 1\n",
                  "m.pomdp:6:12: error: ", "unknown observation 'w'"},
        ErrorCase{"StateIndexOutOfRange", kPreamble + "T: x : 2 : a 1\n",
                  "m.pomdp:6:8: error: ", "state index 2 out of range (there are 2 states)"},
        ErrorCase{"ActionIndexOutOfRange", kPreamble + "R: 7 : a : a : u 1\n",
                  "m.pomdp:6:4: error: ", "action index 7 out of range"},
        ErrorCase{"BadIndexToken", kPreamble + "T: x : 1b : a 1\n",
                  "m.pomdp:6:8: error: ", "expected a state index, name or '*', found '1b'"},
        ErrorCase{"KeywordWhereAStateGoes", kPreamble + "T: x : T : a 1\n",
                  "m.pomdp:6:8: error: ", "expected a state name, index or '*', found 'T'"},
        ErrorCase{"ShortRow", kPreamble + "T: x : a 1\nO: * uniform\n", "m.pomdp:7:1: error: ",
                  "expected 2 numbers in the 'T: x : a' entry (a row of 2), found 'O' after 1"},
        ErrorCase{"ShortMatrix", kPreamble + "T: x\n1 0\n0\nO: * uniform\n", "m.pomdp:9:1: error: ",
                  "expected 4 numbers in the 'T: x' entry (a 2x2 matrix), found 'O' after 3"},
        ErrorCase{
            "ShortObservationRow", kPreamble + "T: * identity O: x : * 1\n", "m.pomdp:7:1: error: ",
            "expected 2 numbers in the 'O: x : *' entry (a row of 2), found end of input after 1"},
        ErrorCase{"ShortRewardMatrix", kPreamble + "R: x : a 1 2 3 R: * : * : * : * 0\n",
                  "m.pomdp:6:16: error: ",
                  "'R: x : a' entry (a 2x2 matrix over successor states and observations), found "
                  "'R' after 3"},
        ErrorCase{"ShortRewardRow", kPreamble + "R: x : a : b 1 x\n",
                  "m.pomdp:6:16: error: ", "(a row of 2 over observations), found 'x' after 1"},
        ErrorCase{"TooManyNumbers", kPreamble + "T: x : a 1 0 0\n", "m.pomdp:6:14: error: ",
                  "expected an entry 'T:', 'O:' or 'R:', found '0' (too many numbers in the entry "
                  "before it?)"},
        ErrorCase{"MissingStates",
                  "discount: 0.9\nvalues: reward\nactions: x\nobservations: u\nT: * identity\n",
                  "m.pomdp:5:1: error: ", "before the first entry 'T', missing 'states:'"},
        ErrorCase{"MissingValues",
                  "discount: 0.9\nstates: 1\nactions: x\nobservations: u\nT: * identity\n",
                  "m.pomdp:5:1: error: ", "missing 'values:'"},
        ErrorCase{
            "EmptyInput", "", "m.pomdp:1:1: error: ",
            "before the end of input, missing 'states:', 'actions:', 'observations:', 'values:'"},
        ErrorCase{"OnlyAComment", "# nothing\n", "m.pomdp:2:1: error: ", "missing 'states:'"},
        ErrorCase{"DuplicateName", "states: a b a\n",
                  "m.pomdp:1:13: error: ", "duplicate state name 'a' (it is state 0)"},
        ErrorCase{"NameStartingWithADigit", "actions: go 2x\n",
                  "m.pomdp:1:13: error: ", "expected an action name"},
        ErrorCase{"NotANumber", kPreamble + "T: x : a : a 1.0x\n",
                  "m.pomdp:6:14: error: ", "expected a probability, found '1.0x'"},
        ErrorCase{"NanIsNotANumber", kPreamble + "T: x : a nan 1\n", "m.pomdp:6:10: error: ",
                  "expected 2 numbers in the 'T: x : a' entry (a row of 2), found 'nan' after 0"},
        ErrorCase{"OverflowingNumber", kPreamble + "R: x : a : a : u 1e999\n",
                  "m.pomdp:6:18: error: ", "expected a reward value, found '1e999'"},
        ErrorCase{"Truncated", kPreamble + "T: x : a :", "m.pomdp:6:11: error: ",
                  "expected a state name, index or '*', found end of input"},
        ErrorCase{"TruncatedAfterKeyword", kPreamble + "O",
                  "m.pomdp:6:2: error: ", "expected ':' after 'O', found end of input"},
        ErrorCase{"MissingColonAfterT", kPreamble + "T x : a : a 1\n",
                  "m.pomdp:6:3: error: ", "expected ':' after 'T', found 'x'"},
        ErrorCase{"RewardWithoutState", kPreamble + "R: x 5\n", "m.pomdp:6:6: error: ",
                  "expected ':' and a state after the action of an R entry, found '5'"},
        ErrorCase{"EntryBeforePreambleIsComplete",
                  "discount: 0.9\nvalues: reward\nstates: 2\nT: * identity\n",
                  "m.pomdp:4:1: error: ", "missing 'actions:', 'observations:'"},
        ErrorCase{"PreambleAfterEntries", kSmallModel + "discount: 0.5\n", "m.pomdp:9:1: error: ",
                  "'discount' must come before the first T/O/R entry (line 6)"},
        ErrorCase{"StartAfterEntries", kSmallModel + "start: uniform\n",
                  "m.pomdp:9:1: error: ", "'start' must come before the first T/O/R entry"},
        ErrorCase{"DuplicatePreambleItem", "discount: 0.9\ndiscount: 0.8\n",
                  "m.pomdp:2:1: error: ", "'discount:' given twice (first at line 1)"},
        ErrorCase{"DuplicateStates", "states: 2\nactions: 1\nstates: a\n",
                  "m.pomdp:3:1: error: ", "'states:' given twice"},
        ErrorCase{"DiscountOutOfRange", "discount: 1.5\n",
                  "m.pomdp:1:11: error: ", "expected a discount factor in [0, 1], found '1.5'"},
        ErrorCase{"DiscountNotANumber", "discount: high\n", "m.pomdp:1:11: error: ",
                  "expected a discount factor (a number in [0, 1]), found 'high'"},
        ErrorCase{"DiscountWithoutColon", "discount 0.9\n",
                  "m.pomdp:1:10: error: ", "expected ':' after 'discount', found '0.9'"},
        ErrorCase{"BadValues", "values: utility\n", "m.pomdp:1:9: error: ",
                  "expected 'reward' or 'cost' after 'values:', found 'utility'"},
        ErrorCase{"ZeroStates", "states: 0\n",
                  "m.pomdp:1:9: error: ", "expected at least one state, found 0"},
        ErrorCase{"HugeCount", "states: 99999999999\n",
                  "m.pomdp:1:9: error: ", "too many states: 99999999999"},
        ErrorCase{"CountOverflowingSizeT", "observations: 999999999999999999999999\n",
                  "m.pomdp:1:15: error: ", "expected a number of observations or a list of names"},
        ErrorCase{"CountTooLargeForTheFile", "actions: 5000000\n", "m.pomdp:1:10: error: ",
                  "too many actions: 5000000 (at most 66624 in a file of 17 bytes)"},
        ErrorCase{"EmptyNameList", "states: actions: 2\n", "m.pomdp:1:9: error: ",
                  "expected a number of states or a list of names, found 'actions'"},
        ErrorCase{"ModelTooLarge",
                  "discount: 1\nvalues: reward\nstates: 60000\nactions: 60000\nobservations: 1\nT: "
                  "* identity\n",
                  "m.pomdp:6:1: error: ", "model too large: 60000 actions x 60000 states"},
        ErrorCase{"ControlCharacter", kPreamble + "T: x\x01",
                  "m.pomdp:6:5: error: ", "expected text, found control character 0x01"},
        ErrorCase{"NulByte", kPreamble + std::string("T: \0", 4),
                  "m.pomdp:6:4: error: ", "control character 0x00"},
        ErrorCase{"UnknownPreambleWord", "agents: 2\n", "m.pomdp:1:1: error: ",
                  "expected a preamble item (discount:, values:, states:, actions:, observations:, "
                  "start:) or an "
                  "entry (T:, O:, R:), found 'agents'"},
        ErrorCase{"KeywordAsAName", "states: a uniform\n",
                  "m.pomdp:1:11: error: ", "expected a preamble item"},
        ErrorCase{"StrayColon", "states: 2 :\n", "m.pomdp:1:11: error: ", "found ':'"},
        ErrorCase{"StartBeforeStates", "start: uniform\nstates: 2\n",
                  "m.pomdp:1:1: error: ", "'start' must come after 'states:'"},
        ErrorCase{"StartWrongLength", "states: 3\nstart: 0.5 0.5\nactions: 1\n",
                  "m.pomdp:3:1: error: ",
                  "expected a start distribution of 3 probabilities, 'uniform' or a state, found "
                  "'actions' after 2"},
        ErrorCase{"StartTooLong", "states: 2\nstart: 0.5 0.5 0\n",
                  "m.pomdp:2:16: error: ", "found more numbers after 2"},
        ErrorCase{"StartIndexOutOfRange", "states: 3\nstart: 5\n",
                  "m.pomdp:2:8: error: ", "state index 5 out of range (there are 3 states)"},
        ErrorCase{"StartUnknownState", "states: a b\nstart: a c\n",
                  "m.pomdp:2:10: error: ", "unknown state 'c'"},
        ErrorCase{"StartStar", "states: a b\nstart: *\n",
                  "m.pomdp:2:1: error: ", "'*' is not a start state; use 'start: uniform'"},
        ErrorCase{"StartExcludesEverything", "states: a b\nstart exclude: a b\n",
                  "m.pomdp:2:1: error: ", "'start exclude:' leaves no state"},
        ErrorCase{"StartIncludeEmpty", "states: a b\nstart include: actions: 1\n",
                  "m.pomdp:2:16: error: ",
                  "expected a list of states after 'start include:', found 'actions'"},
        ErrorCase{"StartSumsWrong", kPreamble + "start: 0.5 0.6\n" + kBody,
                  "m.pomdp:6:1: error: ", "start distribution sums to 1.1, not 1"},
        ErrorCase{"RowSumsWrong", kPreamble + "T: x\n0.5 0.6\n0 1\nT: y identity\nO: * uniform\n",
                  "m.pomdp:7:5: error: ", "T row for action 'x', state 'a' sums to 1.1, not 1"},
        ErrorCase{"ObservationRowSumsWrong",
                  kPreamble + "T: * identity\nO: * uniform\nO: y : b : u 0.2\n",
                  "m.pomdp:8:1: error: ", "O row for action 'y', successor state 'b' sums to 0.7"},
        ErrorCase{"RowNeverGiven", kPreamble + "T: x identity\nO: * uniform\n",
                  "m.pomdp:8:1: error: ", "T row for action 'y', state 'a' is never given"},
        ErrorCase{"ProbabilityAboveOne", kPreamble + "T: x : a : a 1.5\n",
                  "m.pomdp:6:1: error: ", "probability 1.5 is outside [0, 1]"},
        ErrorCase{"NegativeProbability", kPreamble + "O: x : a\n-0.5 1.5\n",
                  "m.pomdp:7:1: error: ", "probability -0.5 is outside [0, 1]"}),
    [](const ::testing::TestParamInfo<ErrorCase>& case_info) {
      return std::string(case_info.param.name);
    });

TEST(PomdpParser, LongTokensAreShortenedInMessages) {
  const std::string what = error_of(kPreamble + "T: " + std::string(100'000, 'q') + " : a : a 1\n");
  EXPECT_LT(what.size(), 200u) << what;
  EXPECT_NE(what.find("unknown action 'qqqq"), std::string::npos) << what;
  EXPECT_NE(what.find("...'"), std::string::npos) << what;
}

TEST(PomdpParser, ManyWildcardRewardRulesLastOneWins) {
  // 1000 (state, action) pairs x 100000 rules with '*' for the action: the last one wins
  // everywhere.
  std::string text =
      "discount: 1\nvalues: reward\nstates: 100\nactions: 10\nobservations: 2\n"
      "T: * uniform\nO: * uniform\n";
  for (int i = 0; i < 100'000; ++i) text += "R: * : * : 0 : 0 " + std::to_string(i % 7) + "\n";
  const Mpomdp m = parse(text).model;
  // R(q,a) = T(q,a,0)·O(0,a,0)·v = 0.01 · 0.5 · (99999 mod 7 = 4)
  EXPECT_NEAR(m.reward(42, 3), 0.02, 1e-15);
}

TEST(PomdpParser, ErrorCarriesItsDiagnostic) {
  try {
    parse_pomdp(kPreamble + "T: x : c : a 1\n", "dir/model.POMDP");
    FAIL() << "loaded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostic().file, "dir/model.POMDP");
    EXPECT_EQ(e.diagnostic().where.line, 6);
    EXPECT_EQ(e.diagnostic().where.column, 8);
  }
}

// ---- robustness: garbage in, InputError out, never a crash (the ASan+UBSan build runs this too)
// ----

/// Parses `text`; anything but success or InputError is a test failure.
void expect_loads_or_input_error(const std::string& text, const char* kind, int i) {
  try {
    parse(text);
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    ADD_FAILURE() << kind << " #" << i << " threw " << typeid(e).name() << ": " << e.what() << "\n"
                  << text;
  }
}

std::vector<std::string> split_tokens(const std::string& text) {
  std::vector<std::string> out;
  std::string current;
  for (char c : text) {
    if (c == ' ' || c == '\n' || c == '\t') {
      if (!current.empty()) out.push_back(current);
      current.clear();
      out.emplace_back(1, c);
    } else {
      current += c;
    }
  }
  if (!current.empty()) out.push_back(current);
  return out;
}

TEST(PomdpParserRobustness, RandomBytesAndTokenSoup) {
  std::mt19937 rng(20240611);
  static const char* const kVocabulary[] = {
      "T",     "O",        "R",       "discount", "values",   "states", "actions", "observations",
      "start", "include",  "exclude", "uniform",  "identity", "reward", "cost",    "rewards",
      ":",     "*",        "0",       "1",        "2",        "0.5",    "1.",      "-.5",
      "1e-3",  "99999999", "a",       "b",        "#",        "\n",     " ",       "\t",
      "\x01",  "nan",      "-",       "."};
  for (int i = 0; i < 1000; ++i) {
    std::string text;
    const int length = std::uniform_int_distribution<int>(0, 120)(rng);
    if (i % 2 == 0) {
      for (int k = 0; k < length; ++k)
        text += static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
    } else {
      text = "discount: 1 values: reward states: 2 actions: 2 observations: 2 ";
      for (int k = 0; k < length / 3; ++k) {
        text += kVocabulary[std::uniform_int_distribution<std::size_t>(
            0, std::size(kVocabulary) - 1)(rng)];
        text += ' ';
      }
    }
    expect_loads_or_input_error(text, "random", i);
  }
}

TEST(PomdpParserRobustness, MutationsOfAValidModel) {
  const std::string seed = read_text(testing::project_data_dir() / "pomdp/all_forms.pomdp");
  ASSERT_NO_THROW(parse(seed));
  const std::vector<std::string> tokens = split_tokens(seed);
  std::mt19937 rng(7);
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  int loaded = 0;
  for (int i = 0; i < 1000; ++i) {
    std::string text;
    switch (i % 5) {
      case 0:  // truncation
        text = seed.substr(0, pick(seed.size() + 1));
        break;
      case 1: {  // swap two tokens
        std::vector<std::string> t = tokens;
        std::swap(t[pick(t.size())], t[pick(t.size())]);
        for (const std::string& s : t) text += s;
        break;
      }
      case 2: {  // delete or duplicate a token
        std::vector<std::string> t = tokens;
        const std::size_t k = pick(t.size());
        if (rng() % 2 == 0)
          t.erase(t.begin() + static_cast<std::ptrdiff_t>(k));
        else
          t.insert(t.begin() + static_cast<std::ptrdiff_t>(k), t[k]);
        for (const std::string& s : t) text += s;
        break;
      }
      default: {  // flip, replace or insert bytes
        text = seed;
        const int edits = 1 + static_cast<int>(pick(3));
        for (int e = 0; e < edits; ++e) {
          const std::size_t at = pick(text.size());
          const auto byte = static_cast<char>(pick(256));
          if (i % 5 == 3)
            text[at] = static_cast<char>(text[at] ^ (1 << pick(8)));
          else if (rng() % 2 == 0)
            text[at] = byte;
          else
            text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), byte);
        }
      }
    }
    try {
      parse(text);
      ++loaded;
    } catch (const InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutation #" << i << " threw " << e.what() << "\n" << text;
    }
  }
  // Some mutations only touch comments or swap equal tokens: the harness reaches both outcomes.
  EXPECT_GT(loaded, 0);
  EXPECT_LT(loaded, 1000);
}

}  // namespace
}  // namespace beliefguard
