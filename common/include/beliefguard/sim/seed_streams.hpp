// Independent, reproducible random streams from one mission seed. Everything that lives a mission
// (simulate, the world process, the log replay, the bench, evaluate's worlds) derives its streams
// here.
#pragma once

#include <cstdint>

namespace beliefguard::sim {

/// SplitMix64's finaliser over (seed, stream): neighbouring seeds or streams give unrelated values.
constexpr std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// The grid world's streams: robots' true motion, and their sensors' readings.
inline constexpr std::uint64_t kMotionStream = 1;
inline constexpr std::uint64_t kSensingStream = 2;

}  // namespace beliefguard::sim
