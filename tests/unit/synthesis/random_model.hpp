// Seeded random sparse MPOMDPs (built with ModelBuilder) and random barriers for the synthesis
// tests: the FlatOracle-vs-naive comparison and the Theorem 1 closed loops share them.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "beliefguard/barrier/barrier.hpp"
#include "beliefguard/model/model_builder.hpp"

namespace beliefguard::testing {

struct RandomModelShape {
  std::size_t states = 6;
  std::vector<std::size_t> actions{2, 3};       // per agent
  std::vector<std::size_t> observations{2, 2};  // per agent
  std::size_t max_successors = 3;               // nonzeros per T row
  std::size_t max_observations = 3;             // nonzeros per O row
  ValueSense values = ValueSense::kReward;
};

// `count` distinct indices of [0, n) with random positive weights summing to 1.
inline std::vector<std::pair<std::size_t, double>> random_row(std::mt19937_64& rng,
                                                              std::size_t n,
                                                              std::size_t count) {
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), std::size_t{0});
  std::shuffle(all.begin(), all.end(), rng);
  std::uniform_real_distribution<double> weight(0.05, 1.0);
  std::vector<std::pair<std::size_t, double>> row;
  double total = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    row.emplace_back(all[i], weight(rng));
    total += row.back().second;
  }
  for (auto& [index, w] : row) w /= total;
  return row;
}

inline Mpomdp random_model(std::uint64_t seed, const RandomModelShape& shape = {}) {
  std::mt19937_64 rng(seed);
  std::vector<AgentSpec> agents;
  for (std::size_t i = 0; i < shape.actions.size(); ++i) {
    AgentSpec agent{"agent" + std::to_string(i), {}, {}};
    for (std::size_t a = 0; a < shape.actions[i]; ++a)
      agent.actions.push_back("a" + std::to_string(a));
    for (std::size_t z = 0; z < shape.observations[i]; ++z)
      agent.observations.push_back("z" + std::to_string(z));
    agents.push_back(agent);
  }
  std::vector<std::string> states;
  for (std::size_t q = 0; q < shape.states; ++q) states.push_back("s" + std::to_string(q));
  ModelBuilder b("random-" + std::to_string(seed), agents, states);
  b.set_values(shape.values);
  const std::size_t na = b.num_joint_actions();
  const std::size_t nz = b.num_joint_observations();
  std::uniform_real_distribution<double> value(-10.0, 10.0);
  for (std::size_t ja = 0; ja < na; ++ja) {
    for (std::size_t q = 0; q < shape.states; ++q) {
      std::uniform_int_distribution<std::size_t> count(
          1, std::min(shape.max_successors, shape.states));
      for (const auto& [q2, p] : random_row(rng, shape.states, count(rng)))
        b.set_transition(ja, q, q2, p, {});
      b.set_reward(ja, q, ModelBuilder::kAny, ModelBuilder::kAny, value(rng), {});
    }
    for (std::size_t q2 = 0; q2 < shape.states; ++q2) {
      std::uniform_int_distribution<std::size_t> count(1, std::min(shape.max_observations, nz));
      for (const auto& [z, p] : random_row(rng, nz, count(rng)))
        b.set_observation(ja, q2, z, p, {});
    }
  }
  return std::move(b).build();
}

// A random belief with some exact zeros (so some observations become impossible).
inline Eigen::VectorXd random_belief(std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd b(static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = u(rng) < 0.3 ? 0.0 : u(rng);
  if (b.sum() == 0.0) b(0) = 1.0;
  return b / b.sum();
}

inline std::vector<std::size_t> random_set(std::mt19937_64& rng, std::size_t n) {
  std::uniform_int_distribution<std::size_t> size(1, std::max<std::size_t>(1, n - 1));
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), std::size_t{0});
  std::shuffle(all.begin(), all.end(), rng);
  all.resize(size(rng));
  return all;
}

// A random composed barrier over n states, up to `depth` levels of all/any/not.
inline Barrier random_barrier(std::mt19937_64& rng, std::size_t n, int depth) {
  std::uniform_int_distribution<int> kind(0, depth > 0 ? 4 : 1);
  std::uniform_real_distribution<double> p(0.0, 1.0);
  switch (kind(rng)) {
    case 0:
      return Barrier::at_least(random_set(rng, n), p(rng));
    case 1:
      return Barrier::at_most(random_set(rng, n), p(rng));
    case 2:
      return Barrier::negate(random_barrier(rng, n, depth - 1));
    default: {
      std::uniform_int_distribution<int> parts(1, 3);
      std::vector<Barrier> children;
      for (int i = parts(rng); i > 0; --i) children.push_back(random_barrier(rng, n, depth - 1));
      return std::bernoulli_distribution(0.5)(rng) ? Barrier::all(std::move(children))
                                                   : Barrier::any(std::move(children));
    }
  }
}

}  // namespace beliefguard::testing
