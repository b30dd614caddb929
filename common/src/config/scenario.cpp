// Scenario files of the grid case study: a strict reader over yaml-cpp. Every value is checked
// where it is read and every error points at FILE:LINE:COL of the offending key or value.
#include "beliefguard/config/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "beliefguard/model/diagnostic.hpp"
#include "yaml_reader.hpp"

namespace beliefguard {
namespace {

// The grid model's limit: 5^12 joint actions, decided by search (never listed).
constexpr std::size_t kMaxRobots = 12;
constexpr int kMaxSide = 512;
constexpr double kMaxRadius = 16.0;
constexpr long long kMaxStepLimit = 1000000;
// A robot's name becomes its process's name on the status and heartbeat topics.
constexpr std::size_t kMaxRobotName = 64;

using config::YamlEntry;
using Entry = YamlEntry;

// A robot as written, before its start symbol is resolved against the map.
struct RobotDraft {
  grid::RobotSpec spec;
  char symbol = '\0';
  YAML::Node symbol_node;
};

class ScenarioReader : public config::YamlReader {
 public:
  ScenarioReader(const std::string& text, const std::string& file)
      : YamlReader(file), text_(text) {}

  GridScenario read(const YAML::Node& root) {
    if (!root.IsMap())
      fail(root,
           "expected a mapping of scenario keys (name, size, map, robots, motion, "
           "position_sensor, priors, world, rewards, safety, mission, planner)");
    GridScenario scenario;
    std::optional<Entry> size_entry, map_entry, robots_entry;
    bool has_safety = false, has_mission = false;
    double move_success = 0.9;
    for (const Entry& e : entries(root, "scenario")) {
      if (e.key == "name") {
        scenario.name = scalar(e.value, "name");
      } else if (e.key == "size") {
        size_entry = e;
      } else if (e.key == "map") {
        map_entry = e;
      } else if (e.key == "robots") {
        robots_entry = e;
      } else if (e.key == "motion") {
        for (const Entry& m : entries(e.value, "motion")) {
          if (m.key == "move_success")
            move_success = probability(m.value, "motion.move_success", Open::kLow);
          else
            unknown(m, "motion", "move_success");
        }
      } else if (e.key == "position_sensor") {
        for (const Entry& m : entries(e.value, "position_sensor")) {
          if (m.key == "accuracy")
            scenario.params.position_accuracy =
                probability(m.value, "position_sensor.accuracy", Open::kLow);
          else
            unknown(m, "position_sensor", "accuracy");
        }
      } else if (e.key == "priors") {
        for (const Entry& m : entries(e.value, "priors")) {
          if (m.key == "habitability")
            scenario.params.habitability_prior =
                probability(m.value, "priors.habitability", Open::kBoth);
          else
            unknown(m, "priors", "habitability");
        }
      } else if (e.key == "world") {
        for (const Entry& m : entries(e.value, "world")) {
          if (m.key == "habitable_fraction")
            scenario.params.world.habitable_fraction =
                probability(m.value, "world.habitable_fraction", Open::kLow);
          else
            unknown(m, "world", "habitable_fraction");
        }
      } else if (e.key == "rewards") {
        read_rewards(e.value, scenario.params.rewards);
      } else if (e.key == "safety") {
        read_safety(e.value, scenario);
        has_safety = true;
      } else if (e.key == "mission") {
        read_mission(e.value, scenario);
        has_mission = true;
      } else if (e.key == "planner") {
        read_planner(e.value, scenario.mission.planner);
      } else {
        unknown(e, "scenario",
                "name, size, map, robots, motion, position_sensor, priors, world, rewards, safety, "
                "mission or planner");
      }
    }
    if (!size_entry) fail(root, "missing required key 'size' ([width, height] of the map)");
    if (!map_entry) fail(root, "missing required key 'map' (the map as ASCII art)");
    if (!robots_entry) fail(root, "missing required key 'robots'");
    // A mission that silently ran on built-in defaults would not be the one its author meant.
    if (!has_safety)
      fail(root,
           "missing required key 'safety' (threshold, alpha, lookahead): a scenario states its "
           "safety threshold");
    if (!has_mission)
      fail(root,
           "missing required key 'mission' (step_limit, fallback): a scenario states its step "
           "limit");

    const auto [width, height] = read_size(size_entry->value);
    std::vector<RobotDraft> robots = read_robots(robots_entry->value);
    const Art art = read_art(map_entry->value, robots);
    if (art.width != width || art.height != height)
      fail(size_entry->value, "size: [" + std::to_string(width) + ", " + std::to_string(height) +
                                  "] does not match the map, which is " +
                                  std::to_string(art.width) + " wide and " +
                                  std::to_string(art.height) + " high");
    scenario.params.map = grid::GridMap(width, height, art.walls, move_success);
    for (RobotDraft& r : robots) {
      const auto found = art.starts.find(r.symbol);
      if (found == art.starts.end())
        fail(r.symbol_node, "start: symbol '" + std::string(1, r.symbol) + "' of robot '" +
                                r.spec.name + "' does not appear in the map");
      r.spec.start = static_cast<grid::Cell>(found->second);
      scenario.params.robots.push_back(std::move(r.spec));
    }
    if (scenario.params.carriers().empty())
      fail(robots_entry->value, "robots: needs at least one robot with role carrier");

    if (fallback_) scenario.mission.fallback = resolve_fallback(scenario.params.robots);
    return scenario;
  }

