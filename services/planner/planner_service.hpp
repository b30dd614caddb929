// The planner process: for each step's belief, the nominal planner's joint action as a proposal. In
// external mode it stays silent and an outside planner (e.g. a ROS 2 node) publishes the proposals.
// For fault tests it can also propose unsafe actions on purpose, which the arbiter must replace.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <set>

#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/transport/transport.hpp"
#include "node.hpp"
#include "status.hpp"

namespace beliefguard::services {

struct PlannerOptions {
  bool external = false;  // proposals come from outside on the proposal topic
  /// Proposals are volatile: the latest one goes out again this often until its step's command is
  /// seen, so an arbiter that restarted mid-step gets it.
  std::chrono::milliseconds resend_period{500};
  /// Fault injection: every `unsafe_every`-th step (0 = never, 1 = every step) propose, on purpose,
  /// the highest-reward joint action that is NOT admissible, whenever one exists (source
  /// "unsafe-planner"), judged as the model decides (paper: as predicted, the planner has no
  /// observations).
  std::uint32_t unsafe_every = 0;
};

class PlannerService final : public Node {
 public:
  PlannerService(const sim::MissionModel& model,
                 PlannerOptions options,
                 transport::Transport& transport);

  void poll(Clock::time_point now) override;
  bool done() const override { return clock_.end_steps || !gate_.refused().empty(); }
  int exit_code() const override { return gate_.refused().empty() ? 0 : 2; }
  const std::string& refused() const { return gate_.refused(); }

  std::uint64_t proposals() const { return proposals_; }
  /// Proposals that were inadmissible on purpose (unsafe_every).
  std::uint64_t unsafe_proposals() const { return unsafe_proposals_; }
  /// Of those, the ones whose step was then commanded (the final belief's proposal never is).
  std::uint64_t unsafe_commanded() const { return unsafe_commanded_; }
  std::uint64_t resent() const { return resent_; }

 private:
  /// The highest-reward inadmissible joint action at b, nullopt when every action is admissible.
  std::optional<std::size_t> unsafe_action(const sim::BeliefState& b) const;

  const sim::MissionModel& model_;
  PlannerOptions options_;
  transport::Transport& transport_;
  std::optional<std::uint32_t> last_step_;  // highest step proposed for
  std::optional<std::uint32_t> commanded_;  // highest step whose command was seen
  std::optional<transport::ProposalMsg> last_;
  Clock::time_point last_sent_{};
  ClockState clock_;
  std::uint64_t proposals_ = 0;
  std::uint64_t unsafe_proposals_ = 0;
  std::uint64_t unsafe_commanded_ = 0;
  std::set<std::uint32_t> unsafe_steps_;  // proposed unsafe, command not seen yet
  std::uint64_t resent_ = 0;
  Heartbeat heartbeat_;
  MissionGate gate_;
};

}  // namespace beliefguard::services
