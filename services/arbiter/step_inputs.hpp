// What has arrived for each step the arbiter has not decided yet — b^t, the replicas' digests, the
// proposal, the observations, when the world opened it — and what a decided step leaves behind.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/transport/messages.hpp"
#include "node.hpp"

namespace beliefguard::services {

/// One undecided step's inputs; the first of each kind that arrived stands.
struct StepInput {
  std::optional<transport::BeliefMsg> belief;
  std::map<std::uint32_t, std::uint64_t> digests;  // replica → digest (beliefs and status)
  std::optional<transport::ProposalMsg> proposal;
  std::vector<std::optional<sim::LocalObservation>> observations;  // paper lookahead only
  std::optional<Clock::time_point> opened;                         // when the world opened the step

  /// Every one of `agents` agents' observation is here.
  bool has_observations(std::size_t agents) const;
};

/// What became of a proposal.
enum class ProposalFate {
  kTaken,
  kRepeat,       // the one already held or decided on: no news (the planner re-sends until
                 // it sees the command)
  kDecided,      // for a step already decided: dropped
  kOutOfRange,   // not a joint action: dropped
  kSecond,       // the step has one already, with the same joint action: dropped
  kConflicting,  // the step has one already, with another joint action: dropped
};
/// The fates counted as dropped proposals.
bool is_dropped(ProposalFate fate);

/// Steps below `undecided` (the step the arbiter decides next) are decided: nothing arrives for
/// them any more, only their proposal and the digest of the belief they used are remembered (for
/// repeats and for replicas that report another digest later).
class StepInputs {
 public:
  /// The world opened `step`; true the first time it is heard for an undecided step.
  bool open(std::uint32_t step, std::uint32_t undecided, Clock::time_point now);
  /// A replica's digest of b^step. True when it is the first heard for that undecided step.
  bool add_digest(std::uint32_t step,
                  std::uint32_t replica,
                  std::uint64_t digest,
                  std::uint32_t undecided);
  void add_belief(const transport::BeliefMsg& m, std::uint32_t undecided);
  ProposalFate add_proposal(const transport::ProposalMsg& p,
                            std::uint32_t undecided,
                            std::size_t num_joint_actions);
  void add_observation(std::uint32_t step,
                       std::size_t agent,
                       sim::LocalObservation z,
                       std::size_t num_agents,
                       std::uint32_t undecided);

  /// The step's inputs, nullptr when nothing arrived for it.
  StepInput* find(std::uint32_t step);
  /// The digest of the belief decided step `step` used, if it used one and is remembered.
  std::optional<std::uint64_t> used_digest(std::uint32_t step) const;

  /// `step` is decided (with `proposal` and the belief of `used_digest`, each if any): its inputs
  /// and every earlier step's are dropped.
  void close(std::uint32_t step,
             std::optional<std::uint32_t> proposal,
             std::optional<std::uint64_t> used_digest);
  /// Decided steps below `floor` are forgotten (memory must not grow with the steps).
  void forget_before(std::uint32_t floor);

 private:
  std::map<std::uint32_t, StepInput> open_;
  std::map<std::uint32_t, std::uint64_t> used_digest_;       // decided step → its belief's digest
  std::map<std::uint32_t, std::uint32_t> decided_proposal_;  // decided step → its proposal
};

}  // namespace beliefguard::services
