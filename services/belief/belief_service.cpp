// The belief replica's step: assemble z^t whole, then b^t = update(b^{t−1}, a^{t−1}, z^t) (eq. 1).
#include "belief_service.hpp"

#include "grid_codec.hpp"

namespace beliefguard::services {

BeliefService::BeliefService(const grid::GridModel& model, BeliefOptions options, transport::Transport& transport)
    : model_(model),
      options_(options),
      transport_(transport),
      beacon_("belief-" + std::to_string(options.replica)) {
  transport_.subscribe(transport::Topic::kObservation);
  transport_.subscribe(transport::Topic::kCommand);
  transport_.subscribe(transport::Topic::kStatus);
}

void BeliefService::poll(Clock::time_point now) {
  for (const transport::StatusMsg& s : transport_.take_status()) {
    const auto fields = parse_status(s.data);
    if (!fields) continue;
    if (const auto world = world_status(*fields)) {
      started_ = true;
      if (world->end && !end_steps_) {
        end_steps_ = world->step;
        end_seen_ = now;
      }
    }
  }
  if (started_) beacon_.stop();
  beacon_.tick(transport_, now);

  for (const transport::ObservationMsg& m : transport_.take_observations()) on_observation(m);
  for (const transport::CommandMsg& c : transport_.take_commands()) on_command(c);
  while (!failed_ && try_consume()) progressed(now);
  if (end_steps_ && next_step_ <= *end_steps_ && !stalled_ && now - *end_seen_ > options_.end_grace) {
    stalled_ = true;
    events_.error("the mission ended at step " + std::to_string(*end_steps_) + " but this replica could not form b^" +
                  std::to_string(next_step_) + " (inputs missing): stopping");
  }
}

void BeliefService::on_observation(const transport::ObservationMsg& m) {
  const std::string where = "observation of agent " + std::to_string(m.agent) + " for step " + std::to_string(m.step);
  if (std::string why = check_observation(model_, m); !why.empty()) {
    ++counters_.malformed;
    events_.warn(where + " malformed (" + why + "): dropped");
    return;
  }
  if (m.step < next_step_) {
    ++counters_.duplicate;
    events_.warn(where + ": that step was already consumed, dropped");
    return;
  }
  if (m.step >= next_step_ + options_.window) {
    ++counters_.out_of_order;
    events_.warn(where + " while assembling step " + std::to_string(next_step_) + ": too far ahead, dropped");
    return;
  }
  auto& slots = observations_[m.step];
  slots.resize(model_.num_robots());
  if (slots[m.agent]) {
    ++counters_.duplicate;
    events_.warn(where + ": already held, dropped");
    return;
  }
  ++counters_.accepted;
  slots[m.agent] = to_robot_observation(m);
}

void BeliefService::on_command(const transport::CommandMsg& c) {
  if (c.joint_action >= model_.joint_actions().size()) {
    events_.warn("command for step " + std::to_string(c.step) + " names joint action " + std::to_string(c.joint_action) +
                 ": out of range, dropped");
    return;
  }
  const auto [it, inserted] = commands_.emplace(c.step, c.joint_action);
  if (!inserted && it->second != c.joint_action)
    events_.error("two different commands for step " + std::to_string(c.step) + " (" + std::to_string(it->second) +
                  ", " + std::to_string(c.joint_action) + "): keeping the first");
}

bool BeliefService::try_consume() {
  const std::uint32_t t = next_step_;
  const auto obs = observations_.find(t);
  if (obs == observations_.end()) return false;
  for (const auto& slot : obs->second)
    if (!slot) return false;  // never half a step
  std::size_t action = 0;     // b^0: the first observation, taken with every robot staying
  if (t > 0) {
    const auto cmd = commands_.find(t - 1);
    if (cmd == commands_.end()) return false;
    action = cmd->second;
  }
  grid::GridObservation z;
  for (const auto& slot : obs->second) z.robots.push_back(*slot);
  std::optional<grid::GridBelief> next = model_.update(belief_ ? *belief_ : model_.initial_belief(), action, z);
  if (!next) {
    failed_ = true;
    events_.error("the observation of step " + std::to_string(t) + " is impossible under the model after joint action " +
                  std::to_string(action) + ": this replica stops publishing (fail closed)");
    transport_.publish(transport::StatusMsg{format_status({{"process", "belief-" + std::to_string(options_.replica)},
                                                           {"event", "error"},
                                                           {"step", std::to_string(t)},
                                                           {"reason", "impossible-observation"}})});
    return false;
  }
  belief_ = std::move(next);
  const transport::BeliefMsg msg =
      make_belief_msg(model_, *belief_, t, t == 0 ? -1 : static_cast<std::int32_t>(action), options_.replica);
  transport_.publish(msg);
  // The digest also travels on the shared status topic: with exclusive ownership on the belief
  // topic only the owner's samples arrive, yet the arbiter must see every replica's digest.
  transport_.publish(transport::StatusMsg{format_status({{"process", "belief-" + std::to_string(options_.replica)},
                                                         {"event", "belief"},
                                                         {"replica", std::to_string(options_.replica)},
                                                         {"step", std::to_string(t)},
                                                         {"digest", hex_digest(msg.digest)}})});
  ++updates_;
  observations_.erase(observations_.begin(), observations_.upper_bound(t));
  commands_.erase(commands_.begin(), commands_.lower_bound(t));
  next_step_ = t + 1;
  return true;
}

}  // namespace beliefguard::services
