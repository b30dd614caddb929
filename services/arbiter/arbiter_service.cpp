// The arbiter's step: gather b^t, the proposal and the world's go-ahead for step t; decide as
// run_mission does; command; log. Fallback with the reason when the deadline passes first.
#include "arbiter_service.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <variant>

#include "beliefguard/transport/process_names.hpp"
#include "mission_codec.hpp"
#include "ros_views.hpp"

namespace beliefguard::services {
namespace {

// Memory must not grow with the steps: nothing older than the DDS histories (1000 samples) can
// still arrive, so steps this far back are forgotten (their digests and belief-safety judgement).
constexpr std::uint32_t kRemembered = 2048;

// CommandMsg carries finite numbers only (the transport rejects others).
double finite_or(double x, double otherwise) { return std::isfinite(x) ? x : otherwise; }

std::string joined(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : separator) + i;
  return out;
}

}  // namespace

ArbiterService::ArbiterService(const sim::MissionModel& model,
                               ArbiterOptions options,
                               transport::Transport& transport,
                               std::ostream* decision_log,
                               const DecisionLogState* resume)
    : model_(model),
      options_(std::move(options)),
      transport_(transport),
      fallback_(model.fallback_policy()),
      paper_(model.lookahead() == Lookahead::kPaper),
      heartbeat_(
          "arbiter",
          model.identity(),
          Heartbeat::Liveness::kWatched,
          {transport::Topic::kClock, transport::Topic::kBelief, transport::Topic::kProposal}),
      gate_("arbiter", model.identity()),
      journal_(model, decision_log),
      liveness_(model.agent_names(),
                options_.agent_lease,
                transport::hex_digest(heartbeat_.incarnation()),
                resume != nullptr) {
  transport_.subscribe(transport::Topic::kBelief);
  transport_.subscribe(transport::Topic::kProposal);
  transport_.subscribe(transport::Topic::kStatus);  // the replicas' digests
  transport_.subscribe(transport::Topic::kClock);
  transport_.subscribe(transport::Topic::kHeartbeat);
  if (paper_) transport_.subscribe(transport::Topic::kObservation);
  if (resume) {
    resume_from(*resume);
  } else {
    journal_.start(
        start_line(model_, fallback_, options_.scenario, options_.seed, options_.step_timeout));
  }
}

void ArbiterService::resume_from(const DecisionLogState& state) {
  check_resumable(state, start_line(model_, fallback_, options_.scenario, options_.seed,
                                    options_.step_timeout));
  summary_ = summary_of(state);
  latched_ = latch_of(state);
  for (const LoggedDecision& d : state.decisions) close_step(d.command, d.belief_digest);
  safety_.resume(state.judged_through, state.h_at_start, state.belief_safety_violations);
  step_ = static_cast<std::uint32_t>(state.decisions.size());
  // A long log: only the recent steps' digests and proposals are kept.
  if (step_ > kRemembered) {
    inputs_.forget_before(step_ - kRemembered);
    safety_.forget_before(step_ - kRemembered);
  }
  republish_ = commands_to_republish(state, model_);
  if (paper_ && !state.decisions.empty() && !state.decisions.back().command.fallback)
    resume_previous_ = state.decisions.back().command.step;
  if (state.ended) {
    finished_ = true;
    events_.info("the decision log already holds the mission's end: nothing left to decide");
    return;
  }
  events_.info("resuming from the decision log: " + std::to_string(state.decisions.size()) +
               " decisions logged, next step " + std::to_string(step_) +
               (latched_ ? " (latched: " + latched_->reason + ")" : std::string()));
  journal_.write(LogResume{step_, summary_.decisions, state.resumes + 1});
}

void ArbiterService::poll(Clock::time_point now) {
  take_inputs(now);
  if (const auto refused = gate_.news()) events_.error(*refused + ": exiting");
  if (clock_.started) heartbeat_.start();
  heartbeat_.tick(transport_, now);
  // Itself, whether or not it reads its own samples.
  liveness_.heard_arbiter(transport::hex_digest(heartbeat_.incarnation()), now);
  // Resumed: the logged commands again (the new writer's transient-local history is empty; agents
  // and replicas ignore repeats), so a late joiner still gets the open step's command.
  for (const transport::CommandMsg& c : std::exchange(republish_, {})) transport_.publish(c);
  if (finished_) return;
  check_agents(now);
  while (try_decide(now)) {
    progressed(now);
    liveness_.mission_moved(now);
  }
  finish_when_over(now);
}

