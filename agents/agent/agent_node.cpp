// A robot agent: sensing → observation for step t; command of step t → its own move.
#include "agent_node.hpp"

#include <algorithm>
#include <stdexcept>

#include "grid_codec.hpp"

namespace beliefguard::agents {

using services::Clock;

namespace {
constexpr std::size_t kUnconfirmedKept = 64;

std::size_t find_robot(const grid::GridModel& model, const std::string& name) {
  const auto i = services::robot_index(model, name);
  if (!i) {
    std::string names;
    for (const grid::RobotSpec& r : model.params().robots) names += (names.empty() ? "" : ", ") + r.name;
    throw std::invalid_argument("--agent " + name + ": the scenario's robots are " + names);
  }
  return *i;
}
}  // namespace

AgentNode::AgentNode(const grid::GridModel& model, AgentOptions options, transport::Transport& transport)
    : model_(model),
      options_(std::move(options)),
      transport_(transport),
      robot_(find_robot(model, options_.name)),
      beacon_("agent-" + options_.name),
      heartbeat_("agent-" + options_.name),
      arbiters_(std::chrono::milliseconds(1000), std::chrono::milliseconds(750)) {
  if (options_.fallback && *options_.fallback >= model_.joint_actions().size())
    throw std::invalid_argument("fallback joint action " + std::to_string(*options_.fallback) + " out of range");
  transport_.subscribe(transport::Topic::kSensing);
  transport_.subscribe(transport::Topic::kCommand);
  transport_.subscribe(transport::Topic::kStatus);
}

bool AgentNode::done() const {
  // The last sensing (of the final positions) is still turned into an observation: the final
  // belief is judged by the safety counters.
  return end_steps_ && last_sensed_ && *last_sensed_ >= *end_steps_;
}

void AgentNode::poll(Clock::time_point now) {
  for (const transport::StatusMsg& s : transport_.take_status()) {
    const auto fields = services::parse_status(s.data);
    if (!fields) continue;
    if (services::status_text(*fields, "process") == "arbiter" && services::status_text(*fields, "event") == "alive")
      arbiters_.heard("arbiter", services::status_text(*fields, "incarnation"), now);
    if (services::status_text(*fields, "event") == "belief")
      if (const auto step = services::status_uint(*fields, "step"))
        unconfirmed_.erase(unconfirmed_.begin(), unconfirmed_.upper_bound(static_cast<std::uint32_t>(
                                                     std::min<std::uint64_t>(*step, 0xFFFFFFFFu))));
    const auto world = services::world_status(*fields);
    if (!world) continue;
    started_ = true;
    if (world->end) {
      if (!end_steps_) end_steps_ = world->step;
    } else if (!open_step_ || world->step > *open_step_) {
      open_step_ = world->step;
    }
  }
  if (const std::vector<std::string> clash = arbiters_.clashing("arbiter", now); !clash.empty() && !arbiter_clash_) {
    arbiter_clash_ = true;
    std::string list;
    for (const std::string& i : clash) list += (list.empty() ? "" : ", ") + i;
    events_.error("two arbiters are alive (incarnations " + list + "): their commands cannot be told apart; " +
                  (options_.fallback ? "this robot executes its part of the fallback (joint action " +
                                           std::to_string(*options_.fallback) + ") from now on"
                                     : std::string("the scenario has no fallback: this robot executes nothing from now on")));
  }
  if (started_) beacon_.stop();
  beacon_.tick(transport_, now);
  heartbeat_.tick(transport_, now);

  for (const transport::SensingMsg& m : transport_.take_sensing()) {
    if (m.agent != robot_) continue;  // another robot's sensors
    if (last_sensed_ && m.step <= *last_sensed_) {
      // The world re-sends the open step's sensing until the step completes; the observation goes
      // out again with it, so a process that restarted and lost the volatile sample gets it (the
      // replicas count the repeat as a duplicate and consume it once).
      if (m.step == *last_sensed_) resent_step_ = m.step;
      if (m.step == *last_sensed_ && last_observation_ && last_observation_->step == m.step)
        transport_.publish(*last_observation_);
      continue;
    }
    started_ = true;
    last_sensed_ = m.step;
    progressed(now);
    if (options_.skip_observation_steps.count(m.step)) {
      events_.warn("fault injection: observation of step " + std::to_string(m.step) + " not published");
      continue;
    }
    last_observation_ = services::to_observation(m);
    transport_.publish(*last_observation_);
    ++observations_published_;
    if (unconfirmed_.empty()) unconfirmed_sent_ = now;
    unconfirmed_[m.step] = *last_observation_;
    while (unconfirmed_.size() > kUnconfirmedKept) unconfirmed_.erase(unconfirmed_.begin());
  }
  if (!unconfirmed_.empty() && now - unconfirmed_sent_ >= options_.observation_resend) {
    for (const auto& [step, o] : unconfirmed_) transport_.publish(o);
    observations_resent_ += unconfirmed_.size();
    unconfirmed_sent_ = now;
  }

  for (const transport::CommandMsg& c : transport_.take_commands()) {
    if (last_actuated_ && c.step <= *last_actuated_) continue;  // a repeat of an executed command
    if (c.joint_action >= model_.joint_actions().size()) {
      events_.error("command for step " + std::to_string(c.step) + " names joint action " +
                    std::to_string(c.joint_action) + ": out of range, not executed");
      continue;
    }
    const auto [it, inserted] = pending_.emplace(c.step, c);
    if (!inserted && it->second.joint_action != c.joint_action)
      events_.error("two different commands for step " + std::to_string(c.step) + " (" +
                    std::to_string(it->second.joint_action) + ", " + std::to_string(c.joint_action) +
                    "): keeping the first");
  }
  execute_open_command(now);
}

void AgentNode::execute_open_command(Clock::time_point now) {
  // Only the open step's command is executed. The world sends sensing of its open step only, so
  // the step last sensed is the open one unless the world's status already announced a later one;
  // commands of earlier steps (a restarted agent gets them from the transient-local history) are
  // dropped unexecuted.
  if (!last_sensed_) return;
  const std::uint32_t open = open_step_ ? std::max(*open_step_, *last_sensed_) : *last_sensed_;
  for (auto it = pending_.begin(); it != pending_.end() && it->first < open;) {
    ++stale_commands_;
    events_.info("command for step " + std::to_string(it->first) + " arrived after the world closed that step (open: " +
                 std::to_string(open) + "): not executed");
    it = pending_.erase(it);
  }
  if (open != *last_sensed_) return;  // the open step's sensing has not arrived yet
  if (!last_actuated_ && open > 0 && resent_step_ != open) {
    // Joined mid-mission (a restart: an agent that was there from the start executes step 0 first).
    // The earlier steps' sensing can arrive as a burst of history (a Cyclone writer serves its
    // volatile history to a new Fast DDS reader), each sample looking like the open step until a later
    // one arrives. Only the open step's sensing is sent again (every resend period, while the world
    // waits for this robot): that second copy proves the step is open.
    if (waiting_logged_ != open)
      events_.info("joined mid-mission: step " + std::to_string(open) +
                   " is executed once the world sends its sensing again (proof it is the open step)");
    waiting_logged_ = open;
    return;
  }
  if (arbiter_clash_) {
    // Any of the commands may be the other arbiter's: none is executed, the fallback's move is — still
    // one step per decided step, so the replicas (which need each step's command) keep pace.
    if (!pending_.count(open)) return;
    refused_commands_ += pending_.size();
    pending_.clear();
    if ((last_actuated_ && open <= *last_actuated_) || !options_.fallback) return;
    last_actuated_ = open;
    progressed(now);
    const grid::Move move = model_.move_of(*options_.fallback, robot_);
    transport_.publish(transport::ActuationMsg{open, static_cast<std::uint32_t>(robot_), static_cast<std::uint8_t>(move)});
    ++actuations_published_;
    return;
  }
  const auto it = pending_.find(open);
  if (it == pending_.end()) return;
  const transport::CommandMsg c = it->second;
  pending_.erase(it);
  last_actuated_ = c.step;
  progressed(now);
  const grid::Move move = model_.move_of(c.joint_action, robot_);
  if (c.fallback) events_.warn("step " + std::to_string(c.step) + ": fallback commanded (" + c.reason + ")");
  transport_.publish(transport::ActuationMsg{c.step, static_cast<std::uint32_t>(robot_), static_cast<std::uint8_t>(move)});
  ++actuations_published_;
}

}  // namespace beliefguard::agents