 private:
  enum class Open { kNone, kLow, kBoth };  // which ends of [0, 1] are excluded

  struct Art {
    int width = 0;
    int height = 0;
    std::vector<bool> walls;
    std::map<char, std::size_t> starts;  // symbol → row-major cell
  };

  [[noreturn]] void unknown(const Entry& e,
                            const std::string& where,
                            const std::string& expected) const {
    fail(e.key_node, where + ": unknown key " + quote(e.key) + " (expected " + expected + ")");
  }

  // Decimal integers only: yaml-cpp would also take 0x1F and 017, which nobody means in a map size.
  long long integer(const YAML::Node& node, const std::string& key) const {
    const std::string text = scalar(node, key);
    const bool digits = !text.empty() && text.size() <= 12 &&
                        std::all_of(text.begin() + (text[0] == '-' ? 1 : 0), text.end(),
                                    [](char c) { return c >= '0' && c <= '9'; }) &&
                        text != "-";
    if (!digits) fail(node, key + ": expected a whole number, found " + quote(text));
    return std::stoll(text);
  }

  double probability(const YAML::Node& node, const std::string& key, Open open) const {
    const double p = number(node, key);
    const bool ok = open == Open::kNone  ? (p >= 0.0 && p <= 1.0)
                    : open == Open::kLow ? (p > 0.0 && p <= 1.0)
                                         : (p > 0.0 && p < 1.0);
    if (!ok) {
      const char* range = open == Open::kNone ? "[0, 1]" : open == Open::kLow ? "(0, 1]" : "(0, 1)";
      fail(node,
           key + ": must be a probability in " + std::string(range) + ", found " + shown(node));
    }
    return p;
  }

  double weight(const YAML::Node& node, const std::string& key) const {
    const double w = number(node, key);
    if (w < 0.0) fail(node, key + ": must be ≥ 0 (it is a weight), found " + shown(node));
    return w;
  }

  std::pair<int, int> read_size(const YAML::Node& node) const {
    if (!node.IsSequence() || node.size() != 2) fail(node, "size: expected [width, height]");
    int side[2] = {0, 0};
    for (std::size_t i = 0; i < 2; ++i) {
      const long long v = integer(node[i], i == 0 ? "size: width" : "size: height");
      if (v < 1 || v > kMaxSide)
        fail(node[i], std::string(i == 0 ? "size: width" : "size: height") + " must be in 1.." +
                          std::to_string(kMaxSide) + ", found " + shown(node[i]));
      side[i] = static_cast<int>(v);
    }
    return {side[0], side[1]};
  }

  void read_rewards(const YAML::Node& node, grid::RewardWeights& w) const {
    for (const Entry& e : entries(node, "rewards")) {
      const std::string key = "rewards." + e.key;
      if (e.key == "habitability_information")
        w.habitability_information = weight(e.value, key);
      else if (e.key == "sample_information")
        w.sample_information = weight(e.value, key);
      else if (e.key == "carrier_sample")
        w.carrier_sample = weight(e.value, key);
      else if (e.key == "carrier_progress")
        w.carrier_progress = weight(e.value, key);
      else if (e.key == "carrier_danger")
        w.carrier_danger = weight(e.value, key);
      else
        unknown(e, "rewards",
                "habitability_information, sample_information, carrier_sample, carrier_progress "
                "or carrier_danger");
    }
  }