void ArbiterService::take_inputs(Clock::time_point now) {
  take_heartbeats(now);
  take_clock(now);
  take_status();
  for (const transport::BeliefMsg& m : transport_.take<transport::BeliefMsg>()) on_belief(m);
  take_proposals();
  if (paper_) take_observations();
}

void ArbiterService::take_heartbeats(Clock::time_point now) {
  for (const transport::HeartbeatMsg& h : transport_.take<transport::HeartbeatMsg>()) {
    if (!gate_.admit(h)) continue;
    const std::string incarnation = transport::hex_digest(h.incarnation);
    if (h.process == "arbiter") {
      liveness_.heard_arbiter(incarnation, now);
    } else if (const auto agent = transport::agent_of(h.process)) {
      if (const auto robot = model_.agent_index(std::string(*agent)))
        report(liveness_.heard_agent(*robot, h.process, incarnation,
                                     h.state == transport::HeartbeatState::kAlive, step_, now));
    }
  }
}

void ArbiterService::take_clock(Clock::time_point now) {
  const bool had_end = clock_.end_steps.has_value();
  for (const std::uint32_t opened : read_clock(transport_, gate_, clock_))
    if (inputs_.open(opened, step_, now)) liveness_.mission_moved(now);
  if (clock_.end_steps && !had_end) {
    end_seen_ = now;
    summary_.outcome = transport::to_string(clock_.outcome);
    summary_.steps = *clock_.end_steps;
  }
}

void ArbiterService::take_status() {
  for (const transport::StatusMsg& s : transport_.take<transport::StatusMsg>()) {
    const auto line = transport::read_status(s);
    if (!line || !gate_.admit(*line)) continue;
    if (const auto* d = std::get_if<transport::BeliefDigest>(&line->event))
      note_digest(d->step, d->replica, d->digest);
  }
}

void ArbiterService::take_proposals() {
  for (const transport::ProposalMsg& p : transport_.take<transport::ProposalMsg>()) {
    const ProposalFate fate = inputs_.add_proposal(p, step_, model_.num_joint_actions());
    if (!is_dropped(fate)) continue;
    ++summary_.dropped_proposals;
    warn_dropped(p, fate);
  }
}

void ArbiterService::warn_dropped(const transport::ProposalMsg& p, ProposalFate fate) {
  const std::string which = "proposal for step " + std::to_string(p.step) + " (joint action " +
                            std::to_string(p.joint_action);
  if (fate == ProposalFate::kDecided)
    events_.warn(which + ") arrived after the step was decided: dropped");
  else if (fate == ProposalFate::kOutOfRange)
    events_.warn(which + ") out of range: dropped");
  else if (fate == ProposalFate::kConflicting)
    events_.warn("a second, different proposal for step " + std::to_string(p.step) + " from " +
                 p.source + ": the first (from " + inputs_.find(p.step)->proposal->source +
                 ") stands");
}

void ArbiterService::take_observations() {
  for (const transport::ObservationMsg& m : transport_.take<transport::ObservationMsg>()) {
    if (m.step < step_) continue;
    std::optional<sim::LocalObservation> z = local_observation(model_, m, nullptr);
    if (z) inputs_.add_observation(m.step, m.agent, std::move(*z), model_.num_agents(), step_);
  }
}

