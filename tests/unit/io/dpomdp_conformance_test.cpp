// Conformance of the .dpomdp parser against the MADP problem library in ../shared/data (read in
// place, never copied: GPL-3) and against MADP's own expected rewards in the reference traces.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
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

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// What the file's own header says, read naively line by line (independently of the parser):
// the size of a `states:` line, and the per-agent action/observation lines.
struct Header {
  std::size_t agents = 0;
  std::size_t states = 0;
  std::vector<std::size_t> actions, observations;
};

std::size_t count_of(const std::vector<std::string>& items) {
  if (items.size() == 1 &&
      std::all_of(items[0].begin(), items[0].end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::stoul(items[0]);
  return items.size();
}

Header read_header(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::vector<std::string>> lines;
  for (std::string line; std::getline(in, line);) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::vector<std::string> w = words(line);
    if (!w.empty()) lines.push_back(std::move(w));
  }
  Header h;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::vector<std::string>& w = lines[i];
    auto tail = [&] { return std::vector<std::string>(w.begin() + 1, w.end()); };
    if (w[0] == "agents:") h.agents = count_of(tail());
    if (w[0] == "states:") h.states = count_of(tail());
    if (w[0] == "actions:")
      for (std::size_t k = 1; k <= h.agents; ++k) h.actions.push_back(count_of(lines[i + k]));
    if (w[0] == "observations:")
      for (std::size_t k = 1; k <= h.agents; ++k) h.observations.push_back(count_of(lines[i + k]));
  }
  return h;
}

TEST(DpomdpConformance, EveryMadpFileLoadsExceptTheSyntaxShowcase) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const std::filesystem::path madp = dir / "dpomdp" / "madp";
  ASSERT_TRUE(std::filesystem::is_directory(madp)) << madp;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(madp))
    if (entry.path().extension() == ".dpomdp") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 15u);  // 14 models and the example.dpomdp showcase
  std::size_t loaded = 0;
  for (const std::filesystem::path& path : files) {
    SCOPED_TRACE(path.filename().string());
    const std::string text = read_text(path);
    if (path.filename() == "example.dpomdp") {
      EXPECT_THROW(parse_dpomdp(text, path.string()), InputError);
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    LoadedModel loaded_model;
    try {
      loaded_model = parse_dpomdp(text, path.string());
    } catch (const InputError& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Mpomdp& m = loaded_model.model;
    const Header h = read_header(text);
    EXPECT_EQ(m.num_agents(), h.agents);
    EXPECT_EQ(m.num_states(), h.states);
    ASSERT_EQ(h.actions.size(), m.num_agents());
    std::size_t na = 1, nz = 1;
    for (std::size_t k = 0; k < m.num_agents(); ++k) {
      EXPECT_EQ(m.agents[k].actions.size(), h.actions[k]) << "agent " << k;
      EXPECT_EQ(m.agents[k].observations.size(), h.observations[k]) << "agent " << k;
      na *= h.actions[k];
      nz *= h.observations[k];
    }
    EXPECT_EQ(m.num_joint_actions(), na);
    EXPECT_EQ(m.num_joint_observations(), nz);
    EXPECT_EQ(m.transitions.size(), na);
    EXPECT_EQ(m.observations.size(), na);
    EXPECT_EQ(m.reward.rows(), static_cast<Eigen::Index>(h.states));
    EXPECT_EQ(m.reward.cols(), static_cast<Eigen::Index>(na));
    EXPECT_NEAR(m.start.sum(), 1.0, 1e-5);
    EXPECT_TRUE(loaded_model.warnings.empty()) << loaded_model.warnings.front().to_string();
    std::cout << "[ loaded   ] " << path.filename().string() << ": " << m.num_states()
              << " states, " << na << " joint actions, " << nz << " joint observations in "
              << seconds * 1e3 << " ms\n";
    ++loaded;
  }
  EXPECT_EQ(loaded, 14u);
}

TEST(DpomdpConformance, ExampleShowcaseIsRejectedAtLine199) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const std::filesystem::path path = dir / "dpomdp" / "madp" / "example.dpomdp";
  const std::string text = read_text(path);
  try {
    parse_dpomdp(text, "example.dpomdp");
    FAIL() << "example.dpomdp was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    // `T: 1 2 :` — agent 1 has two actions, so its index 2 is out of range.
    EXPECT_EQ(e.diagnostic().where.line, 199) << what;
    EXPECT_EQ(what.rfind("example.dpomdp:199:6: error:", 0), 0u) << what;
    EXPECT_NE(what.find("out of range"), std::string::npos) << what;
  }
}

// Minimal reader for the flat reference JSON: the numbers following `"key":` (a scalar or an
// array of scalars), first occurrence, which for `expected_rewards` is step 0.
std::vector<double> json_numbers(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return {};
  std::size_t pos = json.find(':', at) + 1;
  while (json[pos] == ' ') ++pos;
  std::vector<double> out;
  const bool array = json[pos] == '[';
  if (array) ++pos;
  while (true) {
    while (json[pos] == ' ') ++pos;
    std::size_t used = 0;
    out.push_back(std::stod(json.substr(pos, 40), &used));
    pos += used;
    while (json[pos] == ' ') ++pos;
    if (!array || json[pos] != ',') break;
    ++pos;
  }
  return out;
}

void check_reference(const std::string& name) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(dir);
  const std::filesystem::path ref = dir / "reference" / ("madp_" + name + ".seed1.json");
  ASSERT_TRUE(std::filesystem::exists(ref)) << ref;
  const std::string json = read_text(ref);
  const LoadedModel loaded = parse_dpomdp(read_text(dir / "dpomdp" / "madp" / name), name);
  const Mpomdp& m = loaded.model;

  ASSERT_EQ(json_numbers(json, "num_states"),
            std::vector<double>{static_cast<double>(m.num_states())});
  std::vector<double> actions, observations;
  for (const AgentSpec& a : m.agents) {
    actions.push_back(static_cast<double>(a.actions.size()));
    observations.push_back(static_cast<double>(a.observations.size()));
  }
  EXPECT_EQ(json_numbers(json, "agent_num_actions"), actions);
  EXPECT_EQ(json_numbers(json, "agent_num_observations"), observations);
  EXPECT_EQ(json_numbers(json, "discount"), std::vector<double>{m.discount});

  const std::vector<double> initial = json_numbers(json, "initial_belief");
  ASSERT_EQ(initial.size(), m.num_states());
  for (std::size_t q = 0; q < initial.size(); ++q)
    EXPECT_NEAR(m.start[static_cast<Eigen::Index>(q)], initial[q], 1e-12);

  const std::vector<double> expected = json_numbers(json, "expected_rewards");
  ASSERT_EQ(expected.size(), m.num_joint_actions());
  const Eigen::VectorXd r = m.reward.transpose() * m.start;
  for (std::size_t a = 0; a < expected.size(); ++a)
    EXPECT_NEAR(r[static_cast<Eigen::Index>(a)], expected[a], 1e-9)
        << "joint action " << m.joint_action_name(a);
}

TEST(DpomdpConformance, DectigerMatchesMadpExpectedRewards) { check_reference("dectiger.dpomdp"); }
TEST(DpomdpConformance, GridSmallMatchesMadpExpectedRewards) {
  check_reference("GridSmall.dpomdp");
}

}  // namespace
}  // namespace beliefguard
