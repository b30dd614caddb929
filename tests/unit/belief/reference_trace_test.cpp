// Conformance with independent software: replays the belief traces in ../shared/data/reference
// (AI-Toolbox, MADP, pomdp-solve) and compares every posterior and expected reward to 1e-9.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "beliefguard/belief/belief_filter.hpp"
#include "beliefguard/io/model_loader.hpp"
#include "test_paths.hpp"

namespace beliefguard {
namespace {

void replay(const std::filesystem::path& trace_path) {
  std::ifstream in(trace_path);
  ASSERT_TRUE(in) << trace_path;
  const nlohmann::json trace = nlohmann::json::parse(in);
  // model_path is relative to the data folder (the reference folder's parent).
  const std::filesystem::path model_path =
      trace_path.parent_path().parent_path() / trace.at("model_path").get<std::string>();
  const LoadedModel loaded = load_model(model_path.string());
  const Mpomdp& m = loaded.model;
  ASSERT_EQ(m.num_states(), trace.at("num_states").get<std::size_t>());

  Belief b(static_cast<Eigen::Index>(m.num_states()));
  const auto& initial = trace.at("initial_belief");
  for (std::size_t q = 0; q < m.num_states(); ++q)
    b[static_cast<Eigen::Index>(q)] = initial.at(q).get<double>();
  EXPECT_LE((b - m.start).cwiseAbs().maxCoeff(), 1e-9) << "start distribution differs";

  std::size_t step = 0;
  for (const auto& s : trace.at("steps")) {
    const auto a = s.at("action").get<std::size_t>();
    const auto z = s.at("observation").get<std::size_t>();
    // The per-agent parts must compose to the same joint indices (first agent most significant).
    const auto parts_a = s.at("agent_actions").get<std::vector<std::size_t>>();
    const auto parts_z = s.at("agent_observations").get<std::vector<std::size_t>>();
    ASSERT_EQ(m.joint_actions.compose(parts_a), a);
    ASSERT_EQ(m.joint_observations.compose(parts_z), z);

    const Eigen::VectorXd r = expected_rewards(m, b);
    const auto& expected_r = s.at("expected_rewards");
    ASSERT_EQ(expected_r.size(), m.num_joint_actions());
    for (std::size_t j = 0; j < m.num_joint_actions(); ++j)
      EXPECT_NEAR(r[static_cast<Eigen::Index>(j)], expected_r.at(j).get<double>(), 1e-9)
          << trace_path.filename() << " step " << step << " action " << j;

    b = update(m, b, a, z);
    const auto& expected_b = s.at("belief");
    for (std::size_t q = 0; q < m.num_states(); ++q)
      ASSERT_NEAR(b[static_cast<Eigen::Index>(q)], expected_b.at(q).get<double>(), 1e-9)
          << trace_path.filename() << " step " << step << " state " << q;
    ++step;
  }
  EXPECT_EQ(step, trace.at("steps").size());
}

TEST(ReferenceTraces, EveryTraceIsReproduced) {
  BELIEFGUARD_REQUIRE_SHARED_DATA(data);
  std::size_t count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(data / "reference")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().filename().string());
    replay(entry.path());
    ++count;
  }
  EXPECT_GE(count, 4u);
}

}  // namespace
}  // namespace beliefguard