void ArbiterService::note_digest(std::uint32_t step, std::uint32_t replica, std::uint64_t digest) {
  // A replica formed b^step: every agent's observation of that step exists, so the mission is not
  // stalled on a dead agent (a restarted arbiter may simply not have matched every endpoint yet),
  // and an agent lost at or before that step is back.
  if (inputs_.add_digest(step, replica, digest, step_)) liveness_.mission_moved(Clock::now());
  report(liveness_.belief_formed(step, replica, step_, Clock::now()));
  const std::optional<std::uint64_t> used = inputs_.used_digest(step);
  if (!used || *used == digest || latched_) return;
  latch({FallbackCause::kInconsistent, "inconsistent: replica " + std::to_string(replica) +
                                           " reported digest " + transport::hex_digest(digest) +
                                           " for step " + std::to_string(step) +
                                           ", the command used " + transport::hex_digest(*used)});
  events_.error(latched_->reason + "; every later step gets the fallback");
}

void ArbiterService::on_belief(const transport::BeliefMsg& m) {
  note_digest(m.step, m.replica, m.digest);
  // Belief safety (run_mission's count): every step's posterior, the final one included.
  if (safety_.needs(m.step)) {
    if (const auto b = belief_of(model_, m)) {
      safety_.judge(m.step, model_.h(*b), clock_.end_steps);
      summary_.belief_safety_violations = safety_.violations();
    }
  }
  if (resume_previous_ && m.step == *resume_previous_ && inputs_.used_digest(m.step) == m.digest) {
    if (auto b = belief_of(model_, m)) {
      previous_belief_ = std::move(b);
      previous_step_ = m.step;
      resume_previous_.reset();
    }
  }
  inputs_.add_belief(m, step_);
}

void ArbiterService::check_agents(Clock::time_point now) {
  report(liveness_.writers(transport_.alive_writers(transport::Topic::kBelief)));
  // After the world's end the agents finish and go quiet: that is no loss.
  if (!clock_.started || finished_ || clock_.end_steps) return;
  report(liveness_.check(step_, now));
}

void ArbiterService::report(const std::vector<LivenessNews>& news) {
  for (const LivenessNews& n : news) {
    events_.push(n.event);
    if (n.line) {
      if (std::holds_alternative<LogAgentLost>(*n.line)) ++summary_.agents_lost;
      if (std::holds_alternative<LogAgentClash>(*n.line)) ++summary_.agent_clashes;
      journal_.write(*n.line);
    }
    if (n.latch && !latched_) latch(*n.latch);
  }
}

void ArbiterService::latch(LatchedFallback fallback) {
  if (FallbackPolicy::latches(fallback.cause)) latched_ = std::move(fallback);
}

bool ArbiterService::try_decide(Clock::time_point now) {
  if (clock_.end_steps && step_ >= *clock_.end_steps) return false;
  StepInput* in = inputs_.find(step_);
  if (!in || !in->opened) return false;  // the world has not opened the step
  const bool observed = !paper_ || step_ == 0 || in->has_observations(model_.num_agents());
  StepConditions conditions;
  if (latched_) conditions.latched = latched_->cause;
  conditions.agent_lost = !liveness_.lost().empty();
  conditions.replicas_disagree = disagreeing_digests(*in).has_value();
  conditions.inputs_complete = in->belief && in->proposal && observed;
  conditions.deadline_passed = now - *in->opened >= options_.step_timeout;
  const StepVerdict verdict = FallbackPolicy::judge(conditions);
  if (verdict.action == StepVerdict::Action::kWait) return false;
  if (verdict.action == StepVerdict::Action::kFallBack) {
    const std::string reason = fallback_reason(verdict.cause, *in);
    if (!latched_ && FallbackPolicy::latches(verdict.cause)) {
      latch({verdict.cause, reason});
      events_.error(reason + "; every later step gets the fallback");
    }
    command_fallback(*in, verdict.cause, reason);
    return true;
  }
  std::string why;
  std::unique_ptr<sim::BeliefState> b = belief_of(model_, *in->belief, &why);
  if (!b) {
    command_fallback(*in, FallbackCause::kBeliefMismatch,
                     "inconsistent: belief of step " + std::to_string(step_) +
                         " does not fit the model: " + why);
    return true;
  }
  decide_step(*in, std::move(b));
  return true;
}

