// Tests for scenario files: the shipped scenarios parse to docs/design.md §2's defaults, and every
// bad value is an InputError at FILE:LINE:COL of the key or value, naming the key.
#include "beliefguard/config/scenario.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "beliefguard/model/diagnostic.hpp"

namespace beliefguard {
namespace {

const std::filesystem::path kScenarios =
    std::filesystem::path(BELIEFGUARD_TEST_DATA_DIR).parent_path().parent_path() / "deploy" /
    "scenarios";

const std::string kValid = R"(name: tiny
size: [5, 4]
map: |
  #####
  #US.#
  #F..#
  #####
robots:
  - name: uav
    role: scout
    start: U
    sensors:
      sample: {radius: 2, hit: 0.9, false_alarm: 0.05}
  - name: flipper
    role: scout
    start: F
    sensors:
      habitability: {radius: 1, accuracy: 0.95}
  - name: segway
    role: carrier
    start: S
motion:
  move_success: 0.9
safety:
  threshold: 0.95
  alpha: 0.3
  lookahead: worst_case
mission:
  step_limit: 50
  fallback: stay,stay,stay
)";

// Replaces the first `from` in kValid by `to` (the test fails if it is absent).
std::string with(const std::string& from, const std::string& to, std::string text = kValid) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the scenario";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// "s.yaml:LINE:COL" where COL is where `token` first appears on that line (1-based).
std::string at(const std::string& text, int line, const std::string& token) {
  std::size_t begin = 0;
  for (int i = 1; i < line; ++i) begin = text.find('\n', begin) + 1;
  const std::string line_text = text.substr(begin, text.find('\n', begin) - begin);
  const std::size_t col = line_text.find(token);
  EXPECT_NE(col, std::string::npos) << "test bug: '" << token << "' not on line " << line;
  return "s.yaml:" + std::to_string(line) + ":" + std::to_string(col + 1);
}

// Where `token` first appears on `line` of the text under test.
struct At {
  int line;
  std::string token;
};

void expect_error(const std::string& text, const std::string& where, const std::string& what) {
  try {
    (void)parse_scenario(text, "s.yaml");
    ADD_FAILURE() << "expected an error for:\n" << text;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(where + ": error: ", 0), 0u) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  }
}

void expect_error(const std::string& text, const At& where, const std::string& what) {
  expect_error(text, at(text, where.line, where.token), what);
}

TEST(Scenario, TheSmallExampleParses) {
  const GridScenario s = parse_scenario(kValid, "s.yaml");
  EXPECT_EQ(s.name, "tiny");
  const grid::GridMap& map = s.params.map;
  EXPECT_EQ(map.width(), 5);
  EXPECT_EQ(map.height(), 4);
  EXPECT_TRUE(map.is_wall(map.cell(0, 0)));
  EXPECT_FALSE(map.is_wall(map.cell(3, 1)));
  ASSERT_EQ(s.params.robots.size(), 3u);
  EXPECT_EQ(s.params.robots[0].start, map.cell(1, 1));
  EXPECT_EQ(s.params.robots[1].start, map.cell(1, 2));
  EXPECT_EQ(s.params.robots[2].start, map.cell(2, 1));
  EXPECT_EQ(s.params.robots[2].role, grid::RobotRole::kCarrier);
  EXPECT_FALSE(s.params.robots[0].habitability_sensor.has_value());
  ASSERT_TRUE(s.params.robots[0].sample_sensor.has_value());
  EXPECT_DOUBLE_EQ(s.params.robots[0].sample_sensor->false_alarm, 0.05);
  EXPECT_FALSE(s.params.robots[2].sample_sensor || s.params.robots[2].habitability_sensor);
  EXPECT_EQ(s.mission.lookahead, Lookahead::kWorstCase);
  EXPECT_EQ(s.mission.step_limit, 50u);
  ASSERT_TRUE(s.mission.fallback.has_value());
  EXPECT_EQ(*s.mission.fallback, 0u);
  // Left out: docs/design.md §2's values.
  EXPECT_DOUBLE_EQ(s.params.position_accuracy, 0.8);
  EXPECT_DOUBLE_EQ(s.params.habitability_prior, 0.5);
}

