// Safety spec files (YAML): α, lookahead, algorithm, the team barrier, per-agent barriers and
// the fallback joint action, resolved against a model's state, agent and action names.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/barrier/barrier.hpp"
#include "beliefguard/model/mpomdp.hpp"
#include "beliefguard/synthesis/flat_oracle.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard {

struct SafetySpec {
  double alpha0 = 0.3;
  Lookahead lookahead = Lookahead::kPredicted;  // when the file has no `lookahead`
  Algorithm algorithm = Algorithm::kGreedy;     // when the file has no `algorithm`
  std::optional<Barrier> barrier;               // `barrier:` (greedy, filter)
  std::vector<NamedBarrier> agent_barriers;     // `barriers:` (per-agent), in agent order
  std::optional<std::size_t> fallback;          // joint action
};

/// Parses spec text against `model`. Throws InputError naming FILE:LINE:COL and the key for
/// unknown keys, unknown names, p ∉ [0,1], alpha ∉ (0,1), malformed YAML.
SafetySpec parse_safety_spec(const std::string& text, const std::string& file, const Mpomdp& model);
SafetySpec load_safety_spec(const std::string& path, const Mpomdp& model);

/// The constraints an algorithm uses: the team barrier for greedy/filter, the per-agent ones
/// for per-agent. Throws InputError (naming `file`) when the spec lacks what the algorithm needs.
std::vector<NamedBarrier> constraints_for(const SafetySpec& spec,
                                          Algorithm algorithm,
                                          const std::string& file);

}  // namespace beliefguard
