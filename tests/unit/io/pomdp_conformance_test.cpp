// The `.pomdp` parser against every real problem file in ../shared/data/pomdp (read in place:
// their licences keep them out of the project) and against rewards computed by
// pomdp-solve/AI-Toolbox.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "beliefguard/io/model_loader.hpp"
#include "test_paths.hpp"

namespace beliefguard {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return std::move(buffer).str();
}

LoadedModel load(const fs::path& path) { return parse_pomdp(read_text(path), path.string()); }

/// The first `"key": [numbers]` array in a JSON text (the test target does not link a JSON library,
/// and these reference files are flat enough for this).
std::vector<double> first_number_array(const std::string& json, const std::string& key) {
  std::vector<double> out;
  const std::size_t at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return out;
  std::size_t pos = json.find('[', at);
  const std::size_t end = json.find(']', pos);
  if (pos == std::string::npos || end == std::string::npos) return out;
  ++pos;
  while (pos < end) {
    char* stop = nullptr;
    const double v = std::strtod(json.c_str() + pos, &stop);
    if (stop == json.c_str() + pos) break;
    out.push_back(v);
    pos = static_cast<std::size_t>(stop - json.c_str());
    while (pos < end && (json[pos] == ',' || json[pos] == ' ' || json[pos] == '\n')) ++pos;
  }
  return out;
}

struct ExpectedWarning {
  int line;
  std::string phrase;
};

// Files outside this table must load without warnings.
const std::map<std::string, std::vector<ExpectedWarning>>& expected_warnings() {
  static const std::map<std::string, std::vector<ExpectedWarning>> table = {
      {"ejs4.POMDP", {{3, "values: rewards"}, {8, "no 'discount:'"}}},
      {"ejs5.POMDP", {{3, "values: rewards"}, {8, "no 'discount:'"}}},
      {"ejs6.POMDP", {{3, "values: rewards"}, {8, "no 'discount:'"}}},
      {"light_maze.POMDP", {{10, "lists 2 states"}}},
  };
  return table;
}

TEST(PomdpConformance, EverySharedFileLoadsExceptEjs7) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  std::size_t loaded = 0;
  bool saw_ejs7 = false;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(dir / "pomdp")) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    SCOPED_TRACE(entry.path().string());
    if (name == "ejs7.POMDP") {
      saw_ejs7 = true;
      // Line 22 is `0.4 0.7`: O(q'=1, a=1, ·) sums to 1.1.
      try {
        load(entry.path());
        ADD_FAILURE() << "ejs7 loaded, but an observation row sums to 1.1";
      } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("ejs7.POMDP:22:"), std::string::npos) << what;
        EXPECT_NE(what.find("O row for action '1', successor state '1' sums to 1.1"),
                  std::string::npos)
            << what;
      }
      continue;
    }
    LoadedModel m;
    try {
      m = load(entry.path());
    } catch (const InputError& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    ++loaded;
    const auto it = expected_warnings().find(name);
    const std::vector<ExpectedWarning> none;
    const std::vector<ExpectedWarning>& expected =
        it == expected_warnings().end() ? none : it->second;
    ASSERT_EQ(m.warnings.size(), expected.size())
        << (m.warnings.empty() ? "" : m.warnings[0].to_string());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const Diagnostic& w = m.warnings[i];
      EXPECT_EQ(w.severity, Severity::kWarning);
      EXPECT_EQ(w.where.line, expected[i].line) << w.to_string();
      EXPECT_NE(w.message.find(expected[i].phrase), std::string::npos) << w.to_string();
      EXPECT_EQ(w.file, entry.path().string());
    }
  }
  EXPECT_TRUE(saw_ejs7);
  EXPECT_GE(loaded, 29u);  // 30 files today, ejs7 excluded
}

struct Dimensions {
  const char* path;
  std::size_t states, actions, observations;
  double discount;
  ValueSense values;
};