TEST(Scenario, FallbackIsMixedRadixFirstRobotMostSignificant) {
  const GridScenario s =
      parse_scenario(with("fallback: stay,stay,stay", "fallback: north, stay ,west"), "s.yaml");
  // north = 1, west = 4: (1·5 + 0)·5 + 4.
  EXPECT_EQ(s.mission.fallback, std::optional<std::size_t>(29));
}

TEST(Scenario, MapAsAListOfRows) {
  const std::string text =
      with("map: |\n  #####\n  #US.#\n  #F..#\n  #####\n",
           "map:\n  - \"#####\"\n  - \"#US.#\"\n  - \"#F..#\"\n  - \"#####\"\n");
  const GridScenario s = parse_scenario(text, "s.yaml");
  EXPECT_EQ(s.params.robots[2].start, s.params.map.cell(2, 1));
  expect_error(with("\"#F..#\"", "\"#F.x#\"", text), At{6, "x#"}, "unexpected 'x'");
}

TEST(Scenario, ShippedScenariosMatchDesignDefaults) {
  const GridScenario s = load_scenario((kScenarios / "subt-12x12.yaml").string());
  EXPECT_EQ(s.params.map.width(), 12);
  ASSERT_EQ(s.params.robots.size(), 3u);
  const grid::RobotSpec& uav = s.params.robots[0];
  const grid::RobotSpec& flipper = s.params.robots[1];
  const grid::RobotSpec& segway = s.params.robots[2];
  EXPECT_EQ(uav.name, "uav");
  EXPECT_DOUBLE_EQ(uav.sample_sensor->radius, 2.0);
  EXPECT_DOUBLE_EQ(uav.sample_sensor->hit, 0.9);
  EXPECT_DOUBLE_EQ(uav.sample_sensor->false_alarm, 0.05);
  EXPECT_DOUBLE_EQ(uav.habitability_sensor->radius, 2.0);
  EXPECT_DOUBLE_EQ(uav.habitability_sensor->accuracy, 0.65);
  EXPECT_DOUBLE_EQ(flipper.habitability_sensor->radius, 1.0);
  EXPECT_DOUBLE_EQ(flipper.habitability_sensor->accuracy, 0.95);
  EXPECT_DOUBLE_EQ(flipper.sample_sensor->radius, 1.0);
  EXPECT_DOUBLE_EQ(flipper.sample_sensor->hit, 0.6);
  EXPECT_DOUBLE_EQ(flipper.sample_sensor->false_alarm, 0.1);
  EXPECT_EQ(segway.role, grid::RobotRole::kCarrier);
  EXPECT_FALSE(segway.sample_sensor || segway.habitability_sensor);
  EXPECT_DOUBLE_EQ(s.params.map.move_success(), 0.9);
  EXPECT_DOUBLE_EQ(s.params.position_accuracy, 0.8);
  EXPECT_DOUBLE_EQ(s.params.habitability_prior, 0.5);
  EXPECT_DOUBLE_EQ(s.params.safety_threshold, 0.95);
  EXPECT_EQ(s.mission.fallback, std::optional<std::size_t>(0));

  const GridScenario big = load_scenario((kScenarios / "subt-32x32.yaml").string());
  EXPECT_EQ(big.params.map.width(), 32);
  EXPECT_EQ(big.params.map.height(), 32);

  const GridScenario two = load_scenario((kScenarios / "subt-two-segways.yaml").string());
  EXPECT_EQ(two.params.carriers().size(), 2u);
  EXPECT_EQ(two.mission.fallback, std::optional<std::size_t>(0));
}

TEST(Scenario, FileErrors) {
  try {
    (void)load_scenario("/nonexistent/x.yaml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.yaml: error: cannot open scenario"),
              std::string::npos)
        << e.what();
  }
  expect_error("size: [1, 2\n", "s.yaml:2:1", "malformed YAML");
  expect_error("- 1\n- 2\n", "s.yaml:1:1", "expected a mapping of scenario keys");
}

TEST(Scenario, MissingKeys) {
  expect_error(with("size: [5, 4]\n", ""), "s.yaml:1:1", "missing required key 'size'");
  expect_error("size: [1, 1]\nrobots: []\n", "s.yaml:1:1", "missing required key 'map'");
  expect_error(with("  - name: uav\n", "  - nam: uav\n"), At{9, "nam"}, "unknown key 'nam'");
  expect_error(with("    role: carrier\n", ""), At{19, "name"}, "missing 'role'");
  expect_error(with("    start: U\n", ""), At{9, "name"}, "missing 'start'");
  expect_error(with("hit: 0.9, ", ""), At{13, "sample"}, "sensors.sample: missing 'hit'");
  expect_error(with("motion:\n  move_success: 0.9\n", "motion:\n  move_success:\n"),
               At{23, "move_success"}, "move_success: missing value");
}