  void read_planner(const YAML::Node& node, grid::NominalPlannerOptions& o) const {
    for (const Entry& e : entries(node, "planner")) {
      const std::string key = "planner." + e.key;
      if (e.key == "passable_probability") {
        o.passable_probability = probability(e.value, key, Open::kNone);
      } else if (e.key == "sample_confidence") {
        o.sample_confidence = probability(e.value, key, Open::kNone);
      } else if (e.key == "distance_cost") {
        o.distance_cost = weight(e.value, key);
      } else if (e.key == "known_margin") {
        o.known_margin = number(e.value, key);
        if (!(o.known_margin >= 0.0 && o.known_margin < 0.5))
          fail(e.value, key + ": must be in [0, 0.5), found " + shown(e.value));
      } else {
        unknown(e, "planner",
                "passable_probability, sample_confidence, distance_cost or known_margin");
      }
    }
  }

  void read_safety(const YAML::Node& node, GridScenario& s) const {
    for (const Entry& e : entries(node, "safety")) {
      if (e.key == "threshold") {
        s.params.safety_threshold = probability(e.value, "safety.threshold", Open::kBoth);
      } else if (e.key == "alpha") {
        const double alpha = number(e.value, "safety.alpha");
        if (!(alpha > 0.0 && alpha < 1.0))
          fail(e.value,
               "safety.alpha: must be in (0, 1) (α(r) = alpha·r), found " + shown(e.value));
        s.mission.alpha0 = alpha;
      } else if (e.key == "lookahead") {
        const std::optional<Lookahead> l =
            lookahead_from_string(scalar(e.value, "safety.lookahead"));
        if (!l)
          fail(e.value, "safety.lookahead: expected predicted, worst_case or paper, found " +
                            quote(e.value.Scalar()));
        s.mission.lookahead = *l;
      } else if (e.key == "worst_case_joint_robots") {
        const long long n = integer(e.value, "safety.worst_case_joint_robots");
        if (n < 1 || n > static_cast<long long>(kMaxRobots))
          fail(e.value, "safety.worst_case_joint_robots: expected 1 to " +
                            std::to_string(kMaxRobots) + ", found " + shown(e.value));
        s.mission.worst_case_joint_robots = static_cast<std::size_t>(n);
      } else {
        unknown(e, "safety", "threshold, alpha, lookahead or worst_case_joint_robots");
      }
    }
  }

  void read_mission(const YAML::Node& node, GridScenario& s) {
    for (const Entry& e : entries(node, "mission")) {
      if (e.key == "step_limit") {
        const long long n = integer(e.value, "mission.step_limit");
        if (n < 1 || n > kMaxStepLimit)
          fail(e.value, "mission.step_limit: must be in 1.." + std::to_string(kMaxStepLimit) +
                            ", found " + shown(e.value));
        s.mission.step_limit = static_cast<std::size_t>(n);
      } else if (e.key == "fallback") {
        (void)scalar(e.value, "mission.fallback");
        fallback_ = e.value;  // resolved once the robots are known
      } else {
        unknown(e, "mission", "step_limit or fallback");
      }
    }
  }

  // "stay,stay,stay": one move name per robot, in robot order.
  std::size_t resolve_fallback(const std::vector<grid::RobotSpec>& robots) const {
    const std::string text = fallback_->Scalar();
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(text);
    while (std::getline(in, part, ',')) {
      part.erase(0, part.find_first_not_of(" \t"));
      part.erase(part.find_last_not_of(" \t") + 1);
      parts.push_back(part);
    }
    if (!text.empty() && text.back() == ',') parts.emplace_back();
    if (parts.size() != robots.size())
      fail(*fallback_, "mission.fallback: expected one move per robot (" +
                           std::to_string(robots.size()) + ", comma-separated, e.g. " +
                           example_fallback(robots.size()) + "), found " + quote(text));
    std::size_t joint = 0;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      std::optional<std::size_t> move;
      for (std::size_t m = 0; m < grid::kNumMoves; ++m)
        if (parts[i] == grid::to_string(static_cast<grid::Move>(m))) move = m;
      if (!move)
        fail(*fallback_, "mission.fallback: unknown move " + quote(parts[i]) + " for robot '" +
                             robots[i].name + "' (expected stay, north, south, east or west)");
      joint = joint * grid::kNumMoves + *move;  // first robot most significant
    }
    return joint;
  }

