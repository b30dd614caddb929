// Tests for safety spec files: the documented example parses against a model with those names,
// and every error path names FILE:LINE:COL and the key.
#include "beliefguard/config/safety_spec.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>

#include "beliefguard/io/model_loader.hpp"
#include "beliefguard/model/model_builder.hpp"
#include "test_paths.hpp"

namespace beliefguard {
namespace {

// Two agents (agent0, agent1) with listen/open, and the example's state names; indices 3, 4 exist.
Mpomdp example_model() {
  const AgentSpec agent0{"agent0", {"listen", "open"}, {"quiet", "noise"}};
  const AgentSpec agent1{"agent1", {"listen", "open"}, {"quiet", "noise"}};
  ModelBuilder b("example", {agent0, agent1}, {"tiger-left", "s1", "s0", "d3", "d4"});
  for (std::size_t q = 0; q < b.num_states(); ++q)
    b.set_transition(ModelBuilder::kAny, q, q, 1.0, {});
  b.set_observation(ModelBuilder::kAny, ModelBuilder::kAny, ModelBuilder::kAny, 0.25, {});
  return std::move(b).build();
}

const Mpomdp& model() {
  static const Mpomdp m = example_model();
  return m;
}

// "spec.yaml:LINE:COL" where COL is where `token` first appears on that line (1-based).
std::string at(const std::string& text, int line, const std::string& token) {
  std::size_t begin = 0;
  for (int i = 1; i < line; ++i) begin = text.find('\n', begin) + 1;
  const std::string line_text = text.substr(begin, text.find('\n', begin) - begin);
  const std::size_t col = line_text.find(token);
  EXPECT_NE(col, std::string::npos) << "test bug: '" << token << "' not on line " << line;
  return "spec.yaml:" + std::to_string(line) + ":" + std::to_string(col + 1);
}

// Parses `text`, expecting an InputError that starts with `where: error: ` and contains `what`.
void expect_error(const std::string& text, const std::string& where, const std::string& what) {
  try {
    (void)parse_safety_spec(text, "spec.yaml", model());
    ADD_FAILURE() << "expected an error for:\n" << text;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(where + ": error: ", 0), 0u) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  }
}

TEST(SafetySpec, TheDocumentedExampleParses) {
  const std::filesystem::path path = testing::project_data_dir() / "spec" / "example.yaml";
  const SafetySpec spec = load_safety_spec(path.string(), model());
  EXPECT_DOUBLE_EQ(spec.alpha0, 0.3);
  EXPECT_EQ(spec.lookahead, Lookahead::kPredicted);
  EXPECT_EQ(spec.algorithm, Algorithm::kGreedy);
  ASSERT_TRUE(spec.barrier.has_value());
  EXPECT_EQ(spec.barrier->to_string(),
            "all(at_least({0}, 0.2), any(at_most({3,4}, 0.1), not(at_least({1}, 0.5))))");
  ASSERT_EQ(spec.agent_barriers.size(), 1u);
  EXPECT_EQ(spec.agent_barriers[0].name, "agent0");
  EXPECT_EQ(spec.agent_barriers[0].barrier.to_string(), "at_least({2}, 0.3)");
  EXPECT_EQ(spec.fallback, std::optional<std::size_t>(0));

  const std::vector<NamedBarrier> team = constraints_for(spec, Algorithm::kGreedy, path.string());
  ASSERT_EQ(team.size(), 1u);
  EXPECT_EQ(team[0].name, "");
  EXPECT_EQ(constraints_for(spec, Algorithm::kFilter, path.string()).size(), 1u);
  const std::vector<NamedBarrier> agents =
      constraints_for(spec, Algorithm::kPerAgent, path.string());
  ASSERT_EQ(agents.size(), 1u);
  EXPECT_EQ(agents[0].name, "agent0");
}

TEST(SafetySpec, DefaultsAndAlternativeForms) {
  const SafetySpec spec = parse_safety_spec(
      "alpha: 0.5\n"
      "barriers:\n"
      "  1: {at_most: {states: [d4], p: 0.1}}\n"
      "  agent0: {at_least: {states: [0, tiger-left, 2], p: 1}}\n"
      "fallback: 3\n",
      "spec.yaml", model());
  EXPECT_EQ(spec.algorithm, Algorithm::kGreedy);
  EXPECT_EQ(spec.lookahead, Lookahead::kPredicted);
  EXPECT_FALSE(spec.barrier.has_value());
  ASSERT_EQ(spec.agent_barriers.size(), 2u);  // in agent order, whatever the file's order
  EXPECT_EQ(spec.agent_barriers[0].name, "agent0");
  EXPECT_EQ(spec.agent_barriers[0].barrier.to_string(), "at_least({0,2}, 1)");
  EXPECT_EQ(spec.agent_barriers[1].name, "agent1");
  EXPECT_EQ(spec.fallback, std::optional<std::size_t>(3));
  const SafetySpec other = parse_safety_spec(
      "alpha: 0.1\nlookahead: worst_case\nalgorithm: per-agent\nfallback: open,1\n", "spec.yaml",
      model());
  EXPECT_EQ(other.lookahead, Lookahead::kWorstCase);
  EXPECT_EQ(other.algorithm, Algorithm::kPerAgent);
  EXPECT_EQ(other.fallback, std::optional<std::size_t>(3));
  EXPECT_EQ(
      parse_safety_spec("alpha: 0.1\nlookahead: paper\nalgorithm: filter\n", "spec.yaml", model())
          .lookahead,
      Lookahead::kPaper);
}

TEST(SafetySpec, ConstraintsForNamesWhatIsMissing) {
  const SafetySpec only_team = parse_safety_spec(
      "alpha: 0.3\nbarrier: {at_least: {states: [s0], p: 0.3}}\n", "spec.yaml", model());
  try {
    (void)constraints_for(only_team, Algorithm::kPerAgent, "spec.yaml");
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(
                  "spec.yaml: error: algorithm 'per-agent' needs a 'barriers:'", 0),
              0u)
        << e.what();
  }
  const SafetySpec nothing = parse_safety_spec("alpha: 0.3\n", "spec.yaml", model());
  for (const Algorithm a : {Algorithm::kGreedy, Algorithm::kFilter}) {
    try {
      (void)constraints_for(nothing, a, "spec.yaml");
      ADD_FAILURE() << "expected an error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("algorithm '") + to_string(a) +
                                           "' needs a 'barrier:'"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(SafetySpecErrors, TopLevelKeys) {
  const std::string unknown = "alpha: 0.3\nalpah: 0.2\n";
  expect_error(unknown, at(unknown, 2, "alpah"), "unknown key 'alpah'");
  const std::string dup = "alpha: 0.3\nlookahead: paper\nalpha: 0.4\n";
  expect_error(dup, "spec.yaml:3:1", "duplicate key 'alpha' (first at line 1)");
  expect_error("lookahead: paper\n", "spec.yaml:1:1", "missing required key 'alpha'");
  expect_error("", "spec.yaml:1:1", "expected a mapping");
  expect_error("- alpha\n", "spec.yaml:1:1", "expected a mapping");
}

TEST(SafetySpecErrors, Alpha) {
  for (const std::string v : {"0", "1", "1.5", "-0.2", "0.0"}) {
    const std::string text = "lookahead: paper\nalpha: " + v + "\n";
    expect_error(text, at(text, 2, v), "alpha: must be in (0, 1)");
  }
  const std::string word = "alpha: abc\n";
  expect_error(word, at(word, 1, "abc"), "alpha: expected a number, found 'abc'");
  const std::string inf = "alpha: .inf\n";
  expect_error(inf, at(inf, 1, ".inf"), "alpha: expected a finite number");
  const std::string list = "alpha: [0.3]\n";
  expect_error(list, at(list, 1, "["), "alpha: expected a single value");
}

TEST(SafetySpecErrors, LookaheadAlgorithmFallback) {
  const std::string l = "alpha: 0.3\nlookahead: optimistic\n";
  expect_error(l, at(l, 2, "optimistic"),
               "lookahead: expected predicted, worst_case or paper, found 'optimistic'");
  const std::string a = "alpha: 0.3\nalgorithm: per_agent\n";
  expect_error(a, at(a, 2, "per_agent"), "algorithm: expected greedy, per-agent or filter");
  const std::string f = "alpha: 0.3\nfallback: \"jump,listen\"\n";
  expect_error(f, at(f, 2, "\"jump"), "fallback: unknown action 'jump'");
  const std::string g = "alpha: 0.3\nfallback: 9\n";
  expect_error(g, at(g, 2, "9"), "fallback: joint action index 9 out of range");
  const std::string h = "alpha: 0.3\nfallback: listen\n";
  expect_error(h, at(h, 2, "listen"), "fallback: ");
}

TEST(SafetySpecErrors, States) {
  const std::string name = "alpha: 0.3\nbarrier: {at_least: {states: [s0, nope], p: 0.2}}\n";
  expect_error(name, at(name, 2, "nope"), "states: unknown state 'nope'");
  const std::string index = "alpha: 0.3\nbarrier:\n  at_most:\n    states: [1, 5]\n    p: 0.2\n";
  expect_error(index, at(index, 4, "5"),
               "states: state index 5 out of range (the model has 5 states: 0..4)");
  const std::string map = "alpha: 0.3\nbarrier: {at_least: {states: {s0: 1}, p: 0.2}}\n";
  expect_error(map, at(map, 2, "{s0"), "states: expected a list");
  const std::string empty = "alpha: 0.3\nbarrier: {at_least: {states: [], p: 0.2}}\n";
  expect_error(empty, at(empty, 2, "[]"), "states: needs at least one state");
  const std::string nested = "alpha: 0.3\nbarrier: {at_least: {states: [[s0]], p: 0.2}}\n";
  expect_error(nested, at(nested, 2, "[s0]"), "states: expected a single value");
}

// The example model's states: 0 tiger-left, 1 s1, 2 s0, 3 d3, 4 d4.
std::string states_of(const std::string& list) {
  return parse_safety_spec("alpha: 0.3\nbarrier: {at_least: {states: " + list + ", p: 0.2}}\n",
                           "spec.yaml", model())
      .barrier->to_string();
}

TEST(SafetySpec, StatesByRangeAndPattern) {
  EXPECT_EQ(states_of("[1..3]"), "at_least({1,2,3}, 0.2)");
  EXPECT_EQ(states_of("[4..4, 0]"), "at_least({0,4}, 0.2)");
  EXPECT_EQ(states_of("[\"s*\"]"), "at_least({1,2}, 0.2)");
  EXPECT_EQ(states_of("[\"d?\", tiger-left]"), "at_least({0,3,4}, 0.2)");
  EXPECT_EQ(states_of("[\"[st]*\"]"), "at_least({0,1,2}, 0.2)");
  EXPECT_EQ(states_of("[\"*\", 0..4, s0]"), "at_least({0,1,2,3,4}, 0.2)");  // overlaps once
  EXPECT_EQ(states_of("\"d*\""), "at_least({3,4}, 0.2)");                   // one item alone
  EXPECT_EQ(states_of("3"), "at_least({3}, 0.2)");
}

TEST(SafetySpec, AStateNamedLikeAPatternIsItself) {
  const AgentSpec a{"a", {"go"}, {"z"}};
  ModelBuilder b("odd", {a}, {"s*", "s1", "0..1", "x"});
  for (std::size_t q = 0; q < b.num_states(); ++q)
    b.set_transition(ModelBuilder::kAny, q, q, 1.0, {});
  b.set_observation(ModelBuilder::kAny, ModelBuilder::kAny, ModelBuilder::kAny, 1.0, {});
  const Mpomdp odd = std::move(b).build();
  const auto states = [&](const std::string& list) {
    return parse_safety_spec("alpha: 0.3\nbarrier: {at_most: {states: " + list + ", p: 0.2}}\n",
                             "spec.yaml", odd)
        .barrier->to_string();
  };
  EXPECT_EQ(states("[\"s*\"]"), "at_most({0}, 0.2)");
  EXPECT_EQ(states("[\"0..1\"]"), "at_most({2}, 0.2)");
  EXPECT_EQ(states("[\"s?\"]"), "at_most({0,1}, 0.2)");
  EXPECT_EQ(states("[1..3]"), "at_most({1,2,3}, 0.2)");
}

// The shipped spec's patterns name exactly the states with the ugv on the soft-ground cell: those
// whose name u.._gXY_hXY has the ugv's cell equal to the hazard's.
TEST(SafetySpec, TheShippedTwoLanePatternsNameTheUgvOnSoftGround) {
  const std::filesystem::path models =
      testing::project_data_dir().parent_path().parent_path() / "deploy" / "models";
  const Mpomdp m = load_model((models / "two_lane.dpomdp").string()).model;
  std::string expected = "at_most({";
  std::size_t count = 0;
  for (std::size_t q = 0; q < m.num_states(); ++q) {
    const std::string& n = m.states[q];  // u<lane><col>_g<lane><col>_h<lane><col>
    if (n.substr(5, 2) != n.substr(9, 2)) continue;
    expected += (count++ ? "," : "") + std::to_string(q);
  }
  expected += "}, 0.05)";
  EXPECT_EQ(count, 32u);
  const SafetySpec spec = load_safety_spec((models / "two_lane-safety.yaml").string(), m);
  ASSERT_TRUE(spec.barrier.has_value());
  EXPECT_EQ(spec.barrier->to_string(), expected);
  ASSERT_EQ(spec.agent_barriers.size(), 1u);
  EXPECT_EQ(spec.agent_barriers[0].name, "ugv");
  EXPECT_EQ(spec.agent_barriers[0].barrier.to_string(), expected);
}

TEST(SafetySpecErrors, RangesAndPatterns) {
  const std::string past = "alpha: 0.3\nbarrier: {at_least: {states: [s0, 2..9], p: 0.2}}\n";
  expect_error(past, at(past, 2, "2..9"),
               "states: range '2..9' goes past the last state (the model has 5 states: 0..4)");
  const std::string empty = "alpha: 0.3\nbarrier: {at_least: {states: [3..1], p: 0.2}}\n";
  expect_error(empty, at(empty, 2, "3..1"), "states: range '3..1' is empty (FIRST > LAST)");
  const std::string words = "alpha: 0.3\nbarrier: {at_least: {states: [s0..s1], p: 0.2}}\n";
  expect_error(words, at(words, 2, "s0..s1"),
               "states: range 's0..s1' is not FIRST..LAST of state indices");
  const std::string open = "alpha: 0.3\nbarrier: {at_least: {states: [2..], p: 0.2}}\n";
  expect_error(open, at(open, 2, "2.."), "states: range '2..' is not FIRST..LAST");
  const std::string none =
      "alpha: 0.3\nbarrier:\n  at_most:\n    states: [s0, \"u*\"]\n    p: 0.2\n";
  expect_error(none, at(none, 4, "\"u*"), "states: pattern 'u*' matches no state name");
  const std::string huge =
      "alpha: 0.3\nbarrier: {at_least: {states: [0..99999999999999999999999], p: 0.2}}\n";
  expect_error(huge, at(huge, 2, "0.."), "goes past the last state");
}

TEST(SafetySpecErrors, Probability) {
  // From a file, so the error names its path.
  const std::filesystem::path path = testing::project_data_dir() / "spec" / "bad_p.yaml";
  try {
    (void)load_safety_spec(path.string(), model());
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path.string() + ":7:12: error: p: must be in [0, 1], found 1.5");
  }
  const std::string negative = "alpha: 0.3\nbarrier: {at_most: {states: [s0], p: -0.1}}\n";
  expect_error(negative, at(negative, 2, "-0.1"), "p: must be in [0, 1], found -0.1");
  const std::string word = "alpha: 0.3\nbarrier: {at_most: {states: [s0], p: half}}\n";
  expect_error(word, at(word, 2, "half"), "p: expected a number, found 'half'");
}

TEST(SafetySpecErrors, AtomKeys) {
  const std::string extra = "alpha: 0.3\nbarrier: {at_least: {states: [s0], p: 0.2, q: 1}}\n";
  expect_error(extra, at(extra, 2, "q:"), "at_least: unknown key 'q' (expected states and p)");
  const std::string no_p = "alpha: 0.3\nbarrier: {at_most: {states: [s0]}}\n";
  expect_error(no_p, at(no_p, 2, "at_most"), "at_most: missing 'p'");
  const std::string no_states = "alpha: 0.3\nbarrier:\n  at_least: {p: 0.2}\n";
  expect_error(no_states, at(no_states, 3, "at_least"), "at_least: missing 'states'");
  const std::string list = "alpha: 0.3\nbarrier: {at_least: [s0, 0.2]}\n";
  expect_error(list, at(list, 2, "[s0"), "at_least: expected a mapping");
}

TEST(SafetySpecErrors, Operators) {
  const std::string two =
      "alpha: 0.3\nbarrier:\n  at_least: {states: [s0], p: 0.2}\n  at_most: {states: [s1], p: "
      "0.2}\n";
  expect_error(two, at(two, 4, "at_most"),
               "barrier: barrier node has two operators ('at_least' and 'at_most')");
  const std::string empty_all = "alpha: 0.3\nbarrier:\n  all: []\n";
  expect_error(empty_all, at(empty_all, 3, "[]"), "all: needs at least one barrier expression");
  const std::string empty_any = "alpha: 0.3\nbarrier: {any: []}\n";
  expect_error(empty_any, at(empty_any, 2, "[]"), "any: needs at least one barrier expression");
  const std::string any_map = "alpha: 0.3\nbarrier: {any: {at_least: {states: [s0], p: 0.2}}}\n";
  expect_error(any_map, at(any_map, 2, "{at_least"), "any: expected a list of barrier expressions");
  const std::string unknown = "alpha: 0.3\nbarrier:\n  all:\n    - nand: {states: [s0], p: 0.2}\n";
  expect_error(unknown, at(unknown, 4, "nand"), "all: unknown barrier operator 'nand'");
  const std::string not_scalar = "alpha: 0.3\nbarrier: {not: s0}\n";
  expect_error(not_scalar, at(not_scalar, 2, "s0"), "not: expected a barrier expression");
  const std::string list = "alpha: 0.3\nbarrier: [1, 2]\n";
  expect_error(list, at(list, 2, "["), "barrier: expected a barrier expression");
  const std::string empty_map = "alpha: 0.3\nbarrier: {}\n";
  expect_error(empty_map, at(empty_map, 2, "{}"), "barrier: empty barrier expression");
  const std::string null_barrier = "alpha: 0.3\nbarrier:\nfallback: 0\n";
  expect_error(null_barrier, "spec.yaml:2:1", "barrier: missing value");
  const std::string null_p = "alpha: 0.3\nbarrier: {at_least: {states: [s0], p: ~}}\n";
  expect_error(null_p, at(null_p, 2, "p:"), "p: missing value");
}

TEST(SafetySpecErrors, AgentBarriers) {
  const std::string unknown =
      "alpha: 0.3\nbarriers:\n  robot9: {at_least: {states: [s0], p: 0.3}}\n";
  expect_error(unknown, at(unknown, 3, "robot9"),
               "barriers: unknown agent 'robot9' (the model has 2 agents: agent0, agent1)");
  const std::string range = "alpha: 0.3\nbarriers:\n  2: {at_least: {states: [s0], p: 0.3}}\n";
  expect_error(range, at(range, 3, "2:"), "barriers: unknown agent '2'");
  const std::string twice =
      "alpha: 0.3\nbarriers:\n  agent1: {at_least: {states: [s0], p: 0.3}}\n  1: {at_most: "
      "{states: [s0], p: 0.3}}\n";
  expect_error(twice, at(twice, 4, "1:"), "barriers: agent '1' has two barriers");
  const std::string empty = "alpha: 0.3\nbarriers: {}\n";
  expect_error(empty, at(empty, 2, "{}"), "barriers: names no agent");
  const std::string list = "alpha: 0.3\nbarriers: [agent0]\n";
  expect_error(list, at(list, 2, "["), "barriers: expected a mapping");
  const std::string inner = "alpha: 0.3\nbarriers:\n  agent0: {at_least: {states: [s0], p: 3}}\n";
  expect_error(inner, at(inner, 3, "3}"), "p: must be in [0, 1], found 3");
}

TEST(SafetySpecErrors, MalformedYaml) {
  const std::string text = "alpha: 0.3\nbarrier: {at_least: {states: [s0, p: 0.2}\n";
  try {
    (void)parse_safety_spec(text, "spec.yaml", model());
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("spec.yaml:", 0), 0u) << message;
    EXPECT_NE(message.find(": error: malformed YAML: "), std::string::npos) << message;
    EXPECT_GE(e.diagnostic().where.line, 2) << message;
    EXPECT_GE(e.diagnostic().where.column, 1) << message;
  }
  const std::string tab = "alpha: 0.3\n\tbarrier: 1\n";
  try {
    (void)parse_safety_spec(tab, "spec.yaml", model());
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostic().where.line, 2) << e.what();
  }
}