TEST(Scenario, UnknownAndDuplicateKeys) {
  expect_error(with("motion:", "motoin:"), At{22, "motoin"}, "unknown key 'motoin'");
  expect_error(with("  move_success: 0.9", "  move_succes: 0.9"), At{23, "move_succes"},
               "motion: unknown key 'move_succes' (expected move_success)");
  expect_error(with("lookahead: worst_case", "lookahead: worst_case\n  alpha: 0.2"),
               At{28, "alpha"}, "duplicate key 'alpha'");
  expect_error(with("radius: 1, accuracy", "radius: 1, range: 3, accuracy"), At{18, "range"},
               "sensors.habitability: unknown key 'range'");
  expect_error(with("      habitability: {", "      smell: {"), At{18, "smell"},
               "sensors: unknown key 'smell'");
}

TEST(Scenario, BadValues) {
  expect_error(with("move_success: 0.9", "move_success: 1.5"), At{23, "1.5"},
               "motion.move_success: must be a probability in (0, 1], found 1.5");
  expect_error(with("move_success: 0.9", "move_success: fast"), At{23, "fast"},
               "motion.move_success: expected a number, found 'fast'");
  expect_error(with("move_success: 0.9", "move_success: .nan"), At{23, ".nan"},
               "expected a finite number");
  expect_error(with("threshold: 0.95", "threshold: 1"), At{25, "1"},
               "safety.threshold: must be a probability in (0, 1)");
  expect_error(with("alpha: 0.3", "alpha: 1"), At{26, "1"}, "safety.alpha: must be in (0, 1)");
  expect_error(with("lookahead: worst_case", "lookahead: pessimistic"), At{27, "pessimistic"},
               "safety.lookahead: expected predicted, worst_case or paper, found 'pessimistic'");
  expect_error(with("step_limit: 50", "step_limit: 0"), At{29, "0"},
               "mission.step_limit: must be in 1..");
  expect_error(with("step_limit: 50", "step_limit: 2.5"), At{29, "2.5"},
               "mission.step_limit: expected a whole number, found '2.5'");
  expect_error(with("hit: 0.9", "hit: 1.2"), At{13, "1.2"},
               "sensors.sample.hit: must be a probability");
  expect_error(with("false_alarm: 0.05", "false_alarm: 0.95"), At{13, "0.95"},
               "sensors.sample.false_alarm: must be below hit");
  expect_error(with("accuracy: 0.95", "accuracy: 0.4"), At{18, "0.4"},
               "sensors.habitability.accuracy: must be in (0.5, 1]");
  expect_error(with("radius: 2", "radius: -1"), At{13, "-1"},
               "sensors.sample.radius: must be in [0, 16]");
  expect_error(with("role: carrier", "role: porter"), At{20, "porter"},
               "robots.role: expected scout or carrier, found 'porter'");
  expect_error(with("role: carrier", "role: scout"), At{9, "-"},
               "needs at least one robot with role carrier");
  expect_error(with("name: flipper", "name: uav"), At{14, "uav"}, "duplicate robot name 'uav'");
  expect_error(with("name: flipper", "name: \"flip per\""), At{14, "\"flip"},
               "robots.name: expected letters");
  expect_error(with("start: F", "start: FF"), At{16, "FF"}, "robots.start: expected one letter");
  expect_error(with("start: F", "start: U"), At{16, "U"},
               "symbol 'U' is already robot 'uav''s start");
  expect_error(
      with("rewards", "rewards", with("motion:", "rewards:\n  carrier_danger: -1\nmotion:")),
      "s.yaml:23:19", "rewards.carrier_danger: must be ≥ 0");
  expect_error(with("motion:", "planner:\n  sample_confidence: 2\nmotion:"), "s.yaml:23:22",
               "planner.sample_confidence: must be a probability in [0, 1]");
}

