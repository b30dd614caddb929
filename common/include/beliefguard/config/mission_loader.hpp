// Loads what a mission runs on from its files: a grid scenario, or a flat .pomdp/.dpomdp model with
// its safety spec. Every process of a mission and the launcher load it the same way, so they agree
// on the model, the algorithm and the mission identity.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/model/diagnostic.hpp"
#include "beliefguard/sim/mission_model.hpp"

namespace beliefguard {

struct MissionFiles {
  std::string scenario;                // a grid scenario (YAML); or
  std::string model;                   // a .pomdp / .dpomdp file, with
  std::string spec;                    // its safety spec (YAML)
  std::optional<std::size_t> steps;    // flat: the mission's length (required there)
  std::optional<Algorithm> algorithm;  // instead of the spec's (grid default: filter)
  std::optional<Lookahead> lookahead;  // instead of the spec's or scenario's
  std::optional<Search> search;        // grid: how decisions are found (a flat model enumerates)
};

/// The largest flat model a replica holds: its joint belief travels as one sample of this many
/// doubles.
inline constexpr std::size_t kMaxFlatStates = 1u << 20;

/// Throws InputError naming the file (and FILE:LINE:COL where the parsers know it) for a missing or
/// malformed file, a spec naming what the model lacks, a fallback that is not a joint action, a
/// model too large for the replicas, or a bad combination (scenario and model, no steps).
/// Non-fatal dialect warnings of the model parser go to `warnings` when given.
std::unique_ptr<sim::MissionModel> load_mission(const MissionFiles& files,
                                                std::vector<Diagnostic>* warnings = nullptr);

}  // namespace beliefguard
