// A robot agent: sensing → observation for step t; command of step t → its own move.
#include "agent_node.hpp"

#include <algorithm>
#include <stdexcept>

#include "beliefguard/transport/process_names.hpp"
#include "mission_codec.hpp"

namespace beliefguard::agents {

using services::Clock;

namespace {
constexpr std::size_t kUnconfirmedKept = 64;

std::string list_of(const std::vector<std::uint32_t>& v) {
  std::string out;
  for (std::uint32_t x : v) out += (out.empty() ? "" : ",") + std::to_string(x);
  return "{" + out + "}";
}

std::size_t find_agent(const sim::MissionModel& model, const std::string& name) {
  const auto i = model.agent_index(name);
  if (!i) {
    std::string names;
    for (const std::string& n : model.agent_names()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("--agent " + name + ": the model's agents are " + names);
  }
  return *i;
}
}  // namespace

AgentNode::AgentNode(const sim::MissionModel& model,
                     AgentOptions options,
                     transport::Transport& transport)
    : model_(model),
      options_(std::move(options)),
      transport_(transport),
      robot_(find_agent(model, options_.name)),
      heartbeat_(
          transport::agent_process(options_.name),
          model.identity(),
          services::Heartbeat::Liveness::kWatched,
          {transport::Topic::kClock, transport::Topic::kSensing, transport::Topic::kCommand}),
      gate_(transport::agent_process(options_.name), model.identity()),
      fallback_alone_(model.fallback_policy().executed_without_arbiter()),
      arbiters_(std::chrono::milliseconds(1000), std::chrono::milliseconds(750)) {
  transport_.subscribe(transport::Topic::kSensing);
  transport_.subscribe(transport::Topic::kCommand);
  transport_.subscribe(transport::Topic::kClock);
  transport_.subscribe(transport::Topic::kHeartbeat);  // the arbiters'
  transport_.subscribe(transport::Topic::kBelief);     // a belief of step t confirms observation t
}

bool AgentNode::done() const {
  if (!gate_.refused().empty()) return true;
  // The last sensing (of the final positions) is still turned into an observation: the final
  // belief is judged by the safety counters.
  return clock_.end_steps && last_sensed_ && *last_sensed_ >= *clock_.end_steps;
}

void AgentNode::poll(Clock::time_point now) {
  for (const transport::HeartbeatMsg& h : transport_.take<transport::HeartbeatMsg>())
    if (gate_.admit(h) && h.process == "arbiter")
      arbiters_.heard("arbiter", transport::hex_digest(h.incarnation), now);
  for (const transport::BeliefMsg& b : transport_.take<transport::BeliefMsg>())
    unconfirmed_.erase(unconfirmed_.begin(), unconfirmed_.upper_bound(b.step));
  services::read_clock(transport_, gate_, clock_);
  if (const std::vector<std::string> clash = arbiters_.clashing("arbiter", now);
      !clash.empty() && !arbiter_clash_) {
    arbiter_clash_ = true;
    std::string list;
    for (const std::string& i : clash) list += (list.empty() ? "" : ", ") + i;
    events_.error(
        "two arbiters are alive (incarnations " + list +
        "): their commands cannot be told apart; " +
        (fallback_alone_
             ? "this agent executes its part of the fallback (joint action " +
                   std::to_string(*fallback_alone_) + ") from now on"
             : std::string("the model has no fallback: this agent executes nothing from now on")));
  }
  if (const auto refused = gate_.news()) events_.error(*refused + ": exiting");
  if (clock_.started || last_sensed_) heartbeat_.start();
  heartbeat_.tick(transport_, now);

  for (const transport::SensingMsg& m : transport_.take<transport::SensingMsg>()) {
    if (m.agent != robot_) continue;  // another robot's sensors
    if (last_sensed_ && m.step <= *last_sensed_) {
      // The world re-sends the open step's sensing until the step completes; the observation goes
      // out again with it, so a process that restarted and lost the volatile sample gets it (the
      // replicas count the repeat as a duplicate and consume it once).
      if (m.step == *last_sensed_ && last_observation_ && last_observation_->step == m.step)
        transport_.publish(*last_observation_);
      continue;
    }
    last_sensed_ = m.step;
    progressed(now);
    if (options_.skip_observation_steps.count(m.step)) {
      events_.warn("fault injection: observation of step " + std::to_string(m.step) +
                   " not published");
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

  for (const transport::CommandMsg& c : transport_.take<transport::CommandMsg>()) {
    if (last_actuated_ && c.step <= *last_actuated_) continue;  // a repeat of an executed command
    if (c.joint_action >= model_.num_joint_actions()) {
      events_.error("command for step " + std::to_string(c.step) + " names joint action " +
                    std::to_string(c.joint_action) + ": out of range, not executed");
      continue;
    }
    // A robot node executes its entry of local_actions: one that disagrees with the joint action
    // would have the team act on two different commands.
    if (!c.local_actions.empty() &&
        c.local_actions != services::local_actions(model_, c.joint_action)) {
      events_.error("command for step " + std::to_string(c.step) + ": local actions " +
                    list_of(c.local_actions) + " disagree with joint action " +
                    std::to_string(c.joint_action) + " = " +
                    list_of(services::local_actions(model_, c.joint_action)) + ": not executed");
      continue;
    }
    const auto [it, inserted] = pending_.emplace(c.step, c);
    if (!inserted && it->second.joint_action != c.joint_action)
      events_.error("two different commands for step " + std::to_string(c.step) + " (" +
                    std::to_string(it->second.joint_action) + ", " +
                    std::to_string(c.joint_action) + "): keeping the first");
  }
  execute_open_command(now);
}

void AgentNode::execute_open_command(Clock::time_point now) {
  // Only the step the world opened to this incarnation is executed. No sample from before this
  // process started can name its incarnation, and the world takes that step's actuation from it
  // alone, so the step is still open: commands of closed steps (a restarted agent gets them from
  // the transient-local history) are dropped unexecuted, by construction rather than by timing.
  if (clock_.open_step && robot_ < clock_.agent_incarnations.size() &&
      clock_.agent_incarnations[robot_] == heartbeat_.incarnation() &&
      (!opened_to_me_ || *clock_.open_step > *opened_to_me_)) {
    if (!opened_to_me_ && *clock_.open_step > 0)
      events_.info("joined mid-mission: the world opened step " +
                   std::to_string(*clock_.open_step) + " to this incarnation");
    opened_to_me_ = clock_.open_step;
  }
  if (!opened_to_me_) return;
  const std::uint32_t open = *opened_to_me_;
  for (auto it = pending_.begin(); it != pending_.end() && it->first < open;) {
    ++stale_commands_;
    events_.info("command for step " + std::to_string(it->first) +
                 " arrived after the world closed that step (open: " + std::to_string(open) +
                 "): not executed");
    it = pending_.erase(it);
  }
  // z^open goes out before the step can close: the replicas cannot form b^open without it (a
  // restarted agent may find the open step's command already decided, a fallback while it was
  // down, before the world's sensing of that step reached it). A flat model senses nothing at 0.
  const bool observed =
      (last_sensed_ && *last_sensed_ >= open) || (open == 0 && !model_.observes_at_start());
  if (!observed) return;
  if (arbiter_clash_) {
    // Any of the commands may be the other arbiter's: none is executed, the fallback's move is —
    // still one step per decided step, so the replicas (which need each step's command) keep pace.
    if (!pending_.count(open)) return;
    refused_commands_ += pending_.size();
    pending_.clear();
    if ((last_actuated_ && open <= *last_actuated_) || !fallback_alone_) return;
    last_actuated_ = open;
    progressed(now);
    actuate(open, *fallback_alone_);
    return;
  }
  const auto it = pending_.find(open);
  if (it == pending_.end()) return;
  const transport::CommandMsg c = it->second;
  pending_.erase(it);
  last_actuated_ = c.step;
  progressed(now);
  if (c.fallback)
    events_.warn("step " + std::to_string(c.step) + ": fallback commanded (" + c.reason + ")");
  actuate(c.step, c.joint_action);
}

void AgentNode::actuate(std::uint32_t step, std::size_t joint_action) {
  transport::ActuationMsg a;
  a.step = step;
  a.mission = model_.identity();
  a.agent = static_cast<std::uint32_t>(robot_);
  a.action = static_cast<std::uint32_t>(model_.local_action(joint_action, robot_));
  a.incarnation = heartbeat_.incarnation();
  transport_.publish(a);
  ++actuations_published_;
}

}  // namespace beliefguard::agents
