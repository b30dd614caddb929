// Unit tests of the .dpomdp parser: hand-worked fixtures for every T/O/R form, the start forms,
// mixed-radix joint indices, every error path (FILE:LINE:COL + key phrase) and seeded fuzzing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "beliefguard/io/model_loader.hpp"
#include "test_paths.hpp"

namespace beliefguard {
namespace {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return std::move(buffer).str();
}

std::string fixture(const std::string& name) {
  return read_text(testing::project_data_dir() / "dpomdp" / name);
}

double T(const Mpomdp& m, std::size_t ja, std::size_t q, std::size_t q2) {
  return m.transitions[ja].coeff(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(q2));
}
double O(const Mpomdp& m, std::size_t ja, std::size_t q2, std::size_t jz) {
  return m.observations[ja].coeff(static_cast<Eigen::Index>(q2), static_cast<Eigen::Index>(jz));
}
double R(const Mpomdp& m, std::size_t q, std::size_t ja) {
  return m.reward(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(ja));
}

// ---- the all_forms fixture (values worked out by hand in the comments) --------------------------

class AllForms : public ::testing::Test {
 protected:
  void SetUp() override { loaded_ = parse_dpomdp(fixture("all_forms.dpomdp"), "all_forms.dpomdp"); }
  const Mpomdp& m() const { return loaded_.model; }
  LoadedModel loaded_;
};

TEST_F(AllForms, DimensionsNamesAndPreamble) {
  EXPECT_TRUE(loaded_.warnings.empty());
  ASSERT_EQ(m().num_agents(), 2u);
  EXPECT_EQ(m().agents[0].name, "0");  // `agents: 2` names agents by index
  EXPECT_EQ(m().agents[1].name, "1");
  EXPECT_EQ(m().agents[0].actions, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(m().agents[1].actions, (std::vector<std::string>{"0", "1"}));
  EXPECT_EQ(m().agents[1].observations, (std::vector<std::string>{"0", "1"}));
  EXPECT_EQ(m().states, (std::vector<std::string>{"s0", "s1", "s2"}));
  EXPECT_EQ(m().num_joint_actions(), 6u);
  EXPECT_EQ(m().num_joint_observations(), 4u);
  EXPECT_DOUBLE_EQ(m().discount, 0.95);
  EXPECT_EQ(m().values, ValueSense::kReward);
  EXPECT_DOUBLE_EQ(m().start[0], 0.5);
  EXPECT_DOUBLE_EQ(m().start[1], 0.25);
  EXPECT_DOUBLE_EQ(m().start[2], 0.25);
  // First agent most significant: ja = a0·2 + a1.
  EXPECT_EQ(m().joint_action_name(3), "b,1");
  EXPECT_EQ(m().joint_action_name(4), "c,0");
  EXPECT_EQ(m().joint_observation_name(2), "y,0");
}

TEST_F(AllForms, TransitionForms) {
  const double third = 1.0 / 3.0;
  // ja 5 = (c,1): only `T: * :` uniform touched it.
  for (std::size_t q = 0; q < 3; ++q)
    for (std::size_t q2 = 0; q2 < 3; ++q2) EXPECT_DOUBLE_EQ(T(m(), 5, q, q2), third);
  // ja 3 = (b,1): the explicit matrix (s0→s1, s1→s2, s2→s0), written per agent.
  EXPECT_EQ(T(m(), 3, 0, 1), 1.0);
  EXPECT_EQ(T(m(), 3, 1, 2), 1.0);
  EXPECT_EQ(T(m(), 3, 2, 0), 1.0);
  EXPECT_EQ(T(m(), 3, 0, 0), 0.0);
  // ja 4 = (c,0): identity (its zeros overwrite the uniform) ...
  EXPECT_EQ(T(m(), 4, 0, 0), 1.0);
  EXPECT_EQ(T(m(), 4, 0, 1), 0.0);
  EXPECT_EQ(T(m(), 4, 2, 2), 1.0);
  // ... then `T: * 0 : s1 :` overwrote row s1 of every (·,0) joint action: 0, 2 and 4, not 1/3/5.
  for (std::size_t ja : {0u, 2u, 4u}) {
    EXPECT_DOUBLE_EQ(T(m(), ja, 1, 0), 0.2) << ja;
    EXPECT_DOUBLE_EQ(T(m(), ja, 1, 1), 0.3) << ja;
    EXPECT_DOUBLE_EQ(T(m(), ja, 1, 2), 0.5) << ja;
  }
  EXPECT_DOUBLE_EQ(T(m(), 5, 1, 0), third);
  // ja 1 = (a,1), row s2: uniform, then three entries (the last without ':' before the number).
  EXPECT_DOUBLE_EQ(T(m(), 1, 2, 0), 0.5);
  EXPECT_DOUBLE_EQ(T(m(), 1, 2, 1), 0.5);
  EXPECT_EQ(T(m(), 1, 2, 2), 0.0);
  EXPECT_DOUBLE_EQ(T(m(), 1, 0, 0), third);
}

TEST_F(AllForms, ObservationForms) {
  // ja 1: the matrix form, then row s2 overwritten by `O: * * : s2 :` (all-wildcard per agent).
  EXPECT_EQ(O(m(), 1, 0, 0), 1.0);
  EXPECT_EQ(O(m(), 1, 0, 1), 0.0);
  EXPECT_EQ(O(m(), 1, 1, 1), 1.0);
  EXPECT_DOUBLE_EQ(O(m(), 1, 2, 0), 0.1);
  EXPECT_DOUBLE_EQ(O(m(), 1, 2, 3), 0.4);
  for (std::size_t ja = 0; ja < 6; ++ja) EXPECT_DOUBLE_EQ(O(m(), ja, 2, 2), 0.3) << ja;
  // ja 4, 5 = (c,*), s0: `x *` → joint observations 0, 1; `y 1` → 3; index 2 → 2.
  for (std::size_t ja : {4u, 5u}) {
    EXPECT_DOUBLE_EQ(O(m(), ja, 0, 0), 0.5);
    EXPECT_DOUBLE_EQ(O(m(), ja, 0, 1), 0.5);
    EXPECT_EQ(O(m(), ja, 0, 2), 0.0);
    EXPECT_EQ(O(m(), ja, 0, 3), 0.0);
    EXPECT_DOUBLE_EQ(O(m(), ja, 1, 2), 0.25);
  }
  // (b,0) = 2 keeps the uniform on s0.
  EXPECT_DOUBLE_EQ(O(m(), 2, 0, 3), 0.25);
}

TEST_F(AllForms, RewardsAreReducedOverSuccessorsAndObservations) {
  // Covered only by `R: * : * : * : * : 1`.
  EXPECT_DOUBLE_EQ(R(m(), 1, 0), 1.0);
  // `R: a 0 : s0 : * : * : -2`.
  EXPECT_DOUBLE_EQ(R(m(), 0, 0), -2.0);
  // (c,1), s1: T uniform; O rows s0 [.5 .5 0 0], s1 [.25]*4, s2 [.1 .2 .3 .4] against the matrix
  // [1 2 3 4; 5 6 7 8; 9 10 11 12]: (1.5 + 6.5 + 11) / 3.
  EXPECT_NEAR(R(m(), 1, 5), 19.0 / 3.0, 1e-12);
  // (b,0), s2: T uniform; q'=s0: .25·(10+20+30+40) = 25; q'=s1: .25·(1 + 7 + 100 + 100) = 52;
  // q'=s2: 1. (25 + 52 + 1) / 3 = 26.
  EXPECT_NEAR(R(m(), 2, 2), 26.0, 1e-12);
  // (b,1), s2 → s0 surely; O(s0) uniform: 25.
  EXPECT_NEAR(R(m(), 2, 3), 25.0, 1e-12);
  // (a,0), s2: the `y *` = 100 rule covers successor s1 (prob 1/3, O(s1) uniform):
  // (1 + .25·(1 + 1 + 100 + 100) + 1) / 3 = 17.5.
  EXPECT_NEAR(R(m(), 2, 0), 17.5, 1e-12);
  // (a,1), s2: the same rule, but O(s1) of (a,1) is [0 1 0 0], so only the base 1 is ever seen.
  EXPECT_NEAR(R(m(), 2, 1), 1.0, 1e-12);
}

// ---- small inline models --------------------------------------------------------------------

// A 2-agent, 2-state preamble; agent 0 acts l|r and sees u|v, agent 1 has 3 actions, 2
// observations.
const std::string kPreamble =
    "agents: 2\n"
    "discount: 1\n"
    "values: reward\n"
    "states: s0 s1\n"
    "start:\nuniform\n"
    "actions:\nl r\n3\n"
    "observations:\nu v\n2\n";
const std::string kValidBody =
    "T: * :\nuniform\n"
    "O: * :\nuniform\n";

LoadedModel parse(const std::string& text) { return parse_dpomdp(text, "t.dpomdp"); }

TEST(DpomdpParser, MixedRadixFirstAgentMostSignificant) {
  const std::string text =
      "agents: 3\ndiscount: 1\nvalues: reward\nstates: 2\nstart:\nuniform\n"
      "actions:\n2\n3\n2\nobservations:\n1\n1\n1\n" +
      kValidBody + "T: 1 2 0 : 0 :\n0 1\nT: 0 * 1 : 1 : 0 : 1\nT: 0 * 1 : 1 : 1 : 0\n";
  const Mpomdp m = parse(text).model;
  ASSERT_EQ(m.num_joint_actions(), 12u);
  // (1,2,0) → (1·3 + 2)·2 + 0 = 10.
  EXPECT_EQ(T(m, 10, 0, 1), 1.0);
  EXPECT_EQ(T(m, 10, 0, 0), 0.0);
  for (std::size_t ja = 0; ja < 12; ++ja)
    if (ja != 10) {
      EXPECT_DOUBLE_EQ(T(m, ja, 0, 1), 0.5) << ja;
    }
  // (0,*,1) → 1, 3, 5 only.
  for (std::size_t ja = 0; ja < 12; ++ja)
    EXPECT_DOUBLE_EQ(T(m, ja, 1, 0), (ja == 1 || ja == 3 || ja == 5) ? 1.0 : 0.5) << ja;
}

TEST(DpomdpParser, JointIndexPerAgentAndWildcardMeanTheSame) {
  // (r, 2) is joint index 1·3 + 2 = 5, written three ways; each later line wins.
  const std::string base = kPreamble + kValidBody;
  for (const std::string ja : {"5", "r 2", "1 2", "r *"}) {
    const Mpomdp m =
        parse(base + "T: " + ja + " : s0 : s0 : 1\nT: " + ja + " : s0 : s1 : 0\n").model;
    EXPECT_EQ(T(m, 5, 0, 0), 1.0) << ja;
    EXPECT_DOUBLE_EQ(T(m, 2, 0, 0), 0.5) << ja;  // (l, 2) untouched
    EXPECT_DOUBLE_EQ(T(m, 4, 0, 0), ja == "r *" ? 1.0 : 0.5) << ja;
  }
}

TEST(DpomdpParser, LaterEntriesOverwriteEarlierOnes) {
  const Mpomdp m =
      parse(kPreamble + kValidBody +
            "T: * : s0 :\n0 1\nT: * : * : s0 : 1\nT: * : * : s1 : 0\nT: 0 : s0 :\n0.25 0.75\n")
          .model;
  EXPECT_EQ(T(m, 3, 0, 0), 1.0);
  EXPECT_EQ(T(m, 3, 0, 1), 0.0);
  EXPECT_DOUBLE_EQ(T(m, 0, 0, 0), 0.25);
  EXPECT_DOUBLE_EQ(T(m, 0, 0, 1), 0.75);
}

TEST(DpomdpParser, StartForms) {
  auto start_of = [](const std::string& start_lines) {
    const std::string text = "agents: 1\ndiscount: 1\nvalues: reward\nstates: a b c d\n" +
                             start_lines +
                             "actions:\n1\nobservations:\n1\nT: * :\nidentity\nO: * :\nuniform\n";
    const Eigen::VectorXd s = parse(text).model.start;
    return std::vector<double>(s.data(), s.data() + s.size());
  };
  using V = std::vector<double>;
  EXPECT_EQ(start_of("start:\nuniform\n"), (V{0.25, 0.25, 0.25, 0.25}));
  EXPECT_EQ(start_of("start: uniform\n"), (V{0.25, 0.25, 0.25, 0.25}));
  EXPECT_EQ(start_of("start:\n0.1 0.2 0.3 0.4\n"), (V{0.1, 0.2, 0.3, 0.4}));
  EXPECT_EQ(start_of("start:\n0.1 0.2\n0.3 0.4\n"),
            (V{0.1, 0.2, 0.3, 0.4}));  // wrapped like a matrix
  EXPECT_EQ(start_of("start: c\n"), (V{0, 0, 1, 0}));
  EXPECT_EQ(start_of("start: 1\n"), (V{0, 1, 0, 0}));
  EXPECT_EQ(start_of("start include: a 3 a\n"), (V{0.5, 0, 0, 0.5}));
  EXPECT_EQ(start_of("start exclude: b\n"), (V{1.0 / 3, 0, 1.0 / 3, 1.0 / 3}));
}

TEST(DpomdpParser, NonStandardStartLinesWarn) {
  const std::string rest = "actions:\nl r\n3\nobservations:\nu v\n2\n" + kValidBody;
  const std::string head = "agents: 2\ndiscount: 1\nvalues: reward\nstates: s0 s1\n";
  const LoadedModel same_line = parse(head + "start: 0.3 0.7\n" + rest);
  EXPECT_DOUBLE_EQ(same_line.model.start[1], 0.7);
  ASSERT_EQ(same_line.warnings.size(), 1u);
  EXPECT_EQ(same_line.warnings[0].where.line, 5);
  EXPECT_EQ(same_line.warnings[0].severity, Severity::kWarning);
  const LoadedModel names = parse(head + "start: s0 s1\n" + rest);
  EXPECT_DOUBLE_EQ(names.model.start[0], 0.5);
  ASSERT_EQ(names.warnings.size(), 1u);
  EXPECT_NE(names.warnings[0].message.find("start include"), std::string::npos);
}

TEST(DpomdpParser, NamedAgentsCostsAndCommentsAnywhere) {
  const std::string text =
      "# leading comment\n\n"
      "agents: alice bob   # trailing comment\n"
      "discount: 1.\n"
      "values: cost\n"
      "states: 2\n"
      "start:\r\nuniform\r\n"
      "actions:\nl r\n3\n"
      "observations:\nu v\n2\n" +
      kValidBody + "R: * : * : * : * : 1e-3\nR: r 2: 1 : * : * : 5\n";
  const LoadedModel loaded = parse(text);
  const Mpomdp& m = loaded.model;
  EXPECT_EQ(m.agents[0].name, "alice");
  EXPECT_EQ(m.agents[1].name, "bob");
  EXPECT_EQ(m.states, (std::vector<std::string>{"0", "1"}));
  EXPECT_EQ(m.values, ValueSense::kCost);
  EXPECT_EQ(m.utility_sign(), -1.0);
  EXPECT_DOUBLE_EQ(R(m, 0, 0), 1e-3);  // costs are kept as written, never negated
  EXPECT_DOUBLE_EQ(R(m, 1, 5), 5.0);
}

TEST(DpomdpParser, DectigerFromTheMadpLibrary) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const Mpomdp m =
      parse_dpomdp(read_text(dir / "dpomdp" / "madp" / "dectiger.dpomdp"), "dectiger.dpomdp").model;
  ASSERT_EQ(m.num_states(), 2u);
  ASSERT_EQ(m.num_joint_actions(), 9u);
  ASSERT_EQ(m.num_joint_observations(), 4u);
  EXPECT_EQ(m.joint_action_name(1), "listen,open-left");
  EXPECT_EQ(m.joint_action_name(8), "open-right,open-right");
  EXPECT_EQ(m.joint_observation_name(1), "hear-left,hear-right");
  EXPECT_EQ(m.states[1], "tiger-right");
  EXPECT_EQ(T(m, 0, 0, 0), 1.0);  // listen listen: identity
  EXPECT_EQ(T(m, 0, 0, 1), 0.0);
  EXPECT_DOUBLE_EQ(T(m, 4, 0, 1), 0.5);  // open-left open-left: uniform
  EXPECT_DOUBLE_EQ(O(m, 0, 0, 0), 0.7225);
  EXPECT_DOUBLE_EQ(O(m, 0, 1, 1), 0.1275);
  EXPECT_DOUBLE_EQ(O(m, 0, 1, 3), 0.7225);
  EXPECT_DOUBLE_EQ(O(m, 5, 1, 2), 0.25);
  EXPECT_DOUBLE_EQ(R(m, 0, 0), -2.0);
  EXPECT_DOUBLE_EQ(R(m, 0, 8), 20.0);
  EXPECT_DOUBLE_EQ(R(m, 0, 3), -101.0);  // open-left listen, tiger-left
  EXPECT_DOUBLE_EQ(R(m, 1, 7), -100.0);  // open-right open-left (2·3 + 1), tiger-right
  EXPECT_DOUBLE_EQ(R(m, 1, 1), 9.0);     // listen open-left, tiger-right
}

// ---- errors ---------------------------------------------------------------------------------

struct ErrorCase {
  const char* name;
  std::string text;
  const char* prefix;  // FILE:LINE:COL: error:
  const char* phrase;
};

std::vector<ErrorCase> error_cases() {
  const std::string p = kPreamble;        // 12 lines
  const std::string ok = p + kValidBody;  // 16 lines
  return {
      {"empty", "", "t.dpomdp:1:1:", "expected 'agents:'"},
      {"comments only", "# nothing\n", "t.dpomdp:2:1:", "found end of input"},
      {"wrong keyword first", "discount: 1\n", "t.dpomdp:1:1:", "expected 'agents:'"},
      {"missing colon", "agents 2\n", "t.dpomdp:1:8:", "expected ':' after 'agents'"},
      {"no agents", "agents: 0\n", "t.dpomdp:1:9:", "at least one agent"},
      {"too many agents", "agents: 65\n", "t.dpomdp:1:9:", "at most 64 agents"},
      {"bad agent name", "agents: 2x y\n", "t.dpomdp:1:9:", "agent name"},
      {"preamble order", "agents: 2\nvalues: reward\ndiscount: 1\n",
       "t.dpomdp:2:1:", "expected 'discount:'"},
      {"bad discount", "agents: 2\ndiscount: 0.9x\n",
       "t.dpomdp:2:11:", "discount factor (a number)"},
      {"discount range", "agents: 2\ndiscount: 1.5\n", "t.dpomdp:2:11:", "in [0, 1]"},
      {"discount junk", "agents: 2\ndiscount: 1 2\n", "t.dpomdp:2:13:", "end of the line"},
      {"bad values", "agents: 2\ndiscount: 1\nvalues: utility\n",
       "t.dpomdp:3:9:", "'reward' or 'cost'"},
      {"huge state count", "agents: 2\ndiscount: 1\nvalues: reward\nstates: 99999999999\n",
       "t.dpomdp:4:9:", "at most 1000000 states"},
      {"state count overflow",
       "agents: 2\ndiscount: 1\nvalues: reward\nstates: 99999999999999999999999\n",
       "t.dpomdp:4:9:", "whole number"},
      {"duplicate state", "agents: 2\ndiscount: 1\nvalues: reward\nstates: a b a\n",
       "t.dpomdp:4:13:", "distinct"},
      {"no start", "agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nactions:\n",
       "t.dpomdp:5:1:", "expected 'start:'"},
      {"start unknown state", "agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nstart: c\n",
       "t.dpomdp:5:8:", "unknown state 'c'"},
      {"start index range",
       "agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nstart include: a 2\n",
       "t.dpomdp:5:18:", "out of range"},
      {"start too few",
       "agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nstart:\n1\nactions:\n",
       "t.dpomdp:6:2:", "expected 2 start probabilities"},
      {"start too many", "agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nstart:\n0.5 0.5 0\n",
       "t.dpomdp:6:9:", "found more"},
      {"start truncated", "agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nstart:\n",
       "t.dpomdp:6:1:", "found end of input"},
      {"start exclude all",
       "agents: 1\ndiscount: 1\nvalues: reward\nstates: a b\nstart exclude: a b\n",
       "t.dpomdp:5:1:", "excludes every state"},
      {"start bad keyword", "agents: 1\ndiscount: 1\nvalues: reward\nstates: a b\nstart with: a\n",
       "t.dpomdp:5:7:", "'include:' or 'exclude:'"},
      {"start sums wrong",
       p.substr(0, p.find("start")) + "start:\n0.5 0.6\n" + p.substr(p.find("actions")) +
           kValidBody,
       "t.dpomdp:5:1:", "start distribution sums to 1.1"},
      {"actions on header line",
       "agents: 1\ndiscount: 1\nvalues: reward\nstates: a\nstart: a\nactions: x y\n",
       "t.dpomdp:6:10:", "on the next line"},
      {"too few action lines",
       "agents: 2\ndiscount: 1\nvalues: reward\nstates: a\nstart: a\nactions:\nx "
       "y\nobservations:\n",
       "t.dpomdp:8:1:", "one per agent, found 1"},
      {"too many action lines",
       "agents: 1\ndiscount: 1\nvalues: reward\nstates: a\nstart: a\nactions:\nx "
       "y\nz\nobservations:\n",
       "t.dpomdp:8:1:", "expected 'observations:'"},
      {"too few observation lines",
       "agents: 2\ndiscount: 1\nvalues: reward\nstates: a\nstart: "
       "a\nactions:\n1\n1\nobservations:\n1\nT: * :\n",
       "t.dpomdp:11:1:", "one per agent, found 1"},
      {"too many observation lines",
       "agents: 1\ndiscount: 1\nvalues: reward\nstates: a\nstart: "
       "a\nactions:\n1\nobservations:\n1\nfoo bar\n",
       "t.dpomdp:10:1:", "expected 'T:', 'O:' or 'R:'"},
      {"joint too large",
       "agents: 2\ndiscount: 1\nvalues: reward\nstates: a\nstart: "
       "a\nactions:\n100000\n100000\nobservations:\n1\n1\n",
       "t.dpomdp:1:1:", "model too large"},
      {"pairs too large",
       "agents: 1\ndiscount: 1\nvalues: reward\nstates: 1000000\nstart: "
       "0\nactions:\n100\nobservations:\n1\n",
       "t.dpomdp:4:1:", "model too large"},
      {"junk entry", ok + "X: 1\n", "t.dpomdp:17:1:", "expected 'T:', 'O:' or 'R:', found 'X'"},
      {"stray numbers", ok + "0.5 0.5\n", "t.dpomdp:17:1:", "found the number '0.5'"},
      {"entry without colon", ok + "T * : s0 : s0 : 1\n",
       "t.dpomdp:17:3:", "expected ':' after 'T'"},
      {"entry keyword only", ok + "T:\n", "t.dpomdp:17:3:", "expected a joint action after 'T:'"},
      {"unknown state", ok + "T: * : s9 : s0 : 1\n", "t.dpomdp:17:8:", "unknown state 's9'"},
      {"state index range", ok + "T: * : s0 : 2 : 1\n",
       "t.dpomdp:17:13:", "successor state index '2' out of range"},
      {"joint index range", ok + "T: 6 : s0 : s0 : 1\n",
       "t.dpomdp:17:4:", "joint action index '6' out of range"},
      {"agent index range", ok + "T: 0 3 : s0 : s0 : 1\n",
       "t.dpomdp:17:6:", "out of range for agent '1'"},
      {"unknown action", ok + "T: l jump : s0 : s0 : 1\n", "t.dpomdp:17:6:", "unknown name 'jump'"},
      {"name as joint action", ok + "T: l : s0 : s0 : 1\n",
       "t.dpomdp:17:4:", "a joint index, '*' or 2 parts"},
      {"too many parts", ok + "T: l 1 1 : s0 : s0 : 1\n", "t.dpomdp:17:4:", "found 3 parts"},
      {"unknown observation", ok + "O: * : s0 : u w : 1\n", "t.dpomdp:17:15:", "unknown name 'w'"},
      {"obs index range", ok + "O: * : s0 : 4 : 1\n",
       "t.dpomdp:17:13:", "joint observation index '4' out of range"},
      {"bad probability", ok + "T: * : s0 : s0 : 0.5x\n",
       "t.dpomdp:17:18:", "the probability (a number)"},
      {"probability above one", ok + "T: * : s0 : s0 : 1.5\n", "t.dpomdp:17:18:", "outside [0, 1]"},
      {"missing probability", ok + "T: * : s0 : s0\n",
       "t.dpomdp:17:15:", "expected ':' and the probability"},
      {"junk after probability", ok + "T: * : s0 : s0 : 1 2\n",
       "t.dpomdp:17:20:", "end of the line after"},
      {"extra segment", ok + "T: * : s0 : s0 : 1 : 2\n",
       "t.dpomdp:17:20:", "end of the line after a probability"},
      {"empty segment", ok + "T: * : : s0 : 1\n", "t.dpomdp:17:8:", "expected a state, found ':'"},
      {"two states in a segment", ok + "T: * : s0 s1 : s0 : 1\n",
       "t.dpomdp:17:11:", "expected ':' after the state"},
      {"matrix truncated", ok + "T: * :\n", "t.dpomdp:18:1:", "found end of input"},
      {"row truncated", ok + "T: * : s0 :\n", "t.dpomdp:18:1:", "found end of input"},
      {"row truncated without a final newline",
       ok + "T: * : s0 :", "t.dpomdp:17:12:", "found end of input"},
      {"row too short", ok + "T: * : s0 :\n0.5\n",
       "t.dpomdp:18:4:", "expected 2 numbers in this row"},
      {"row too long", ok + "T: * : s0 :\n0.5 0.5 0\n", "t.dpomdp:18:9:", "found more"},
      {"row bad number", ok + "T: * : s0 :\n0.5 half\n",
       "t.dpomdp:18:5:", "expected a number, found 'half'"},
      {"matrix too few rows", ok + "T: * :\n1 0\nR: * : * : * : * : 1\n",
       "t.dpomdp:19:1:", "found 1 rows"},
      {"matrix not numbers", ok + "T: * :\nsometimes\n",
       "t.dpomdp:18:1:", "'uniform' or 'identity'"},
      {"identity for O", ok + "O: * :\nidentity\n",
       "t.dpomdp:18:1:", "or 'uniform' for the O entry of line 17"},
      {"uniform junk", ok + "T: * :\nuniform 2\n",
       "t.dpomdp:18:9:", "end of the line after 'uniform'"},
      {"R without state", ok + "R: * :\n1 2\n", "t.dpomdp:17:7:", "R has no whole-matrix form"},
      {"R missing value", ok + "R: * : * : * : * :\n",
       "t.dpomdp:17:19:", "expected the value, found end of line"},
      {"R bad value", ok + "R: * : * : * : * : lots\n", "t.dpomdp:17:20:", "the value (a number)"},
      {"R no joint observation", ok + "R: * : * : * : 5\n",
       "t.dpomdp:17:17:", "expected ':' and the value"},
      {"row sum", ok + "T: 1 : s1 :\n0.5 0.4\n", "t.dpomdp:18:5:", "sums to 0.9"},
      {"row sum names earliest line", ok + "T: 0 : s1 :\n0.5 0.4\nT: 2 : s0 : s0 : 0\n",
       "t.dpomdp:18:5:", "T row for action 'l,0', state 's1' sums to 0.9"},
      {"row never given", p + "O: * :\nuniform\n", "t.dpomdp:15:1:", "is never given"},
      {"non-printable token",
       ok + "T: * : s\x01"
            "0 : s0 : 1\n",
       "t.dpomdp:17:8:", "'s\\x010'"},
  };
}

TEST(DpomdpParser, EveryErrorNamesFileLineColumnAndWhat) {
  for (const ErrorCase& c : error_cases()) {
    SCOPED_TRACE(c.name);
    try {
      parse(c.text);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(std::string(c.prefix) + " error: ", 0), 0u) << what;
      EXPECT_NE(what.find(c.phrase), std::string::npos) << what;
      EXPECT_EQ(e.diagnostic().severity, Severity::kError);
      EXPECT_EQ(e.diagnostic().file, "t.dpomdp");
    }
  }
}

