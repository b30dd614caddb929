// Proposes once per step, from the first belief of that step that arrives (replicas agree; the
// arbiter checks that they do), and repeats the proposal until the step's command is seen.
#include "planner_service.hpp"

#include "mission_codec.hpp"

namespace beliefguard::services {

PlannerService::PlannerService(const sim::MissionModel& model,
                               PlannerOptions options,
                               transport::Transport& transport)
    : model_(model),
      options_(options),
      transport_(transport),
      heartbeat_("planner",
                 model.identity(),
                 Heartbeat::Liveness::kUntilStart,
                 {transport::Topic::kClock, transport::Topic::kBelief}),
      gate_("planner", model.identity()) {
  transport_.subscribe(transport::Topic::kBelief);
  transport_.subscribe(transport::Topic::kClock);
  transport_.subscribe(transport::Topic::kCommand);
}

std::optional<std::size_t> PlannerService::unsafe_action(const sim::BeliefState& b) const {
  return model_.most_rewarding_unsafe(b);  // judged as the arbiter judges, from b alone
}

void PlannerService::poll(Clock::time_point now) {
  read_clock(transport_, gate_, clock_);
  if (const auto refused = gate_.news()) events_.error(*refused + ": exiting");
  if (clock_.started) heartbeat_.start();
  heartbeat_.tick(transport_, now);
  for (const transport::CommandMsg& c : transport_.take<transport::CommandMsg>()) {
    if (!commanded_ || c.step > *commanded_) commanded_ = c.step;
    unsafe_commanded_ += unsafe_steps_.erase(c.step);
  }

  for (const transport::BeliefMsg& m : transport_.take<transport::BeliefMsg>()) {
    if (last_step_ && m.step <= *last_step_) continue;  // another replica's copy, or an old step
    if (commanded_ && m.step <= *commanded_)
      continue;  // decided already (a restarted planner's history)
    std::string why;
    const std::unique_ptr<sim::BeliefState> b = belief_of(model_, m, &why);
    if (!b) {
      events_.warn("belief for step " + std::to_string(m.step) + " dropped: " + why);
      continue;
    }
    last_step_ = m.step;
    progressed(now);
    if (options_.external) continue;
    transport::ProposalMsg p;
    p.step = m.step;
    p.mission = model_.identity();
    p.joint_action = static_cast<std::uint32_t>(model_.propose(*b));
    p.source = "nominal-planner";
    if (options_.unsafe_every > 0 && m.step % options_.unsafe_every == 0) {
      if (const auto unsafe = unsafe_action(*b)) {
        p.joint_action = static_cast<std::uint32_t>(*unsafe);
        p.source = "unsafe-planner";
        ++unsafe_proposals_;
        unsafe_steps_.insert(m.step);
        events_.info("step " + std::to_string(m.step) + ": proposing inadmissible joint action " +
                     std::to_string(*unsafe) + " on purpose");
      }
    }
    transport_.publish(p);
    last_ = p;
    last_sent_ = now;
    ++proposals_;
  }
  if (last_ && (!commanded_ || *commanded_ < last_->step) &&
      now - last_sent_ >= options_.resend_period) {
    transport_.publish(*last_);
    last_sent_ = now;
    ++resent_;
  }
}

}  // namespace beliefguard::services
