// The planner process: for each step's belief, the nominal planner's joint action as a proposal. In
// external mode it stays silent and an outside planner (e.g. a ROS 2 node) publishes the proposals.
#pragma once

#include <cstdint>
#include <optional>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/grid/nominal_planner.hpp"
#include "beliefguard/transport/transport.hpp"
#include "node.hpp"
#include "status.hpp"

namespace beliefguard::services {

struct PlannerOptions {
  grid::NominalPlannerOptions nominal;
  bool external = false;  // proposals come from outside on the proposal topic
};

class PlannerService final : public Node {
 public:
  PlannerService(const grid::GridModel& model, PlannerOptions options, transport::Transport& transport);

  void poll(Clock::time_point now) override;
  bool done() const override { return ended_; }

  std::uint64_t proposals() const { return proposals_; }

 private:
  const grid::GridModel& model_;
  PlannerOptions options_;
  transport::Transport& transport_;
  grid::NominalPlanner planner_;
  std::optional<std::uint32_t> last_step_;  // highest step proposed for
  bool started_ = false;
  bool ended_ = false;
  std::uint64_t proposals_ = 0;
  ReadyBeacon beacon_;
};

}  // namespace beliefguard::services
