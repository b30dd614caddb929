// The belief replica's step: assemble z^t whole, then b^t = update(b^{t−1}, a^{t−1}, z^t) (eq. 1);
// re-publish the newest b^t while waiting; catch up from another replica's snapshot when started
// late.
#include "belief_service.hpp"

#include <algorithm>

#include "beliefguard/transport/process_names.hpp"
#include "mission_codec.hpp"

namespace beliefguard::services {

BeliefService::BeliefService(const sim::MissionModel& model,
                             BeliefOptions options,
                             transport::Transport& transport)
    : model_(model),
      options_(options),
      transport_(transport),
      newest_observation_(model.num_agents()),
      heartbeat_(
          transport::replica_process(options.replica),
          model.identity(),
          Heartbeat::Liveness::kUntilStart,
          {transport::Topic::kClock, transport::Topic::kCommand, transport::Topic::kObservation}),
      gate_(transport::replica_process(options.replica), model.identity()) {
  transport_.subscribe(transport::Topic::kObservation);
  transport_.subscribe(transport::Topic::kCommand);
  transport_.subscribe(transport::Topic::kStatus);
  transport_.subscribe(transport::Topic::kClock);
  // The other replicas' snapshots, for catching up (TRANSIENT_LOCAL: a late reader gets the
  // newest).
  transport_.subscribe(transport::Topic::kBelief);
}

void BeliefService::poll(Clock::time_point now) {
  for (const transport::StatusMsg& s : transport_.take<transport::StatusMsg>()) {
    const auto line = transport::read_status(s);
    if (!line || !gate_.admit(*line)) continue;
    if (const auto* digest = std::get_if<transport::BeliefDigest>(&line->event))
      on_peer_belief(digest->replica, digest->step);
  }
  const bool had_end = clock_.end_steps.has_value();
  read_clock(transport_, gate_, clock_);
  if (clock_.end_steps && !had_end) end_seen_ = now;
  if (const auto refused = gate_.news()) events_.error(*refused + ": exiting");
  if (clock_.started) heartbeat_.start();
  heartbeat_.tick(transport_, now);

  for (const transport::ObservationMsg& m : transport_.take<transport::ObservationMsg>())
    on_observation(m);
  for (const transport::CommandMsg& c : transport_.take<transport::CommandMsg>()) on_command(c);
  for (const transport::BeliefMsg& m : transport_.take<transport::BeliefMsg>()) on_belief(m, now);
  while (!failed_ && (try_consume(now) || try_adopt(now))) progressed(now);
  if (failed_ || stalled_ || ended_on_snapshot_) return;
  if (check_behind(now))
    while (!failed_ && try_adopt(now)) progressed(now);
  if (clock_.end_steps && next_step_ > *clock_.end_steps && !own_belief_ && updates_ > 0 &&
      catch_up_.from_replica) {
    // It served the mission and ends on the verified final belief: behind, not broken.
    events_.warn("the mission ended at step " + std::to_string(*clock_.end_steps) +
                 " while this replica was catching up: it ends on replica " +
                 std::to_string(*catch_up_.from_replica) + "'s verified b^" +
                 std::to_string(next_step_ - 1));
    ended_on_snapshot_ = true;
    return;
  }
  if (clock_.end_steps && next_step_ > *clock_.end_steps && !own_belief_) {
    stalled_ = true;
    events_.error("the mission ended at step " + std::to_string(*clock_.end_steps) +
                  " before this replica caught up (it had only adopted the snapshot b^" +
                  std::to_string(next_step_ - 1) + "): stopping");
    return;
  }
  if (clock_.end_steps && next_step_ <= *clock_.end_steps &&
      now - *end_seen_ > options_.end_grace) {
    stalled_ = true;
    events_.error(
        "the mission ended at step " + std::to_string(*clock_.end_steps) +
        " but this replica could not form b^" + std::to_string(next_step_) + " (inputs missing" +
        (own_belief_ ? std::string() : std::string(", and no snapshot to catch up from")) +
        "): stopping");
    return;
  }
  if (published_ && options_.republish.count() > 0 && now - published_at_ >= options_.republish) {
    transport_.publish(*published_);
    published_at_ = now;
    ++republished_;
  }
}

void BeliefService::on_observation(const transport::ObservationMsg& m) {
  const std::string where =
      "observation of agent " + std::to_string(m.agent) + " for step " + std::to_string(m.step);
  std::string why;
  std::optional<sim::LocalObservation> z = local_observation(model_, m, &why);
  if (!z) {
    ++counters_.malformed;
    events_.warn(where + " malformed (" + why + "): dropped");
    return;
  }
  auto& newest = newest_observation_[m.agent];
  if (catch_up_.snapshot_step && m.step <= *catch_up_.snapshot_step) {
    ++counters_.superseded;  // the adopted snapshot already holds it
    return;
  }
  if (m.step < next_step_) {
    ++counters_.duplicate;
    events_.warn(where + ": that step was already consumed, dropped");
    return;
  }
  // Catching up, the replica does not know where the mission is (the world's status history may
  // still be arriving): it keeps the newest `catch_up_window` steps it heard of instead of dropping
  // what is ahead. A replica that started with the mission drops a step far ahead as out of order.
  // One that is catching up, or caught up from a snapshot, keeps what is ahead (bounded): its
  // command history can arrive well behind the live observations.
  const bool catching_up = (heard_snapshot_ && !own_belief_) || catch_up_.snapshots_adopted > 0;
  if (!catching_up && m.step >= next_step_ + options_.window) {
    ++counters_.out_of_order;
    events_.warn(where + " while assembling step " + std::to_string(next_step_) +
                 ": too far ahead, dropped");
    return;
  }
  // Only a step this replica keeps is evidence that the agent's earlier ones are lost (each
  // writer's order holds): one dropped as too far ahead proves nothing — a single such sample (a
  // forged one) would otherwise make every replica give its belief up at once. A replica that is
  // really that far behind learns it from the others' digests (check_behind).
  if (!newest || m.step > *newest) newest = m.step;
  if (catching_up && m.step + options_.catch_up_window <= *newest) {
    ++counters_.superseded;  // older than the newest steps kept: a snapshot will cover it
    return;
  }
  auto& slots = observations_[m.step];
  slots.resize(model_.num_agents());
  if (slots[m.agent]) {
    ++counters_.duplicate;
    events_.warn(where + ": already held, dropped");
    return;
  }
  ++counters_.accepted;
  slots[m.agent] = std::move(*z);
  if (catching_up) {
    // Bounded: steps older than the newest `catch_up_window` are given up.
    const std::uint32_t newest_any = observations_.rbegin()->first;
    while (!observations_.empty() &&
           observations_.begin()->first + options_.catch_up_window <= newest_any) {
      for (const auto& slot : observations_.begin()->second) {
        if (!slot) continue;
        --counters_.accepted;
        ++counters_.superseded;
      }
      observations_.erase(observations_.begin());
    }
  }
}

void BeliefService::on_command(const transport::CommandMsg& c) {
  if (c.joint_action >= model_.num_joint_actions()) {
    events_.warn("command for step " + std::to_string(c.step) + " names joint action " +
                 std::to_string(c.joint_action) + ": out of range, dropped");
    return;
  }
  if (!newest_command_ || c.step > *newest_command_) newest_command_ = c.step;
  if (c.step + 1 < next_step_)
    return;  // a^{t} is needed only for b^{t+1}; older ones arrive as history
  const auto [it, inserted] = commands_.emplace(c.step, c.joint_action);
  if (!inserted && it->second != c.joint_action)
    events_.error("two different commands for step " + std::to_string(c.step) + " (" +
                  std::to_string(it->second) + ", " + std::to_string(c.joint_action) +
                  "): keeping the first");
}

void BeliefService::on_belief(const transport::BeliefMsg& m, Clock::time_point now) {
  // Its own samples (a reader in the writer's participant receives them) are no snapshot.
  if (m.replica == options_.replica) return;
  if (m.step < next_step_ || (snapshot_ && m.step <= snapshot_->msg.step)) return;
  std::string why;
  std::unique_ptr<sim::BeliefState> b = belief_of(model_, m, &why);
  if (b && transport::belief_digest(m.values) != m.digest)
    why = "digest " + transport::hex_digest(m.digest) + " does not match its values (" +
          transport::hex_digest(transport::belief_digest(m.values)) + ")";
  if (!b || !why.empty()) {
    ++catch_up_.snapshots_rejected;
    events_.warn("snapshot b^" + std::to_string(m.step) + " of replica " +
                 std::to_string(m.replica) + " rejected: " + why);
    return;
  }
  snapshot_ = Snapshot{m, std::move(b)};
  heard_snapshot_ = true;
  if (!usable_since_) usable_since_ = now;
}

void BeliefService::on_peer_belief(std::uint32_t replica, std::uint32_t step) {
  if (replica == options_.replica) return;  // its own (this or an earlier incarnation's)
  if (!newest_peer_step_ || step > *newest_peer_step_) newest_peer_step_ = step;
}

bool BeliefService::check_behind(Clock::time_point now) {
  // An input of the next step known lost (a later sample of its writer arrived, e.g. beyond the
  // window after a hiccup): this replica can never form that step. Give up at once, snapshot in
  // hand or not — withdrawn, its own reader hears the others' snapshots, and the readers take the
  // standby's beliefs.
  if (own_belief_ && missed_input(next_step_)) {
    give_up_own_belief("an input of step " + std::to_string(next_step_) + " was lost");
    return true;
  }
  if (!own_belief_ || !newest_peer_step_ || *newest_peer_step_ < next_step_ ||
      (clock_.end_steps && next_step_ > *clock_.end_steps)) {
    behind_since_.reset();
    return false;
  }
  // Measured per step: a replica that keeps forming steps a moment after a faster peer is not
  // behind.
  if (!behind_since_ || behind_step_ != next_step_) {
    behind_since_ = now;
    behind_step_ = next_step_;
  }
  if (now - *behind_since_ < options_.behind_grace) return false;
  give_up_own_belief("behind: another replica announced b^" + std::to_string(*newest_peer_step_) +
                     " while this one has not formed b^" + std::to_string(next_step_) + " for " +
                     std::to_string(options_.behind_grace.count()) + " ms");
  return true;
}

void BeliefService::give_up_own_belief(const std::string& why) {
  own_belief_ = false;
  behind_since_.reset();
  published_.reset();  // nothing is published while catching up, not even a re-publish
  ++catch_up_.fell_behind;
  // Hand the belief topic to a replica that is current: the readers' exclusive ownership would keep
  // this writer (Cyclone DDS until its lease lapses, i.e. never while the process lives), and this
  // replica's own reader would keep dropping the other replicas' snapshots it now needs.
  transport_.withdraw(transport::Topic::kBelief);
  events_.warn(
      why +
      ": catching up again from a snapshot (belief writer withdrawn, nothing published meanwhile)");
  announce(transport::ReplicaBehind{options_.replica, next_step_});
}

void BeliefService::announce(transport::StatusEvent event) {
  transport_.publish(transport::write_status({name(), model_.identity(), event}));
}

bool BeliefService::missed_input(std::uint32_t t) const {
  const auto obs = observations_.find(t);
  for (std::size_t i = 0; i < newest_observation_.size(); ++i) {
    const bool held = obs != observations_.end() && obs->second[i].has_value();
    if (!held && newest_observation_[i] && *newest_observation_[i] > t) return true;
  }
  return t > 0 && !commands_.count(t - 1) && newest_command_ && *newest_command_ > t - 1;
}

bool BeliefService::try_adopt(Clock::time_point now) {
  if (!snapshot_ || snapshot_->msg.step < next_step_ || !usable_since_) return false;
  // A snapshot b^s whose next step is already known lost is no use: adopting it would only start
  // the next retry. Joining a fast mission, the belief history arrives step by step behind the live
  // observations; the replica waits for a snapshot it can go on from (one at the live edge) instead
  // of chasing the history one snapshot at a time.
  if (missed_input(snapshot_->msg.step + 1)) return false;
  // A replica with a belief of its own adopts nothing: it first gives its beliefs up (check_behind,
  // when an input is known lost or the others are ahead) and then catches up, publishing nothing
  // until it has formed a step itself.
  if (own_belief_) return false;
  if (!missed_input(next_step_) && now - *usable_since_ < options_.catch_up_grace) return false;
  const std::uint32_t s = snapshot_->msg.step;
  belief_ = std::move(snapshot_->belief);
  next_step_ = s + 1;
  for (auto it = observations_.begin(); it != observations_.end() && it->first <= s;) {
    for (const auto& slot : it->second) {
      if (!slot) continue;
      --counters_.accepted;
      ++counters_.superseded;
    }
    it = observations_.erase(it);
  }
  commands_.erase(commands_.begin(), commands_.lower_bound(s));
  ++catch_up_.snapshots_adopted;
  catch_up_.from_replica = snapshot_->msg.replica;
  catch_up_.snapshot_step = s;
  events_.info(
      "catching up: adopted replica " + std::to_string(snapshot_->msg.replica) + "'s snapshot b^" +
      std::to_string(s) + " (digest " + transport::hex_digest(snapshot_->msg.digest) +
      ", verified); next step " + std::to_string(s + 1) +
      (catch_up_.snapshots_adopted > 1 ? " (retry: the step after the last one was missed)" : ""));
  snapshot_.reset();
  usable_since_.reset();
  return true;
}

bool BeliefService::try_consume(Clock::time_point now) {
  const std::uint32_t t = next_step_;
  // b^0 of a model without z^0 (a flat one) is its prior; the grid's b^0 updates the prior with the
  // first observation, taken with every robot staying (joint action 0).
  const bool observed = t > 0 || model_.observes_at_start();
  sim::JointObservation z;
  if (observed) {
    const auto obs = observations_.find(t);
    if (obs == observations_.end()) return false;
    for (const auto& slot : obs->second)
      if (!slot) return false;  // never half a step
    for (const auto& slot : obs->second) z.push_back(*slot);
  }
  std::size_t action = 0;
  if (t > 0) {
    const auto cmd = commands_.find(t - 1);
    if (cmd == commands_.end()) return false;
    action = cmd->second;
  }
  std::unique_ptr<sim::BeliefState> next =
      !observed ? model_.prior() : model_.update(belief_ ? *belief_ : *model_.prior(), action, z);
  if (!next) {
    failed_ = true;
    std::string agents;
    for (std::size_t i = 0; i < z.size(); ++i)
      agents += (i ? ", " : "") + model_.agent_names()[i] +
                (std::holds_alternative<std::uint32_t>(z[i])
                     ? " " + std::to_string(std::get<std::uint32_t>(z[i]))
                     : "");
    events_.error("the observation of step " + std::to_string(t) + " (agents " + agents +
                  ") is impossible under the model after joint action " + std::to_string(action) +
                  ": this replica stops forming beliefs (fail closed)");
    announce(transport::ReplicaFailed{t, transport::ReplicaFailure::kImpossibleObservation});
    return false;
  }
  belief_ = std::move(next);
  const transport::BeliefMsg msg = make_belief_msg(
      model_, *belief_, t, t == 0 ? -1 : static_cast<std::int32_t>(action), options_.replica);
  if (!own_belief_) {
    own_belief_ = true;
    snapshot_.reset();
    usable_since_.reset();
    if (catch_up_.snapshot_step) {
      catch_up_.first_own_step = t;
      events_.info("caught up: from replica " + std::to_string(*catch_up_.from_replica) +
                   "'s snapshot b^" + std::to_string(*catch_up_.snapshot_step) +
                   ", first own belief b^" + std::to_string(t) + " (digest " +
                   transport::hex_digest(msg.digest) + ")");
      announce(transport::ReplicaCaughtUp{options_.replica, *catch_up_.from_replica,
                                          *catch_up_.snapshot_step, t, msg.digest});
    }
  }
  transport_.publish(msg);
  published_ = msg;
  published_at_ = now;
  // The digest also travels on the shared status topic: with exclusive ownership on the belief
  // topic only the owner's samples arrive, yet the arbiter must see every replica's digest.
  announce(transport::BeliefDigest{options_.replica, t, msg.digest});
  ++updates_;
  observations_.erase(observations_.begin(), observations_.upper_bound(t));
  commands_.erase(commands_.begin(), commands_.lower_bound(t));
  next_step_ = t + 1;
  if (snapshot_ && snapshot_->msg.step < next_step_) {
    snapshot_.reset();
    usable_since_.reset();
  }
  return true;
}

Health BeliefService::health() const {
  Health h;
  if (!gate_.refused().empty()) {
    h.level = 2;
    h.message = gate_.refused();
  } else if (failed_) {
    h.level = 2;
    h.message = "stopped forming beliefs at step " + std::to_string(next_step_) +
                ": an impossible observation (fail closed)";
  } else if (!own_belief_ && next_step_ > 0) {
    h.level = 1;
    h.message = "catching up at step " + std::to_string(next_step_);
  } else {
    h.message = next_step_ == 0 ? "waiting for b^0" : "formed b^" + std::to_string(next_step_ - 1);
  }
  h.values = {{"next step", std::to_string(next_step_)},
              {"updates", std::to_string(updates_)},
              {"republished", std::to_string(republished_)}};
  return h;
}

}  // namespace beliefguard::services
