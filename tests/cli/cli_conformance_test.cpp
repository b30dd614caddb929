// The CLI on every real problem file in ../shared/data: check-model loads (or rejects the two
// invalid files), filter reproduces the library's beliefs on a sampled trace, shield reports one
// candidate per joint action. Skips, saying so, when ../shared/data is absent.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "beliefguard/belief/belief_filter.hpp"
#include "beliefguard/io/model_loader.hpp"
#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using beliefguard::testing::CliRun;
using beliefguard::testing::run_cli;

std::vector<fs::path> model_files(const fs::path& data) {
  std::vector<fs::path> files;
  for (const char* sub : {"pomdp", "dpomdp"})
    for (const auto& e : fs::recursive_directory_iterator(data / sub))
      if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

bool is_invalid(const fs::path& p) {
  return p.filename() == "ejs7.POMDP" || p.filename() == "example.dpomdp";
}

TEST(CliConformance, EveryRealFile) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(data);
  const fs::path dir = beliefguard::testing::scratch_dir();
  std::size_t checked = 0;
  for (const fs::path& file : model_files(data)) {
    SCOPED_TRACE(file.string());
    const std::string quoted = "'" + file.string() + "'";
    const CliRun check = run_cli("check-model --json " + quoted);
    if (is_invalid(file)) {
      EXPECT_EQ(check.exit_code, 2);
      EXPECT_NE(check.err.find(file.string() + ":"), std::string::npos) << check.err;
      EXPECT_NE(check.err.find(": error: "), std::string::npos) << check.err;
      continue;
    }
    ASSERT_EQ(check.exit_code, 0) << check.err;
    const json summary = json::parse(check.out);
    const beliefguard::Mpomdp m = beliefguard::load_model(file.string()).model;
    EXPECT_EQ(summary["states"], m.num_states());
    EXPECT_EQ(summary["joint_actions"], m.num_joint_actions());

    // A short trace of possible (action, observation) pairs, sampled with the library's filter.
    std::mt19937_64 rng(7);
    std::ostringstream trace_text;
    std::vector<beliefguard::Belief> expected{m.start};
    beliefguard::Belief b = m.start;
    for (int t = 0; t < 5; ++t) {
      const std::size_t a = rng() % m.num_joint_actions();
      const Eigen::VectorXd pz =
          beliefguard::observation_likelihoods(m, beliefguard::predict(m, b, a), a);
      std::discrete_distribution<std::size_t> draw(pz.data(), pz.data() + pz.size());
      const std::size_t z = draw(rng);
      trace_text << m.joint_action_name(a) << ' ' << z << ' ' << a << '\n';
      b = beliefguard::update(m, b, a, z);
      expected.push_back(b);
    }
    const fs::path trace = dir / "trace";
    std::ofstream(trace) << trace_text.str();

    // filter takes two fields: strip the NOMINAL column.
    std::ostringstream two_fields;
    {
      std::istringstream in(trace_text.str());
      for (std::string a, z, n; in >> a >> z >> n;) two_fields << a << ' ' << z << '\n';
    }
    const fs::path trace2 = dir / "trace2";
    std::ofstream(trace2) << two_fields.str();
    const CliRun filter = run_cli("filter " + quoted + " --trace '" + trace2.string() + "'");
    ASSERT_EQ(filter.exit_code, 0) << filter.err;
    std::istringstream lines(filter.out);
    std::size_t step = 0;
    for (std::string line; std::getline(lines, line); ++step) {
      const json j = json::parse(line);
      ASSERT_LT(step, expected.size());
      ASSERT_EQ(j["belief"].size(), m.num_states());
      ASSERT_EQ(j["rewards"].size(), m.num_joint_actions());
      for (std::size_t q = 0; q < m.num_states(); ++q)
        ASSERT_EQ(j["belief"][q].get<double>(),
                  expected[step][static_cast<Eigen::Index>(q)]);  // 17 digits round-trip
    }
    EXPECT_EQ(step, expected.size());

    const fs::path spec = dir / "spec.yaml";
    std::ofstream(spec)
        << "alpha: 0.5\nalgorithm: filter\nbarrier:\n  at_least: {states: [0], p: 0.0}\n";
    const CliRun shield = run_cli("shield " + quoted + " --spec '" + spec.string() + "' --trace '" +
                                  trace.string() + "'");
    ASSERT_EQ(shield.exit_code, 0) << shield.err;
    std::istringstream decisions(shield.out);
    std::size_t n = 0;
    for (std::string line; std::getline(decisions, line); ++n) {
      const json j = json::parse(line);
      EXPECT_EQ(j["step"], n);
      EXPECT_EQ(j["candidates"].size(), m.num_joint_actions());
      EXPECT_EQ(j["filtered"].get<bool>(), j["action"] != j["nominal"]);
    }
    EXPECT_EQ(n, 5u);
    ++checked;
  }
  EXPECT_GE(checked, 35u);
}

}  // namespace