TEST(PomdpConformance, KnownDimensions) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const Dimensions known[] = {
      {"pomdp/sarsop/Hallway2.pomdp", 92, 5, 17, 0.95, ValueSense::kReward},
      {"pomdp/sarsop/Hallway.pomdp", 60, 5, 21, 0.95, ValueSense::kReward},
      {"pomdp/sarsop/TagAvoid.pomdp", 870, 5, 30, 0.95, ValueSense::kReward},
      {"pomdp/pomdp-solve/bridge-repair.POMDP", 5, 12, 5, 1.0, ValueSense::kCost},
      {"pomdp/pomdp-solve/uav-search.raissa-bravo.orig.POMDP", 8, 8, 2, 0.95, ValueSense::kReward},
      {"pomdp/pomdp-solve/aloha-10max.POMDP", 30, 9, 3, 0.999, ValueSense::kReward},
      {"pomdp/pomdp-solve/ejs3.POMDP", 2, 2, 2, 1.0, ValueSense::kCost},
      {"pomdp/pomdp-solve/ejs4.POMDP", 3, 2, 2, 1.0, ValueSense::kReward},
      {"pomdp/pomdp-solve/shuttle.95.POMDP", 8, 3, 5, 0.95, ValueSense::kReward},
  };
  for (const Dimensions& d : known) {
    SCOPED_TRACE(d.path);
    const Mpomdp m = load(dir / d.path).model;
    EXPECT_EQ(m.num_states(), d.states);
    EXPECT_EQ(m.num_joint_actions(), d.actions);
    EXPECT_EQ(m.num_joint_observations(), d.observations);
    EXPECT_EQ(m.num_agents(), 1u);
    EXPECT_DOUBLE_EQ(m.discount, d.discount);
    EXPECT_EQ(m.values, d.values);
    ASSERT_EQ(m.transitions.size(), d.actions);
    ASSERT_EQ(m.observations.size(), d.actions);
    EXPECT_EQ(m.reward.rows(), static_cast<Eigen::Index>(d.states));
    EXPECT_EQ(m.reward.cols(), static_cast<Eigen::Index>(d.actions));
  }
}

TEST(PomdpConformance, BridgeRepairListsOnFollowingLines) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const Mpomdp m = load(dir / "pomdp/pomdp-solve/bridge-repair.POMDP").model;
  EXPECT_EQ(m.states.front(), "less-5");
  EXPECT_EQ(m.states.back(), "failed");
  EXPECT_EQ(m.agents[0].actions.front(), "no-repair-and-no-inspect");
  EXPECT_EQ(m.agents[0].actions.back(), "structural-repair-and-ut-inspect");
  EXPECT_EQ(m.agents[0].observations.back(), "4");
}

TEST(PomdpConformance, Tiger95ExactlyAsWritten) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const LoadedModel loaded = load(dir / "pomdp/pomdp-solve/tiger.95.POMDP");
  EXPECT_TRUE(loaded.warnings.empty());
  const Mpomdp& m = loaded.model;
  EXPECT_EQ(m.states, (std::vector<std::string>{"tiger-left", "tiger-right"}));
  EXPECT_EQ(m.agents[0].actions, (std::vector<std::string>{"listen", "open-left", "open-right"}));
  EXPECT_EQ(m.agents[0].observations, (std::vector<std::string>{"tiger-left", "tiger-right"}));
  EXPECT_EQ(m.start, Eigen::Vector2d(0.5, 0.5));
  const Eigen::MatrixXd t_listen = Eigen::MatrixXd(m.transitions[0]);
  EXPECT_EQ(t_listen, Eigen::Matrix2d::Identity());
  for (std::size_t a : {1u, 2u}) {
    EXPECT_EQ(Eigen::MatrixXd(m.transitions[a]), Eigen::Matrix2d::Constant(0.5)) << a;
    EXPECT_EQ(Eigen::MatrixXd(m.observations[a]), Eigen::Matrix2d::Constant(0.5)) << a;
  }
  Eigen::Matrix2d o_listen;
  o_listen << 0.85, 0.15, 0.15, 0.85;
  EXPECT_EQ(Eigen::MatrixXd(m.observations[0]), o_listen);
  Eigen::Matrix<double, 2, 3> r;
  r << -1, -100, 10, -1, 10, -100;
  EXPECT_EQ(m.reward, r);
}

