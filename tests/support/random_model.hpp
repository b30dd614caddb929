// Seeded random sparse MPOMDPs for property tests: every row a proper distribution with a
// chosen number of non-zeros, so the fast sparse paths can be compared with naive loops.
#pragma once

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "beliefguard/model/model_builder.hpp"

namespace beliefguard::testing {

struct RandomModelShape {
  std::vector<std::size_t> actions_per_agent{2, 3};
  std::vector<std::size_t> observations_per_agent{2, 2};
  std::size_t states = 6;
  std::size_t successors_per_row = 3;    // non-zeros per T row
  std::size_t observations_per_row = 2;  // non-zeros per O row
};

inline std::vector<double> random_distribution(std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<double> u(0.05, 1.0);
  std::vector<double> w(n);
  for (double& x : w) x = u(rng);
  const double total = std::accumulate(w.begin(), w.end(), 0.0);
  for (double& x : w) x /= total;
  return w;
}

inline std::vector<std::size_t> random_subset(std::mt19937_64& rng, std::size_t n, std::size_t k) {
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), 0);
  std::shuffle(all.begin(), all.end(), rng);
  all.resize(std::min(k, n));
  return all;
}

inline Mpomdp random_model(std::uint64_t seed, const RandomModelShape& shape = {}) {
  std::mt19937_64 rng(seed);
  std::vector<AgentSpec> agents;
  for (std::size_t i = 0; i < shape.actions_per_agent.size(); ++i) {
    AgentSpec agent{"r" + std::to_string(i), {}, {}};
    for (std::size_t a = 0; a < shape.actions_per_agent[i]; ++a)
      agent.actions.push_back("a" + std::to_string(a));
    for (std::size_t z = 0; z < shape.observations_per_agent[i]; ++z)
      agent.observations.push_back("z" + std::to_string(z));
    agents.push_back(agent);
  }
  std::vector<std::string> states;
  for (std::size_t q = 0; q < shape.states; ++q) states.push_back("s" + std::to_string(q));
  ModelBuilder b("random-" + std::to_string(seed), agents, states);
  const std::size_t na = b.num_joint_actions(), nz = b.num_joint_observations(), nq = shape.states;
  std::uniform_real_distribution<double> reward(-10.0, 10.0);
  for (std::size_t a = 0; a < na; ++a) {
    for (std::size_t q = 0; q < nq; ++q) {
      const auto to = random_subset(rng, nq, shape.successors_per_row);
      const auto p = random_distribution(rng, to.size());
      for (std::size_t k = 0; k < to.size(); ++k) b.set_transition(a, q, to[k], p[k], {});
      const auto zs = random_subset(rng, nz, shape.observations_per_row);
      const auto pz = random_distribution(rng, zs.size());
      for (std::size_t k = 0; k < zs.size(); ++k) b.set_observation(a, q, zs[k], pz[k], {});
      b.set_reward(a, q, ModelBuilder::kAny, ModelBuilder::kAny, reward(rng), {});
    }
  }
  const auto start = random_distribution(rng, nq);
  b.set_start(Eigen::Map<const Eigen::VectorXd>(start.data(), static_cast<Eigen::Index>(nq)), {});
  return std::move(b).build();
}

}  // namespace beliefguard::testing
