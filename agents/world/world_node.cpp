// The world simulator's step: apply the joint action once every robot's actuation arrived, move,
// sense, judge the outcome exactly as run_mission does.
#include "world_node.hpp"

#include "grid_codec.hpp"
#include "status.hpp"

namespace beliefguard::agents {

using services::Clock;

namespace {
std::optional<std::string> outcome_of(const sim::GridTruth& truth) {
  if (const std::optional<sim::Outcome> o = truth.outcome()) return std::string(sim::to_string(*o));
  return std::nullopt;
}
}  // namespace

WorldNode::WorldNode(const grid::GridModel& model,
                     const sim::MissionSettings& settings,
                     WorldOptions options,
                     transport::Transport& transport)
    : model_(model),
      settings_(settings),
      options_(std::move(options)),
      transport_(transport),
      truth_(model, options_.seed),
      moves_(model.num_robots()),
      created_(Clock::now()) {
  transport_.subscribe(transport::Topic::kActuation);
  transport_.subscribe(transport::Topic::kStatus);
}

void WorldNode::poll(Clock::time_point now) {
  for (const transport::StatusMsg& s : transport_.take_status()) {
    const auto fields = services::parse_status(s.data);
    if (!fields) continue;
    const std::string event = services::status_text(*fields, "event");
    const std::string who = services::status_text(*fields, "process");
    if (event == "done" && who == "arbiter" && ended_) arbiter_done_ = true;
    if (event != "ready") continue;
    if (options_.expect.count(who) && ready_.insert(who).second) events_.info(who + " is ready");
  }
  if (ended_) {
    if (handshake_over_) return;
    if (arbiter_done_ || options_.end_handshake.count() == 0) {
      handshake_over_ = true;
    } else if (now - ended_at_ >= options_.end_handshake) {
      events_.warn("the arbiter did not announce it was done within " + std::to_string(options_.end_handshake.count()) +
                   " ms of the end");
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
      events_.error("not every process came up within " + std::to_string(options_.start_timeout.count()) +
                    " ms: missing " + missing);
      end("aborted");
      return;
    }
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
  for (const transport::ActuationMsg& m : transport_.take_actuations()) {
    if (!started_ || m.step != step_) {
      ++counters_.out_of_order;
      events_.warn("actuation of robot " + std::to_string(m.agent) + " for step " + std::to_string(m.step) +
                   " while step " + std::to_string(step_) + " is open: dropped");
      continue;
    }
    if (m.agent >= model_.num_robots()) {
      ++counters_.malformed;
      events_.warn("actuation of robot " + std::to_string(m.agent) + ": no such robot, dropped");
      continue;
    }
    if (moves_[m.agent]) {
      ++counters_.duplicate;
      events_.warn("second actuation of robot " + std::to_string(m.agent) + " for step " + std::to_string(m.step) +
                   ": dropped");
      continue;
    }
    ++counters_.accepted;
    moves_[m.agent] = static_cast<grid::Move>(m.move);
    bool complete = true;
    for (const auto& mv : moves_) complete = complete && mv.has_value();
    if (complete) {
      std::vector<grid::Move> joint;
      for (const auto& mv : moves_) joint.push_back(*mv);
      apply(services::compose_joint_action(joint), now);
      if (ended_) return;
    }
  }
}

void WorldNode::start(Clock::time_point now) {
  started_ = true;
  progressed(now);
  events_.info("every process is up: starting the mission (seed " + std::to_string(options_.seed) + ")");
  // b_0's observation is taken where the robots start, as in run_mission.
  z_ = truth_.sense();
  if (const auto outcome = outcome_of(truth_)) {
    end(*outcome);
    publish_step();
    return;
  }
  transport_.publish(transport::StatusMsg{
      services::format_status({{"process", "world"}, {"event", "step"}, {"step", std::to_string(step_)}})});
  publish_step();
}

void WorldNode::publish_step() {
  sensing_sent_ = Clock::now();
  for (std::size_t i = 0; i < z_.robots.size(); ++i)
    transport_.publish(services::to_sensing(step_, static_cast<std::uint32_t>(i), z_.robots[i]));
}

void WorldNode::apply(std::size_t joint_action, Clock::time_point now) {
  progressed(now);
  if (options_.on_executed) options_.on_executed(step_, joint_action);
  truth_.move(joint_action);
  z_ = truth_.sense();
  ++step_;
  for (auto& mv : moves_) mv.reset();
  std::optional<std::string> outcome = outcome_of(truth_);
  if (!outcome && step_ >= settings_.step_limit) outcome = "timeout";
  if (outcome) {
    // The end first, then the last sensing: the belief of the final positions still gets computed
    // (the safety counters judge it, as run_mission does), but nobody decides on it.
    end(*outcome);
    publish_step();
    return;
  }
  transport_.publish(transport::StatusMsg{
      services::format_status({{"process", "world"}, {"event", "step"}, {"step", std::to_string(step_)}})});
  publish_step();
}

bool WorldNode::done() const { return ended_ && (options_.end_handshake.count() == 0 || handshake_over_); }

void WorldNode::end(const std::string& outcome) {
  ended_ = true;
  ended_at_ = Clock::now();
  outcome_ = outcome;
  events_.info("mission ended: " + outcome + " after " + std::to_string(step_) + " steps");
  publish_end();
}

void WorldNode::publish_end() {
  transport_.publish(transport::StatusMsg{services::format_status(
      {{"process", "world"}, {"event", "end"}, {"outcome", outcome_}, {"steps", std::to_string(step_)}})});
}

}  // namespace beliefguard::agents