TEST(SafetySpecErrors, MissingFile) {
  try {
    (void)load_safety_spec("/nonexistent/spec.yaml", model());
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind("/nonexistent/spec.yaml: error: cannot open safety spec", 0),
        0u)
        << e.what();
  }
}

TEST(SafetySpecErrors, DeepNestingIsRefused) {
  std::string text = "alpha: 0.3\nbarrier: ";
  for (int i = 0; i < 100; ++i) text += "{not: ";
  text += "{at_least: {states: [s0], p: 0.2}}";
  for (int i = 0; i < 100; ++i) text += "}";
  text += "\n";
  try {
    (void)parse_safety_spec(text, "spec.yaml", model());
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("spec.yaml:2:", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("nested deeper than 64 levels"), std::string::npos)
        << e.what();
  }
}

// ---- resource bounds and quoting (issue 11 item 5; the fuzz_safety_spec target)

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string spec_error(const std::string& text, double seconds = 20.0) {
  const auto start = std::chrono::steady_clock::now();
  try {
    (void)parse_safety_spec(text, "spec.yaml", model());
  } catch (const InputError& e) {
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
    EXPECT_LT(took.count(), seconds) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected an error for:\n" << text.substr(0, 400);
  return {};
}

// Aliases share one node, so the depth limit did not bound the work: the node budget does, an
// alias counted at each use.
TEST(SafetySpecBounds, AnAliasBombIsRefusedByTheNodeBudget) {
  const std::string e =
      spec_error(read_bytes(testing::project_data_dir() / "spec" / "alias_bomb.yaml"));
  EXPECT_EQ(e.rfind("spec.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("error: more than 200000 YAML nodes read (an alias counts at every use)"),
            std::string::npos)
      << e;
}

TEST(SafetySpecBounds, ASecondDocumentIsAnError) {
  EXPECT_EQ(spec_error("alpha: 0.3\n---\nalpha: 0.5\n"),
            "spec.yaml:2:1: error: a second YAML document: a safety spec file holds one (remove "
            "the '---')");
  // A document end marker alone is not a second document.
  EXPECT_DOUBLE_EQ(parse_safety_spec("alpha: 0.25\n...\n", "spec.yaml", model()).alpha0, 0.25);
}

TEST(SafetySpecBounds, DevZeroIsRefusedAtItsFirstByte) {
  try {
    (void)load_safety_spec("/dev/zero", model());
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind("/dev/zero:1:1: error: NUL byte: a safety spec is text", 0), 0u)
        << e.what();
  }
}

TEST(SafetySpecBounds, HugeAndBinaryTokensAreCutAndEscaped) {
  // (yaml-cpp itself refuses a key of more than 1024 characters: "illegal map value".)
  const std::string e = spec_error("alpha: 0.3\nalgorithm: " + std::string(5 << 20, 'k') + "\n");
  EXPECT_EQ(e,
            "spec.yaml:2:12: error: algorithm: expected greedy, per-agent or filter, found "
            "'kkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkk...'");
  const std::string binary = spec_error("alpha: 0.3\nlookahead: a\x01\xff\n");
  EXPECT_EQ(
      binary.rfind(
          "spec.yaml:2:12: error: lookahead: expected predicted, worst_case or paper, found 'a", 0),
      0u)
      << binary;
  EXPECT_EQ(binary.find('\xff'), std::string::npos) << binary;
}

// Found by fuzz_safety_spec: yaml-cpp's own message quoted a byte that is not UTF-8.
TEST(SafetySpecBounds, YamlCppMessagesAreEscaped) {
  const std::string e = spec_error(
      read_bytes(testing::project_data_dir() / "fuzz" / "spec-yaml-message-not-utf8.yaml"));
  EXPECT_NE(e.find("malformed YAML: unknown escape character: \\x80"), std::string::npos) << e;
}

// Found by fuzz_safety_spec: on this input yaml-cpp's LoadAll returns the same document forever.
TEST(SafetySpecBounds, InputThatYamlCppCannotGetPastIsMalformed) {
  const std::string e = spec_error(
      read_bytes(testing::project_data_dir() / "fuzz" / "spec-yaml-loadall-endless.yaml"), 2.0);
  EXPECT_NE(e.find("error: malformed YAML"), std::string::npos) << e;
}

// A list of states is looked up through an index: a scan of the model's names per listed state
// made 190 000 states of a 300 000-state model take 58 s (release); now 1.1 s.
TEST(SafetySpecBounds, ALongStateListAgainstALargeModelIsLinear) {
  constexpr std::size_t kStates = 300'000;
  std::vector<std::string> names(kStates);
  for (std::size_t q = 0; q < kStates; ++q) names[q] = "q" + std::to_string(q);
  ModelBuilder b("large", {AgentSpec{"a", {"stay"}, {"o"}}}, names);
  for (std::size_t q = 0; q < kStates; ++q) b.set_transition(0, q, q, 1.0, {});
  b.set_observation(0, ModelBuilder::kAny, ModelBuilder::kAny, 1.0, {});
  const Mpomdp large = std::move(b).build();
  std::string text = "alpha: 0.3\nbarrier: {at_most: {p: 0.5, states: [";
  for (std::size_t q = kStates - 190'000; q < kStates; ++q) text += names[q] + ", ";
  text += "7]}}\n";  // and one by index
  const auto start = std::chrono::steady_clock::now();
  const SafetySpec spec = parse_safety_spec(text, "spec.yaml", large);
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
  EXPECT_LT(took.count(), 15.0);
  ASSERT_TRUE(spec.barrier.has_value());
  Eigen::VectorXd b0 = Eigen::VectorXd::Zero(kStates);
  b0[7] = 1.0;  // mass on the indexed state only: h = 0.5 − 1
  EXPECT_DOUBLE_EQ(spec.barrier->evaluate(b0), -0.5);
}

}  // namespace
}  // namespace beliefguard