std::optional<std::string> ArbiterService::disagreeing_digests(const StepInput& in) const {
  if (in.digests.size() < 2) return std::nullopt;
  const auto& [first_replica, first] = *in.digests.begin();
  for (const auto& [replica, d] : in.digests)
    if (d != first)
      return "replica " + std::to_string(first_replica) + " " + transport::hex_digest(first) +
             ", replica " + std::to_string(replica) + " " + transport::hex_digest(d);
  return std::nullopt;
}

std::string ArbiterService::fallback_reason(FallbackCause cause, const StepInput& in) const {
  if (latched_) return latched_->reason;
  const std::string step = std::to_string(step_);
  if (cause == FallbackCause::kLost) {
    const std::vector<std::string> lost = liveness_.lost();
    return "lost: agent" + std::string(lost.size() > 1 ? "s " : " ") + joined(lost, ", ") +
           " silent longer than the " + std::to_string(options_.agent_lease.count()) + " ms lease";
  }
  if (cause == FallbackCause::kInconsistent)
    return "inconsistent: replicas disagree on the belief of step " + step + " (" +
           disagreeing_digests(in).value_or("") + ")";
  std::vector<std::string> missing;
  if (!in.belief) missing.push_back("the belief");
  if (!in.proposal) missing.push_back("the proposal");
  if (paper_ && step_ > 0 && !in.has_observations(model_.num_agents()))
    missing.push_back("the observations");
  return "late: " + joined(missing, " and ") + " of step " + step + " did not arrive within " +
         std::to_string(options_.step_timeout.count()) + " ms";
}

void ArbiterService::decide_step(StepInput& in, std::unique_ptr<sim::BeliefState> b) {
  const std::size_t proposed = in.proposal->joint_action;
  // The paper lookahead judges from b^{t−1} and z^t; the first decision has no previous step.
  sim::JointObservation z;
  std::optional<sim::PreviousBelief> previous;
  if (paper_ && step_ > 0 && previous_step_ && *previous_step_ + 1 == step_ && previous_belief_) {
    for (const auto& o : in.observations) z.push_back(*o);
    previous.emplace(sim::PreviousBelief{*previous_belief_, z});
  }
  const sim::MissionDecision d = model_.decide(*b, previous ? &*previous : nullptr, proposed);
  const DecisionReport& report = d.report;
  const std::size_t taken = report.action;
  const std::optional<double> margin = report.candidate(taken).margin;

  transport::CommandMsg c;
  c.step = step_;
  c.mission = model_.identity();
  c.joint_action = static_cast<std::uint32_t>(taken);
  c.local_actions = local_actions(model_, taken);
  c.proposed = static_cast<std::int32_t>(proposed);
  c.h = finite_or(d.h_min, 0.0);
  c.margin = finite_or(margin.value_or(std::numeric_limits<double>::lowest()),
                       std::numeric_limits<double>::lowest());
  c.filtered = taken != proposed;
  c.feasible = report.feasible;
  c.fallback = false;
  c.reason = report.reason;
  // Write-ahead: the line (with its check) is on disk before anyone can act on the command.
  journal_.decision(c, in, d, safety_);
  transport_.publish(c);
  publish_views(b.get(), c);
  summary_.count(c, report.feasible && !report.candidate(taken).admissible);
  const std::uint32_t decided = step_;
  close_step(c, in.belief->digest);  // drops `in`
  previous_belief_ = std::move(b);
  previous_step_ = decided;
}

void ArbiterService::command_fallback(StepInput& in,
                                      FallbackCause cause,
                                      const std::string& reason) {
  const std::size_t fallback = fallback_.commanded();
  transport::CommandMsg c;
  c.step = step_;
  c.mission = model_.identity();
  c.joint_action = static_cast<std::uint32_t>(fallback);
  c.local_actions = local_actions(model_, fallback);
  c.proposed = in.proposal ? static_cast<std::int32_t>(in.proposal->joint_action) : -1;
  c.filtered = !in.proposal || in.proposal->joint_action != fallback;
  c.feasible = false;
  c.fallback = true;
  c.reason = reason;
  journal_.fallback(c, in, cause, safety_);  // write-ahead, as every decision
  transport_.publish(c);
  publish_views(nullptr, c);
  events_.warn("step " + std::to_string(step_) + ": fallback commanded: " + reason);
  summary_.count(c, false);
  std::optional<std::uint64_t> used_digest;
  if (in.belief) used_digest = in.belief->digest;
  close_step(c, used_digest);  // drops `in`
  // The belief used next step must be b^{t} of a decided step; a fallback breaks the chain.
  previous_belief_.reset();
  previous_step_.reset();
}