  static std::string example_fallback(std::size_t n) {
    std::string out;
    for (std::size_t i = 0; i < n; ++i) out += i == 0 ? "stay" : ",stay";
    return out;
  }

  std::vector<RobotDraft> read_robots(const YAML::Node& node) const {
    if (!node.IsSequence()) fail(node, "robots: expected a list of robots");
    if (node.size() == 0) fail(node, "robots: needs at least one robot");
    if (node.size() > kMaxRobots)
      fail(node, "robots: at most " + std::to_string(kMaxRobots) +
                     " robots (5^robots joint actions), found " + std::to_string(node.size()));
    std::vector<RobotDraft> out;
    for (const YAML::Node& item : node) {
      RobotDraft r;
      bool has_name = false, has_role = false, has_start = false;
      for (const Entry& e : entries(item, "robots")) {
        if (e.key == "name") {
          r.spec.name = scalar(e.value, "robots.name");
          const bool ok =
              !r.spec.name.empty() && r.spec.name.size() <= kMaxRobotName &&
              std::all_of(r.spec.name.begin(), r.spec.name.end(), [](char c) {
                return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
              });
          if (!ok)
            fail(e.value, "robots.name: expected letters, digits, '_' or '-' (at most " +
                              std::to_string(kMaxRobotName) + "), found " + quote(r.spec.name));
          for (const RobotDraft& seen : out)
            if (seen.spec.name == r.spec.name)
              fail(e.value, "robots.name: duplicate robot name '" + r.spec.name + "'");
          has_name = true;
        } else if (e.key == "role") {
          const std::string role = scalar(e.value, "robots.role");
          if (role == "scout")
            r.spec.role = grid::RobotRole::kScout;
          else if (role == "carrier")
            r.spec.role = grid::RobotRole::kCarrier;
          else
            fail(e.value, "robots.role: expected scout or carrier, found " + quote(role));
          has_role = true;
        } else if (e.key == "start") {
          const std::string s = scalar(e.value, "robots.start");
          if (s.size() != 1 || !std::isalpha(static_cast<unsigned char>(s[0])))
            fail(e.value,
                 "robots.start: expected one letter (the robot's symbol in the map), found " +
                     quote(s));
          for (const RobotDraft& seen : out)
            if (seen.symbol == s[0])
              fail(e.value, "robots.start: symbol '" + s + "' is already robot '" + seen.spec.name +
                                "''s start");
          r.symbol = s[0];
          r.symbol_node = e.value;
          has_start = true;
        } else if (e.key == "sensors") {
          read_sensors(e.value, r.spec);
        } else {
          unknown(e, "robots", "name, role, start or sensors");
        }
      }
      if (!has_name) fail(item, "robots: missing 'name'");
      if (!has_role)
        fail(item, "robots: robot '" + r.spec.name + "' is missing 'role' (scout or carrier)");
      if (!has_start)
        fail(item, "robots: robot '" + r.spec.name + "' is missing 'start' (its map symbol)");
      out.push_back(std::move(r));
    }
    return out;
  }

