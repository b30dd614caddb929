// Proposes once per step, from the first belief of that step that arrives (replicas agree; the
// arbiter checks that they do), and repeats the proposal until the step's command is seen.
#include "planner_service.hpp"

#include "beliefguard/grid/grid_oracle.hpp"
#include "beliefguard/synthesis/all_constraints_oracle.hpp"
#include "grid_codec.hpp"

namespace beliefguard::services {

PlannerService::PlannerService(const grid::GridModel& model, PlannerOptions options, transport::Transport& transport)
    : model_(model), options_(options), transport_(transport), planner_(model, options.nominal), beacon_("planner") {
  transport_.subscribe(transport::Topic::kBelief);
  transport_.subscribe(transport::Topic::kStatus);
  transport_.subscribe(transport::Topic::kCommand);
}

std::optional<std::size_t> PlannerService::unsafe_action(const grid::GridBelief& b) const {
  const Lookahead lookahead = options_.lookahead == Lookahead::kPaper ? Lookahead::kPredicted : options_.lookahead;
  const grid::GridOracle oracle(model_, lookahead, b, nullptr);
  DecisionOptions o;
  o.algorithm = Algorithm::kGreedy;
  o.alpha0 = options_.alpha0;
  // Admissible for every carrier's constraint, however the arbiter composes them.
  const DecisionReport report = oracle.num_constraints() > 1 ? decide(AllConstraintsOracle(oracle, o.alpha0), o, {})
                                                             : decide(oracle, o, {});
  std::optional<std::size_t> best;
  for (const CandidateReport& c : report.candidates)
    if (!c.admissible && (!best || c.reward > report.candidates[*best].reward)) best = c.action;
  return best;
}

void PlannerService::poll(Clock::time_point now) {
  for (const transport::StatusMsg& s : transport_.take_status()) {
    const auto fields = parse_status(s.data);
    if (!fields) continue;
    if (const auto world = world_status(*fields)) {
      started_ = true;
      ended_ = ended_ || world->end;
    }
  }
  if (started_) beacon_.stop();
  beacon_.tick(transport_, now);
  for (const transport::CommandMsg& c : transport_.take_commands()) {
    if (!commanded_ || c.step > *commanded_) commanded_ = c.step;
    unsafe_commanded_ += unsafe_steps_.erase(c.step);
  }

  for (const transport::BeliefMsg& m : transport_.take_beliefs()) {
    if (last_step_ && m.step <= *last_step_) continue;  // another replica's copy, or an old step
    if (commanded_ && m.step <= *commanded_) continue;   // decided already (a restarted planner's history)
    std::string why;
    const std::optional<grid::GridBelief> b = unflatten(model_, m, &why);
    if (!b) {
      events_.warn("belief for step " + std::to_string(m.step) + " dropped: " + why);
      continue;
    }
    last_step_ = m.step;
    progressed(now);
    if (options_.external) continue;
    transport::ProposalMsg p{m.step, static_cast<std::uint32_t>(planner_.propose(*b)), "nominal-planner"};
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
  if (last_ && (!commanded_ || *commanded_ < last_->step) && now - last_sent_ >= options_.resend_period) {
    transport_.publish(*last_);
    last_sent_ = now;
    ++resent_;
  }
}

}  // namespace beliefguard::services