TEST(PomdpConformance, SymbolicTigerMatchesNumericTiger) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const Mpomdp sym = load(dir / "pomdp/POMDPFiles.jl/tiger.symbolic.pomdp").model;
  const Mpomdp num = load(dir / "pomdp/POMDPFiles.jl/tiger.numeric.pomdp").model;
  ASSERT_EQ(sym.num_joint_actions(), num.num_joint_actions());
  for (std::size_t a = 0; a < sym.num_joint_actions(); ++a) {
    EXPECT_EQ(Eigen::MatrixXd(sym.transitions[a]), Eigen::MatrixXd(num.transitions[a])) << a;
    EXPECT_EQ(Eigen::MatrixXd(sym.observations[a]), Eigen::MatrixXd(num.observations[a])) << a;
  }
  EXPECT_TRUE(sym.reward.isApprox(num.reward, 1e-15));
}

TEST(PomdpConformance, LightMazeStartIsUniformOverTheListedStates) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const Mpomdp m = load(dir / "pomdp/mhahsler-pomdp/light_maze.POMDP").model;
  ASSERT_EQ(m.num_states(), 9u);
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(9);
  expected[0] = expected[1] = 0.5;
  EXPECT_EQ(m.start, expected);
}

TEST(PomdpConformance, Parr95StartInclude) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const Mpomdp m = load(dir / "pomdp/pomdp-solve/parr95.95.POMDP").model;
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.num_states()));
  expected[0] = 1.0;
  EXPECT_EQ(m.start, expected);
}

// expected_rewards of step 0 is r(b0, a) = Σ_q b0(q) R(q,a) computed by third-party code.
void check_reference_rewards(const fs::path& dir, const std::string& reference) {
  const std::string json = read_text(dir / "reference" / reference);
  ASSERT_FALSE(json.empty()) << reference;
  const std::size_t model_at = json.find("\"model_path\"");
  ASSERT_NE(model_at, std::string::npos);
  const std::size_t q1 = json.find('"', json.find(':', model_at) + 1);
  const std::string model_path = json.substr(q1 + 1, json.find('"', q1 + 1) - q1 - 1);
  const Mpomdp m = load(dir / "reference" / ".." / model_path).model;

  const std::vector<double> initial = first_number_array(json, "initial_belief");
  ASSERT_EQ(initial.size(), m.num_states());
  for (std::size_t q = 0; q < initial.size(); ++q)
    EXPECT_NEAR(m.start[static_cast<Eigen::Index>(q)], initial[q], 1e-12) << q;

  const std::size_t steps_at = json.find("\"steps\"");
  ASSERT_NE(steps_at, std::string::npos);
  const std::vector<double> rewards = first_number_array(json.substr(steps_at), "expected_rewards");
  ASSERT_EQ(rewards.size(), m.num_joint_actions());
  const Eigen::VectorXd ours = m.reward.transpose() * m.start;
  for (std::size_t a = 0; a < rewards.size(); ++a)
    EXPECT_NEAR(ours[static_cast<Eigen::Index>(a)], rewards[a], 1e-9)
        << reference << " action " << a;
}

TEST(PomdpConformance, ReferenceRewardsAtStep0) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  check_reference_rewards(dir, "ps_tiger.95.POMDP.seed1.json");
  check_reference_rewards(dir, "sarsop_Hallway.pomdp.seed1.json");
}

}  // namespace
}  // namespace beliefguard