// After the command, so ROS 2 tools cost the robots nothing. A fallback has no belief it trusts:
// its markers stand on the last map shown, without the robots.
void ArbiterService::publish_views(const sim::BeliefState* b, const transport::CommandMsg& c) {
  if (b != nullptr) {
    std::optional<sim::MapView> view = model_.map_view(*b);
    if (!view) return;
    shown_ = std::move(view);
  } else if (!shown_) {
    return;
  }
  const transport::ros::Time stamp = transport::ros::wall_clock_now();
  StepDecision decision;
  decision.step = c.step;
  if (c.proposed >= 0) decision.proposed = static_cast<std::size_t>(c.proposed);
  decision.taken = c.joint_action;
  decision.fallback = c.fallback;
  decision.reason = c.reason;
  if (b != nullptr) {
    transport_.publish(occupancy_grid(*shown_, stamp));
    transport_.publish(intervention_markers(model_, *shown_, decision, stamp));
  } else {
    sim::MapView robotless = *shown_;
    robotless.robot_cells.clear();
    transport_.publish(intervention_markers(model_, robotless, decision, stamp));
  }
}

void ArbiterService::close_step(const transport::CommandMsg& c,
                                std::optional<std::uint64_t> used_digest) {
  std::optional<std::uint32_t> proposal;
  if (c.proposed >= 0) proposal = static_cast<std::uint32_t>(c.proposed);
  inputs_.close(c.step, proposal, used_digest);
  if (options_.keep_history) {
    commanded_.push_back(c.joint_action);
    proposed_.push_back(c.proposed);
  }
  step_ = c.step + 1;
  if (step_ > kRemembered) {
    inputs_.forget_before(step_ - kRemembered);
    safety_.forget_before(step_ - kRemembered);
  }
}

void ArbiterService::finish_when_over(Clock::time_point now) {
  if (!clock_.end_steps || step_ < *clock_.end_steps) return;
  // Wait for the belief of the final positions (the safety counters judge it), within a deadline.
  const bool final_judged = safety_.judged(*clock_.end_steps);
  if (!final_judged && now - *end_seen_ <= options_.step_timeout) return;
  if (!final_judged)
    events_.warn("no belief of the final step " + std::to_string(*clock_.end_steps) +
                 " before the deadline");
  finish();
}

void ArbiterService::finish() {
  finished_ = true;
  journal_.end(summary_);
  events_.info("mission ended (" + summary_.outcome + ", " + std::to_string(summary_.steps) +
               " steps, " + std::to_string(summary_.interventions) + " interventions, " +
               std::to_string(summary_.fallbacks) + " fallbacks)");
  transport_.publish(transport::write_status(
      {"arbiter", model_.identity(),
       transport::ArbiterDone{summary_.decisions, summary_.interventions}}));
}

Health ArbiterService::health() const {
  Health h;
  const std::vector<std::string> lost = liveness_.lost();
  if (!gate_.refused().empty()) {
    h.level = 2;
    h.message = gate_.refused();
  } else if (latched_) {
    h.level = 2;
    h.message = "commanding the fallback at every step (fail closed)";
  } else if (!lost.empty()) {
    h.level = 1;
    h.message = "agent(s) lost: " + joined(lost, ", ");
  } else {
    h.message = "deciding step " + std::to_string(step_);
  }
  h.values = {{"decisions", std::to_string(summary_.decisions)},
              {"interventions", std::to_string(summary_.interventions)},
              {"fallbacks", std::to_string(summary_.fallbacks)},
              {"constraint violations", std::to_string(summary_.constraint_violations)},
              {"belief-safety violations", std::to_string(summary_.belief_safety_violations)},
              {"dropped proposals", std::to_string(summary_.dropped_proposals)}};
  return h;
}

}  // namespace beliefguard::services