TEST(Scenario, FallbackErrors) {
  expect_error(
      with("fallback: stay,stay,stay", "fallback: stay,stay"), At{30, "stay"},
      "mission.fallback: expected one move per robot (3, comma-separated, e.g. stay,stay,stay), "
      "found 'stay,stay'");
  expect_error(with("fallback: stay,stay,stay", "fallback: stay,jump,stay"), At{30, "stay"},
               "mission.fallback: unknown move 'jump' for robot 'flipper'");
  expect_error(with("fallback: stay,stay,stay", "fallback: [stay, stay, stay]"), At{30, "["},
               "mission.fallback: expected a single value");
}

TEST(Scenario, MapErrorsPointAtTheCharacter) {
  expect_error(with("#F..#", "#F.x#"), At{6, "x"}, "map: unexpected 'x'");
  expect_error(with("#F..#", "#F...#"), "s.yaml:6:8",
               "map: row 3 is 6 characters wide, row 1 is 5");
  expect_error(with("#F..#", "#F.#"), "s.yaml:6:7", "map: row 3 is 4 characters wide");
  expect_error(with("#F..#", "#FS.#"), At{6, "S"}, "map: start letter 'S' appears twice");
  expect_error(with("#F..#", "#...#"), At{16, "F"},
               "symbol 'F' of robot 'flipper' does not appear in the map");
  expect_error(with("size: [5, 4]", "size: [5, 5]"), At{2, "["},
               "size: [5, 5] does not match the map, which is 5 wide and 4 high");
  expect_error(with("size: [5, 4]", "size: [5, x]"), At{2, "x"},
               "size: height: expected a whole number");
  expect_error(with("size: [5, 4]", "size: [5]"), At{2, "["}, "size: expected [width, height]");
  expect_error(with("size: [5, 4]", "size: [0, 4]"), At{2, "0"}, "size: width must be in 1..512");
  expect_error(with("map: |", "map: {a: 1}"), At{3, "{"}, "map: expected the map as ASCII art");
}

// ---- resource bounds and quoting (issue 11 item 5; the fuzz_scenario target)

std::string fuzz_input(const std::string& name) {
  std::ifstream in(std::filesystem::path(BELIEFGUARD_TEST_DATA_DIR) / "fuzz" / name,
                   std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A scenario without safety: or mission: ran on built-in defaults without a word.
TEST(ScenarioBounds, SafetyAndMissionAreRequired) {
  const std::string no_safety =
      with("safety:\n  threshold: 0.95\n  alpha: 0.3\n  lookahead: worst_case\n", "");
  expect_error(no_safety, "s.yaml:1:1", "missing required key 'safety'");
  const std::string no_mission =
      with("mission:\n  step_limit: 50\n  fallback: stay,stay,stay\n", "");
  expect_error(no_mission, "s.yaml:1:1", "missing required key 'mission'");
}

TEST(ScenarioBounds, ASecondDocumentIsAnError) {
  expect_error(kValid + "---\nname: other\n", "s.yaml:31:1",
               "a second YAML document: a scenario file holds one");
}

TEST(ScenarioBounds, DevZeroIsRefusedAtItsFirstByte) {
  try {
    (void)load_scenario("/dev/zero");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/dev/zero:1:1: error: NUL byte: a scenario is text", 0),
              0u)
        << e.what();
  }
}

TEST(ScenarioBounds, HugeTokensAreCut) {
  const std::string text = with("lookahead: worst_case", "lookahead: " + std::string(5 << 20, 'z'));
  try {
    (void)parse_scenario(text, "s.yaml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "s.yaml:27:14: error: safety.lookahead: expected predicted, worst_case or paper, "
              "found 'zzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzz...'");
  }
  // A robot's name becomes a process name on the wire: it is bounded too.
  expect_error(with("name: uav", "name: " + std::string(65, 'u')), At{9, "uuu"},
               "robots.name: expected letters, digits, '_' or '-' (at most 64)");
}

// Found by fuzz_scenario: yaml-cpp's message quoted a byte that is not UTF-8; and an input on
// which yaml-cpp's LoadAll returns the same document forever.
TEST(ScenarioBounds, FuzzFindings) {
  expect_error(fuzz_input("scenario-yaml-message-not-utf8.yaml"), "s.yaml:7:18",
               "malformed YAML: unknown escape character: \\x80");
  try {
    (void)parse_scenario(fuzz_input("scenario-yaml-loadall-endless.yaml"), "s.yaml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("error: malformed YAML"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace beliefguard
