// Proposes once per step, from the first belief of that step that arrives (replicas agree; the
// arbiter checks that they do).
#include "planner_service.hpp"

#include "grid_codec.hpp"

namespace beliefguard::services {

PlannerService::PlannerService(const grid::GridModel& model, PlannerOptions options, transport::Transport& transport)
    : model_(model), options_(options), transport_(transport), planner_(model, options.nominal), beacon_("planner") {
  transport_.subscribe(transport::Topic::kBelief);
  transport_.subscribe(transport::Topic::kStatus);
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

  for (const transport::BeliefMsg& m : transport_.take_beliefs()) {
    if (last_step_ && m.step <= *last_step_) continue;  // another replica's copy, or an old step
    std::string why;
    const std::optional<grid::GridBelief> b = unflatten(model_, m, &why);
    if (!b) {
      events_.warn("belief for step " + std::to_string(m.step) + " dropped: " + why);
      continue;
    }
    last_step_ = m.step;
    progressed(now);
    if (options_.external) continue;
    const std::size_t a = planner_.propose(*b);
    transport_.publish(transport::ProposalMsg{m.step, static_cast<std::uint32_t>(a), "nominal-planner"});
    ++proposals_;
  }
}

}  // namespace beliefguard::services