  void read_sensors(const YAML::Node& node, grid::RobotSpec& robot) const {
    for (const Entry& e : entries(node, "sensors")) {
      if (e.key == "sample") {
        grid::SampleSensor s;
        bool radius = false, hit = false, false_alarm = false;
        for (const Entry& f : entries(e.value, "sensors.sample")) {
          if (f.key == "radius") {
            s.radius = read_radius(f.value, "sensors.sample.radius");
            radius = true;
          } else if (f.key == "hit") {
            s.hit = probability(f.value, "sensors.sample.hit", Open::kNone);
            hit = true;
          } else if (f.key == "false_alarm") {
            s.false_alarm = probability(f.value, "sensors.sample.false_alarm", Open::kNone);
            false_alarm = true;
            if (hit && !(s.false_alarm < s.hit))
              fail(f.value, "sensors.sample.false_alarm: must be below hit (" + format(s.hit) +
                                ") or the sensor tells nothing, found " + shown(f.value));
          } else {
            unknown(f, "sensors.sample", "radius, hit or false_alarm");
          }
        }
        if (!radius || !hit || !false_alarm)
          fail(e.key_node, std::string("sensors.sample: missing '") +
                               (!radius ? "radius"
                                : !hit  ? "hit"
                                        : "false_alarm") +
                               "'");
        if (!(s.false_alarm < s.hit))
          fail(e.key_node,
               "sensors.sample: false_alarm must be below hit or the sensor tells nothing");
        robot.sample_sensor = s;
      } else if (e.key == "habitability") {
        grid::HabitabilitySensor s;
        bool radius = false, accuracy = false;
        for (const Entry& f : entries(e.value, "sensors.habitability")) {
          if (f.key == "radius") {
            s.radius = read_radius(f.value, "sensors.habitability.radius");
            radius = true;
          } else if (f.key == "accuracy") {
            s.accuracy = number(f.value, "sensors.habitability.accuracy");
            if (!(s.accuracy > 0.5 && s.accuracy <= 1.0))
              fail(f.value,
                   "sensors.habitability.accuracy: must be in (0.5, 1] (at 0.5 the reading "
                   "tells nothing), found " +
                       shown(f.value));
            accuracy = true;
          } else {
            unknown(f, "sensors.habitability", "radius or accuracy");
          }
        }
        if (!radius || !accuracy)
          fail(e.key_node, std::string("sensors.habitability: missing '") +
                               (!radius ? "radius" : "accuracy") + "'");
        robot.habitability_sensor = s;
      } else {
        unknown(e, "sensors", "sample or habitability");
      }
    }
  }

  double read_radius(const YAML::Node& node, const std::string& key) const {
    const double r = number(node, key);
    if (r < 0.0 || r > kMaxRadius)
      fail(node, key + ": must be in [0, " + format(kMaxRadius) + "] cells, found " + shown(node));
    return r;
  }

  static std::string format(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }

  // The art is either a block scalar (`map: |`) or a list of row strings. For a block scalar,
  // yaml-cpp marks the indicator only, so the rows are located in the raw text to point errors at
  // the very character.
  Art read_art(const YAML::Node& node, const std::vector<RobotDraft>& robots) const {
    std::vector<std::string> rows;
    // (line, column) of each row's first character, 1-based; (0, 0) when unknown.
    std::vector<SourceLocation> origin;
    if (node.IsSequence()) {
      if (node.size() == 0) fail(node, "map: needs at least one row");
      for (const YAML::Node& row : items(node)) {
        rows.push_back(scalar(row, "map"));
        const YAML::Mark m = row.Mark();
        // A quoted row starts one column after its quote.
        const bool quoted = m.pos >= 0 && static_cast<std::size_t>(m.pos) < text_.size() &&
                            (text_[static_cast<std::size_t>(m.pos)] == '"' ||
                             text_[static_cast<std::size_t>(m.pos)] == '\'');
        origin.push_back({m.line + 1, m.column + 1 + (quoted ? 1 : 0)});
      }
    } else if (node.IsScalar()) {
      std::string art = node.Scalar();
      while (!art.empty() && art.back() == '\n') art.pop_back();
      std::istringstream in(art);
      for (std::string row; std::getline(in, row);) {
        if (!row.empty() && row.back() == '\r') row.pop_back();
        rows.push_back(row);
      }
      if (rows.empty()) fail(node, "map: empty (expected the map as ASCII art)");
      origin = locate_block_rows(node, rows);
    } else {
      fail(node, "map: expected the map as ASCII art (a `|` block or a list of rows)");
    }

    auto fail_at = [&](std::size_t row, std::size_t col, const std::string& message) {
      if (origin[row].line > 0)
        throw_input_error(file_, {origin[row].line, origin[row].column + static_cast<int>(col)},
                          message);
      fail(node, message);
    };

    Art art;
    art.height = static_cast<int>(rows.size());
    art.width = static_cast<int>(rows.front().size());
    if (art.width == 0) fail_at(0, 0, "map: row 1 is empty");
    if (art.height > kMaxSide || art.width > kMaxSide)
      fail(node, "map: at most " + std::to_string(kMaxSide) + " cells on a side");
    art.walls.assign(rows.size() * rows.front().size(), false);
    std::map<char, std::pair<std::size_t, std::size_t>> seen_at;
    std::size_t free_cells = 0;
    for (std::size_t y = 0; y < rows.size(); ++y) {
      if (rows[y].size() != rows.front().size())
        fail_at(y, std::min(rows[y].size(), rows.front().size()),
                "map: row " + std::to_string(y + 1) + " is " + std::to_string(rows[y].size()) +
                    " characters wide, row 1 is " + std::to_string(rows.front().size()) +
                    " (every row must be as wide as the map)");
      for (std::size_t x = 0; x < rows[y].size(); ++x) {
        const char c = rows[y][x];
        const std::size_t cell = y * rows.front().size() + x;
        if (c == '#') {
          art.walls[cell] = true;
          continue;
        }
        ++free_cells;
        if (c == '.') continue;
        const bool is_start = std::any_of(robots.begin(), robots.end(),
                                          [c](const RobotDraft& r) { return r.symbol == c; });
        if (!is_start) {
          const std::string shown = std::isprint(static_cast<unsigned char>(c))
                                        ? std::string("'") + c + "'"
                                        : "byte " + std::to_string(static_cast<unsigned char>(c));
          fail_at(y, x,
                  "map: unexpected " + shown +
                      " (expected '#' wall, '.' free or a robot's start letter: " +
                      start_letters(robots) + ")");
        }
        if (const auto it = seen_at.find(c); it != seen_at.end())
          fail_at(y, x,
                  std::string("map: start letter '") + c + "' appears twice (first in row " +
                      std::to_string(it->second.first + 1) + ", column " +
                      std::to_string(it->second.second + 1) + ")");
        seen_at[c] = {y, x};
        art.starts[c] = cell;
      }
    }
    if (free_cells == 0) fail(node, "map: has no free cell");
    return art;
  }

