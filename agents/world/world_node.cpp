// The world simulator's step: execute the joint action once every agent's actuation arrived, then
// open the next step on the clock, send its sensing and judge the outcome, as the in-process
// mission does. External (the robots keep the truth and sense): the clock only.
#include "world_node.hpp"

#include "beliefguard/transport/process_names.hpp"
#include "mission_codec.hpp"
#include "status.hpp"

namespace beliefguard::agents {

using services::Clock;

namespace {
std::optional<std::string> outcome_of(const sim::MissionTruth* truth) {
  if (truth == nullptr) return std::nullopt;  // the robots keep the truth
  if (const std::optional<sim::Outcome> o = truth->outcome())
    return std::string(sim::to_string(*o));
  return std::nullopt;
}

transport::ClockOutcome clock_outcome(const std::string& outcome) {
  switch (sim::outcome_from_string(outcome).value_or(sim::Outcome::kCompleted)) {
    case sim::Outcome::kSuccess:
      return transport::ClockOutcome::kSuccess;
    case sim::Outcome::kFailure:
      return transport::ClockOutcome::kFailure;
    case sim::Outcome::kTimeout:
      return transport::ClockOutcome::kTimeout;
    case sim::Outcome::kCompleted:
      break;
  }
  return outcome == "aborted" ? transport::ClockOutcome::kAborted
                              : transport::ClockOutcome::kCompleted;
}
}  // namespace

WorldNode::WorldNode(const sim::MissionModel& model,
                     WorldOptions options,
                     transport::Transport& transport)
    : model_(model),
      options_(std::move(options)),
      transport_(transport),
      truth_(options_.external ? nullptr : model.truth(options_.seed)),
      mine_(transport::hex_digest(model.identity())),
      gate_("world", model.identity()),
      incarnations_(model.num_agents(), 0),
      replaced_(model.num_agents()),
      actions_(model.num_agents()),
      created_(Clock::now()) {
  transport_.subscribe(transport::Topic::kActuation);
  transport_.subscribe(transport::Topic::kHeartbeat);
  transport_.subscribe(transport::Topic::kStatus);  // the arbiter's "done"
}

void WorldNode::poll(Clock::time_point now) {
  for (const transport::HeartbeatMsg& h : transport_.take<transport::HeartbeatMsg>()) {
    if (h.mission != model_.identity()) {
      if (h.state == transport::HeartbeatState::kReady) refuse(h.process, h.mission);
      continue;
    }
    if (options_.expect.count(h.process) && ready_.insert(h.process).second)
      events_.info(h.process + " is ready");
    heard_agent(h);
  }
  for (const transport::StatusMsg& s : transport_.take<transport::StatusMsg>()) {
    const auto line = transport::read_status(s);
    if (!line || !gate_.admit(*line)) continue;
    if (std::holds_alternative<transport::ArbiterDone>(line->event) && line->process == "arbiter" &&
        ended_)
      arbiter_done_ = true;
  }
  if (ended_) {
    if (handshake_over_) return;
    if (arbiter_done_ || options_.end_handshake.count() == 0) {
      handshake_over_ = true;
    } else if (now - ended_at_ >= options_.end_handshake) {
      events_.warn("the arbiter did not announce it was done within " +
                   std::to_string(options_.end_handshake.count()) + " ms of the end");
      handshake_over_ = true;
    } else if (now - sensing_sent_ >= options_.resend_period) {
      publish_end();
      publish_step();
    }
    return;
  }
  if (!started_) {
    bool all = true;
    for (const std::string& name : options_.expect) all = all && ready_.count(name) > 0;
    if (all && !all_ready_) all_ready_ = now;
    if (all && now - *all_ready_ >= options_.settle) {
      start(now);
    } else if (all) {
      return;
    } else if (now - created_ > options_.start_timeout) {
      std::string missing;
      for (const std::string& name : options_.expect)
        if (!ready_.count(name)) missing += (missing.empty() ? "" : ", ") + name;
      events_.error("not every process came up within " +
                    std::to_string(options_.start_timeout.count()) + " ms: missing " + missing);
      end("aborted");
      return;
    }
  }
  if (held_) {
    if (!options_.may_open(step_)) return;  // nothing of step_ goes out before it opens
    held_ = false;
    progressed(now);
    open_step();
  }
  if (started_ && now - last_progress() > options_.idle_timeout) {
    events_.error("no complete actuation for step " + std::to_string(step_) + " within " +
                  std::to_string(options_.idle_timeout.count()) + " ms: aborting the mission");
    end("aborted");
    return;
  }
  if (started_ && now - sensing_sent_ >= options_.resend_period) {
    ++resends_;
    publish_step();
  }
  for (const transport::ActuationMsg& m : transport_.take<transport::ActuationMsg>()) {
    if (!started_ || m.step != step_) {
      ++counters_.out_of_order;
      events_.warn("actuation of agent " + std::to_string(m.agent) + " for step " +
                   std::to_string(m.step) + " while step " + std::to_string(step_) +
                   " is open: dropped");
      continue;
    }
    if (m.agent >= model_.num_agents() || m.action >= model_.num_local_actions(m.agent)) {
      ++counters_.malformed;
      events_.warn("actuation of agent " + std::to_string(m.agent) + " with local action " +
                   std::to_string(m.action) + ": no such agent or action, dropped");
      continue;
    }
    if (m.incarnation != incarnations_[m.agent]) {
      ++counters_.superseded;
      events_.warn("actuation of agent " + std::to_string(m.agent) + " for step " +
                   std::to_string(m.step) + " from incarnation " +
                   transport::hex_digest(m.incarnation) + ", the step is open to " +
                   transport::hex_digest(incarnations_[m.agent]) + ": dropped");
      continue;
    }
    if (actions_[m.agent]) {
      ++counters_.duplicate;
      events_.warn("second actuation of agent " + std::to_string(m.agent) + " for step " +
                   std::to_string(m.step) + ": dropped");
      continue;
    }
    ++counters_.accepted;
    actions_[m.agent] = m.action;
    bool complete = true;
    for (const auto& a : actions_) complete = complete && a.has_value();
    if (complete) {
      std::vector<std::size_t> local;
      for (const auto& a : actions_) local.push_back(*a);
      apply(model_.joint_action(local), now);
      if (ended_) return;
    }
  }
}

void WorldNode::start(Clock::time_point now) {
  started_ = true;
  progressed(now);
  events_.info("every process is up: starting the mission (seed " + std::to_string(options_.seed) +
               ")");
  // The truth holds the open step's sensing (the grid's b_0 observation is taken at the start
  // cells).
  if (const auto outcome = outcome_of(truth_.get())) {
    end(*outcome);
    publish_step();
    return;
  }
  publish_step_status();
  publish_step();
}

void WorldNode::refuse(const std::string& process, std::uint64_t theirs) {
  // Never merged into the mission: its samples carry the other identity and every receiver drops
  // them. The refusal goes out on every ready heartbeat (the first may precede the match of its
  // reader).
  if (refused_.insert({process, theirs}).second)
    events_.error(process + " was started for mission " + transport::hex_digest(theirs) +
                  ", this mission is " + mine_ + " (other model or spec files): refused");
  transport::ClockMsg m;
  m.mission = model_.identity();
  m.event = transport::ClockEvent::kRefused;
  m.step = step_;
  m.process = process;
  m.theirs = theirs;
  transport_.publish(m);
}

void WorldNode::heard_agent(const transport::HeartbeatMsg& h) {
  const std::optional<std::string_view> name = transport::agent_of(h.process);
  if (!name) return;
  const auto agent = model_.agent_index(std::string(*name));
  if (!agent || h.incarnation == incarnations_[*agent] || replaced_[*agent].count(h.incarnation))
    return;
  // Mid-mission only an ALIVE heartbeat, the one that brings a lost agent back at the arbiter: the
  // arbiter, reading the same sample first, then knows it is back before its next step opens.
  if (started_ && h.state != transport::HeartbeatState::kAlive) return;
  if (incarnations_[*agent] != 0) replaced_[*agent].insert(incarnations_[*agent]);
  incarnations_[*agent] = h.incarnation;
  if (!started_ || ended_ || held_) return;  // the next step opens to it
  // A restarted agent: the open step is opened again, to it alone of its name. Its old process's
  // actuation, if still under way, is dropped; nothing from before its start names it.
  events_.info(h.process + " is a new incarnation (" + transport::hex_digest(h.incarnation) +
               "): step " + std::to_string(step_) + " is opened to it");
  publish_step_status();
}

void WorldNode::publish_step_status() {
  transport::ClockMsg m;
  m.mission = model_.identity();
  m.event = transport::ClockEvent::kStep;
  m.step = step_;
  m.agent_incarnations = incarnations_;
  transport_.publish(m);
}

void WorldNode::publish_step() {
  sensing_sent_ = Clock::now();
  if (truth_ == nullptr || !truth_->observation()) {
    // Nothing to sense before the first action (a flat model), or the robots sense (external): the
    // clock alone opens the step, so it is what goes out again.
    if (!ended_) publish_step_status();
    return;
  }
  const sim::JointObservation& z = *truth_->observation();
  for (std::size_t i = 0; i < z.size(); ++i)
    transport_.publish(services::to_sensing(model_, step_, static_cast<std::uint32_t>(i), z[i]));
}

void WorldNode::apply(std::size_t joint_action, Clock::time_point now) {
  progressed(now);
  if (options_.on_executed) options_.on_executed(step_, joint_action);
  if (truth_ != nullptr) truth_->execute(joint_action);
  ++step_;
  for (auto& a : actions_) a.reset();
  std::optional<std::string> outcome = outcome_of(truth_.get());
  if (!outcome && step_ >= model_.step_limit()) outcome = sim::to_string(model_.outcome_at_limit());
  if (outcome) {
    // The end first, then the last sensing: the belief of the final positions still gets computed
    // (the safety counters judge it, as run_mission does), but nobody decides on it.
    end(*outcome);
    publish_step();
    return;
  }
  if (options_.may_open && !options_.may_open(step_)) {
    held_ = true;
    events_.info("holding before step " + std::to_string(step_) + " for the launcher");
    return;
  }
  open_step();
}

void WorldNode::open_step() {
  publish_step_status();
  publish_step();
}

bool WorldNode::done() const {
  return ended_ && (options_.end_handshake.count() == 0 || handshake_over_);
}

void WorldNode::end(const std::string& outcome) {
  ended_ = true;
  ended_at_ = Clock::now();
  outcome_ = outcome;
  events_.info("mission ended: " + outcome + " after " + std::to_string(step_) + " steps");
  publish_end();
}

void WorldNode::publish_end() {
  transport::ClockMsg m;
  m.mission = model_.identity();
  m.event = transport::ClockEvent::kEnd;
  m.step = step_;
  m.outcome = clock_outcome(outcome_);
  transport_.publish(m);
}

}  // namespace beliefguard::agents