TEST(DpomdpParser, ValidBodyOfTheErrorCasesLoads) {
  // The error cases append to this; it must itself be valid, or they would prove nothing.
  const Mpomdp m = parse(kPreamble + kValidBody).model;
  EXPECT_EQ(m.num_joint_actions(), 6u);
  EXPECT_EQ(m.num_joint_observations(), 4u);
}

// ---- robustness -----------------------------------------------------------------------------

std::vector<std::string> split_tokens(const std::string& text) {
  std::vector<std::string> out;
  std::string current;
  for (char c : text) {
    if (c == ' ' || c == '\n') {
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

TEST(DpomdpParserRobustness, SeededRandomBytesAndMutations) {
  const std::string valid = fixture("all_forms.dpomdp");
  ASSERT_NO_THROW(parse_dpomdp(valid, "fuzz.dpomdp"));
  std::mt19937_64 rng(20240611);
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  const std::string alphabet =
      "agents:discount values states start include exclude actions observations "
      "TOR*:uniform identity 0123456789.-+e#\n\n\n  \t\r\x01\xff";
  const std::vector<std::string> tokens = split_tokens(valid);
  std::size_t accepted = 0;
  for (std::size_t i = 0; i < 2000; ++i) {
    std::string text;
    switch (i % 6) {
      case 0: {  // random bytes, biased towards the format's own characters
        const std::size_t n = pick(300);
        for (std::size_t k = 0; k < n; ++k)
          text += (k % 3 == 0) ? static_cast<char>(pick(256)) : alphabet[pick(alphabet.size())];
        break;
      }
      case 1:  // truncation
        text = valid.substr(0, pick(valid.size()));
        break;
      case 2: {  // byte flips
        text = valid;
        for (std::size_t k = 0, n = 1 + pick(4); k < n; ++k)
          text[pick(text.size())] = static_cast<char>(pick(256));
        break;
      }
      case 3: {  // swap two tokens
        std::vector<std::string> t = tokens;
        std::swap(t[pick(t.size())], t[pick(t.size())]);
        for (const std::string& s : t) text += s;
        break;
      }
      case 4: {  // replace a token by a format word, a big number or a wildcard
        static const char* kWords[] = {
            "*", ":", "uniform", "identity", "99999999999", "4294967296", "-1",  "1e308",
            "T", "O", "R",       "start",    "0",           "#",          "nan", "inf"};
        std::vector<std::string> t = tokens;
        t[pick(t.size())] = kWords[pick(std::size(kWords))];
        for (const std::string& s : t) text += s;
        break;
      }
      default: {  // delete or duplicate a line
        text = valid;
        const std::size_t at = text.rfind('\n', pick(text.size()));
        const std::size_t from = at == std::string::npos ? 0 : at + 1;
        const std::size_t to = std::min(text.size(), text.find('\n', from) + 1);
        const std::string line = text.substr(from, to - from);
        if (pick(2) == 0)
          text.erase(from, to - from);
        else
          text.insert(from, line);
        break;
      }
    }
    try {
      parse_dpomdp(text, "fuzz.dpomdp");
      ++accepted;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("fuzz.dpomdp:", 0), 0u) << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "case " << i << ": " << e.what() << "\n--- input ---\n" << text;
    }
  }
  // Some mutations (a swapped comment word, a duplicated entry line) keep the model valid.
  EXPECT_GT(accepted, 0u);
  EXPECT_LT(accepted, 2000u);
}

}  // namespace
}  // namespace beliefguard