  static std::string start_letters(const std::vector<RobotDraft>& robots) {
    std::string out;
    for (const RobotDraft& r : robots) {
      if (!out.empty()) out += ", ";
      out += std::string(1, r.symbol) + " = " + r.spec.name;
    }
    return out.empty() ? "none" : out;
  }

  // The rows of a literal block follow the indicator's line; their indentation is the first
  // row's. When the raw text does not match (a folded or quoted scalar), locations are unknown.
  std::vector<SourceLocation> locate_block_rows(const YAML::Node& node,
                                                const std::vector<std::string>& rows) const {
    std::vector<SourceLocation> unknown_rows(rows.size(), SourceLocation{0, 0});
    const YAML::Mark m = node.Mark();
    if (m.pos < 0 || static_cast<std::size_t>(m.pos) >= text_.size()) return unknown_rows;
    if (text_[static_cast<std::size_t>(m.pos)] != '|') return unknown_rows;
    std::vector<std::string> lines;
    {
      std::istringstream in(text_);
      for (std::string line; std::getline(in, line);) lines.push_back(line);
    }
    std::vector<SourceLocation> out;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const std::size_t index = static_cast<std::size_t>(m.line) + 1 + r;
      if (index >= lines.size()) return unknown_rows;
      std::string line = lines[index];
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (rows[r].empty() || line.size() < rows[r].size() ||
          line.compare(line.size() - rows[r].size(), rows[r].size(), rows[r]) != 0)
        return unknown_rows;
      out.push_back(
          {static_cast<int>(index) + 1, static_cast<int>(line.size() - rows[r].size()) + 1});
    }
    return out;
  }

  const std::string& text_;
  std::optional<YAML::Node> fallback_;
};

}  // namespace

GridScenario parse_scenario(const std::string& text, const std::string& file) {
  const YAML::Node root = config::load_one_document(text, file, "scenario");
  GridScenario scenario = ScenarioReader(text, file).read(root);
  // The model re-validates on construction; anything it still refuses is a scenario error too.
  try {
    (void)grid::GridModel(scenario.params);
  } catch (const std::invalid_argument& e) {
    throw_input_error(file, {}, std::string("invalid scenario: ") + e.what());
  }
  return scenario;
}

GridScenario load_scenario(const std::string& path) {
  return parse_scenario(config::read_yaml_file(path, "scenario"), path);
}

}  // namespace beliefguard
