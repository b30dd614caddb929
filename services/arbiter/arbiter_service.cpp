// The arbiter's step: gather b^t, the proposal and the world's go-ahead for step t; decide as
// run_mission does; command; log. Fallback with the reason when the deadline passes first.
#include "arbiter_service.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <utility>

#include "mission_codec.hpp"

namespace beliefguard::services {
namespace {

constexpr std::size_t kRepublishDepth = 1000;
constexpr std::chrono::milliseconds kResumeDiscoveryGrace{5000};
// Two incarnations of one agent both heard for this long are two live processes, not a restart (its
// heartbeat period is 250 ms: a sample in flight from the killed one overlaps by far less).
constexpr std::chrono::milliseconds kClashOverlap{750};

// CommandMsg carries finite numbers only (the transport rejects others).
double finite_or(double x, double otherwise) { return std::isfinite(x) ? x : otherwise; }

// Each agent's local action, by name.
std::vector<std::string> moves(const sim::MissionModel& model, std::size_t a) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < model.num_agents(); ++i)
    out.push_back(model.local_action_name(i, model.local_action(a, i)));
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
      log_(decision_log),
      paper_(model.lookahead() == Lookahead::kPaper),
      incarnations_(options_.agent_lease, kClashOverlap),
      heartbeat_("arbiter", model.identity(), Heartbeat::Liveness::kWatched),
      gate_("arbiter", model.identity()) {
  transport_.subscribe(transport::Topic::kBelief);
  transport_.subscribe(transport::Topic::kProposal);
  transport_.subscribe(transport::Topic::kStatus);  // the replicas' digests
  transport_.subscribe(transport::Topic::kClock);
  transport_.subscribe(transport::Topic::kHeartbeat);
  if (paper_) transport_.subscribe(transport::Topic::kObservation);
  agents_.resize(model_.num_agents());
  if (resume) {
    resume_from(*resume);
  } else {
    write_header();
  }
}

void ArbiterService::write_line(const DecisionLogRecord& line) {
  if (!log_.write(line))
    throw std::runtime_error(
        "the decision log cannot be written: nothing is commanded without its log line");
}

void ArbiterService::resume_from(const DecisionLogState& state) {
  const auto differs = [&](const std::string& what, const std::string& logged,
                           const std::string& mine) {
    if (logged != mine)
      throw std::invalid_argument("the decision log was written for " + what + " " + logged +
                                  ", this arbiter has " + mine + ": refusing to resume from it");
  };
  differs("scenario", state.scenario, options_.scenario);
  differs("mission", state.mission, hex_digest(model_.identity()));
  differs("seed", std::to_string(state.seed), std::to_string(options_.seed));
  differs("algorithm", state.algorithm, to_string(model_.algorithm()));
  differs("lookahead", state.lookahead, to_string(model_.lookahead()));
  for (const LoggedDecision& d : state.decisions) {
    const transport::CommandMsg& c = d.command;
    ++summary_.decisions;
    summary_.interventions += c.filtered ? 1 : 0;
    summary_.constraint_violations += d.constraint_violation ? 1 : 0;
    summary_.fallbacks += c.fallback ? 1 : 0;
    if (d.belief_digest) used_digest_[c.step] = *d.belief_digest;
    // Fail closed stays latched across a restart.
    if (c.fallback && d.cause && FallbackPolicy::latches(*d.cause) && !latched_)
      latched_ = Latch{*d.cause, c.reason};
    record_decision(c);
  }
  summary_.agents_lost = state.agents_lost;
  summary_.agent_clashes = state.agent_clashes;
  summary_.belief_safety_violations = state.belief_safety_violations;
  judged_through_ = state.judged_through;
  if (!state.h_at_start.empty()) audit_.restore(state.h_at_start, state.belief_safety_violations);
  step_ = static_cast<std::uint32_t>(state.decisions.size());
  forget_old_steps();  // a long log: only the recent steps' digests and proposals are kept
  resumed_ = true;
  // The last 1000 (the command writer's transient-local depth in deploy/qos): a late joiner could
  // not get more from the first arbiter either.
  republish_.clear();
  const std::size_t from =
      state.decisions.size() > kRepublishDepth ? state.decisions.size() - kRepublishDepth : 0;
  for (std::size_t i = from; i < state.decisions.size(); ++i) {
    // The log holds the decision, not the wire's stamps: this mission's identity and the local
    // actions.
    transport::CommandMsg c = state.decisions[i].command;
    c.mission = model_.identity();
    c.local_actions = local_actions(model_, c.joint_action);
    republish_.push_back(std::move(c));
  }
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
  write_line(LogResume{step_, summary_.decisions, state.resumes + 1});
}

void ArbiterService::add_safety_fields(LogDecision& line) const {
  // The belief-safety count so far and the beliefs it covers: a resumed arbiter continues it (the
  // beliefs' transient-local history holds only the last 1000).
  std::optional<std::uint32_t> through = judged_through_;
  if (!judged_.empty() && (!through || judged_.rbegin()->first > *through))
    through = judged_.rbegin()->first;
  line.belief_safety_violations = summary_.belief_safety_violations;
  line.judged_through = through;
}

std::vector<std::string> ArbiterService::lost_agents() const {
  std::vector<std::string> out;
  for (std::size_t r = 0; r < agents_.size(); ++r)
    if (agents_[r].lost) out.push_back(model_.agent_names()[r]);
  return out;
}

void ArbiterService::note_alive(std::size_t robot,
                                const std::string& incarnation,
                                Clock::time_point now) {
  AgentLife& a = agents_[robot];
  a.last_seen = now;
  const bool new_incarnation = !incarnation.empty() && incarnation != a.incarnation;
  if (!incarnation.empty()) a.incarnation = incarnation;
  // Back on a heartbeat (it names its incarnation); a ready heartbeat alone could be a stale
  // sample.
  if (a.lost && !incarnation.empty())
    mark_back(robot, new_incarnation ? "its heartbeat, a new incarnation" : "its heartbeat again",
              now);
}

void ArbiterService::mark_back(std::size_t robot,
                               const std::string& evidence,
                               Clock::time_point now) {
  AgentLife& a = agents_[robot];
  a.lost = false;
  a.last_seen = now;
  const std::string& name = model_.agent_names()[robot];
  events_.info("agent " + name + " is back: " + evidence);
  write_line(LogAgentBack{name, step_, evidence, a.incarnation});
}

void ArbiterService::check_agents(Clock::time_point now) {
  // Logged for diagnosis: the belief topic's reader requests a lease (the ROS-facing status reader
  // cannot, docs/design.md §4) and every participant has a writer on it.
  const std::int32_t alive = transport_.alive_writers(transport::Topic::kBelief);
  if (alive != last_alive_) {
    events_.info("liveliness: " + std::to_string(alive) +
                 " live writers on the belief topic (most so far " +
                 std::to_string(std::max(peak_alive_, alive)) + ")");
    last_alive_ = alive;
  }
  peak_alive_ = std::max(peak_alive_, alive);
  // After the world's end the agents finish and go quiet: that is no loss.
  if (!clock_.started || finished_ || clock_.end_steps) return;
  check_clashes(now);
  // A resumed arbiter also counts an agent it never heard from (one that died while the arbiter
  // was down must be noticed too), after a grace for discovery: a restarted participant can take
  // seconds to match every endpoint (Fast DDS, docs/design.md §4). A first start waits for the
  // agents' first status instead.
  if (!first_started_) first_started_ = now;
  if (resumed_ && now - *first_started_ > kResumeDiscoveryGrace)
    for (AgentLife& a : agents_)
      if (!a.last_seen)
        a.last_seen = *first_started_ + kResumeDiscoveryGrace - options_.agent_lease;
  // Two independent signs before an agent is declared lost: it is silent longer than the lease,
  // and the mission is stalled as long (no step opened or decided, no replica formed the awaited
  // step's belief) — a loaded machine that delays
  // a heartbeat while the steps go on does not stop a healthy mission. (DDS liveliness is no
  // quicker here: Fast DDS 2.9 counted a kill -9'd writer alive until the participant's 5 s
  // lease, so its counts are only logged.)
  if (now - activity_ <= options_.agent_lease) return;
  for (std::size_t r = 0; r < agents_.size(); ++r) {
    AgentLife& a = agents_[r];
    if (a.lost || !a.last_seen || now - *a.last_seen <= options_.agent_lease) continue;
    a.lost = true;
    a.lost_at = step_;
    ++summary_.agents_lost;
    const auto silent =
        std::chrono::duration_cast<std::chrono::milliseconds>(now - *a.last_seen).count();
    const std::string& name = model_.agent_names()[r];
    const auto stalled =
        std::chrono::duration_cast<std::chrono::milliseconds>(now - activity_).count();
    events_.error("agent " + name + " lost: silent for " + std::to_string(silent) +
                  " ms, the mission stalled for " + std::to_string(stalled) +
                  " ms; every step gets the fallback until it is back");
    write_line(LogAgentLost{name, step_, silent, stalled, alive, peak_alive_});
  }
}

void ArbiterService::check_clashes(Clock::time_point now) {
  // Two live processes claiming one agent (a robot started twice, or another mission's agent on
  // this domain): the replicas keep whichever observation of a step came first, so the joint belief
  // may hold the other's. Latched like replicas that disagree: only a new mission can trust it
  // again.
  for (std::size_t r = 0; r < agents_.size(); ++r) {
    AgentLife& a = agents_[r];
    const std::string& name = model_.agent_names()[r];
    std::vector<std::string> clash = incarnations_.clashing("agent-" + name, now);
    if (clash == a.clash) continue;
    std::string list;
    for (const std::string& i : clash) list += (list.empty() ? "" : ", ") + i;
    if (!clash.empty() && a.clash.empty()) {
      ++summary_.agent_clashes;
      const std::string what = "two processes claim agent " + name + " (incarnations " + list + ")";
      events_.error(
          what +
          ": the joint belief may hold either's observations; every later step gets the fallback");
      write_line(LogAgentClash{name, step_, clash});
      if (!latched_) latched_ = Latch{FallbackCause::kAgentClash, "inconsistent: " + what};
    } else if (clash.empty()) {
      events_.info("agent " + name + ": one live process again (incarnation " + a.incarnation +
                   ")");
    }
    a.clash = std::move(clash);
  }
  // Another live arbiter (started twice, or another mission's on this domain): the agents cannot
  // tell its commands from this one's, and stop executing commands (they take the fallback); so
  // does this one.
  if (const std::vector<std::string> arbiters = incarnations_.clashing("arbiter", now);
      !arbiters.empty() && !arbiter_clash_) {
    arbiter_clash_ = true;
    std::string list;
    for (const std::string& i : arbiters) list += (list.empty() ? "" : ", ") + i;
    const std::string what = "two arbiters are alive (incarnations " + list + "; this one " +
                             hex_digest(heartbeat_.incarnation()) + ")";
    events_.error(what + ": every later step gets the fallback");
    write_line(LogArbiterClash{step_, arbiters, hex_digest(heartbeat_.incarnation())});
    if (!latched_) latched_ = Latch{FallbackCause::kArbiterClash, "inconsistent: " + what};
  }
}

void ArbiterService::write_header() {
  LogStart start;
  start.scenario = options_.scenario;
  start.mission = hex_digest(model_.identity());
  start.model = sim::to_string(model_.kind());
  start.seed = options_.seed;
  start.algorithm = to_string(model_.algorithm());
  start.lookahead = to_string(model_.lookahead());
  if (const auto declared = model_.fallback_policy().declared())
    start.fallback = static_cast<std::uint32_t>(*declared);
  start.step_timeout_ms = static_cast<std::uint64_t>(options_.step_timeout.count());
  start.robots = model_.agent_names();
  (void)log_.write(start);  // a log that cannot take it refuses the first decision
}

void ArbiterService::poll(Clock::time_point now) {
  take_inputs(now);
  if (const auto refused = gate_.news()) events_.error(*refused + ": exiting");
  if (clock_.started) heartbeat_.start();
  heartbeat_.tick(transport_, now);
  // Itself, whether or not it reads its own samples.
  incarnations_.heard("arbiter", hex_digest(heartbeat_.incarnation()), now);
  // Resumed: the logged commands again (the new writer's transient-local history is empty; agents
  // and replicas ignore repeats), so a late joiner still gets the open step's command.
  for (const transport::CommandMsg& c : std::exchange(republish_, {})) transport_.publish(c);
  if (finished_) return;
  check_agents(now);
  while (try_decide(now)) {
    progressed(now);
    activity_ = now;
  }
  if (clock_.end_steps && step_ >= *clock_.end_steps) {
    // Wait for the belief of the final positions (the safety counters judge it), within a deadline.
    const bool final_judged = judged_.count(*clock_.end_steps) > 0 ||
                              (judged_through_ && *clock_.end_steps <= *judged_through_);
    if (final_judged || now - *end_seen_ > options_.step_timeout) {
      if (!final_judged)
        events_.warn("no belief of the final step " + std::to_string(*clock_.end_steps) +
                     " before the deadline");
      finish();
    }
  }
}

void ArbiterService::take_inputs(Clock::time_point now) {
  for (const transport::HeartbeatMsg& h : transport_.take_heartbeats()) {
    if (!gate_.admit(h)) continue;
    // Every heartbeat tells incarnations apart (two processes of one name are heard from the
    // start); only an alive one brings a lost agent back: a ready one could be a stale sample.
    const std::string incarnation = hex_digest(h.incarnation);
    const bool alive = h.state == transport::HeartbeatState::kAlive;
    if (h.process == "arbiter") {
      incarnations_.heard("arbiter", incarnation, now);
    } else if (h.process.rfind("agent-", 0) == 0) {
      if (const auto robot = model_.agent_index(h.process.substr(6))) {
        incarnations_.heard(h.process, incarnation, now);
        note_alive(*robot, alive ? incarnation : std::string(), now);
      }
    }
  }
  const bool had_end = clock_.end_steps.has_value();
  for (const std::uint32_t opened : read_clock(transport_, gate_, clock_)) {
    if (opened < step_) continue;
    auto& in = inputs_[opened];
    if (!in.opened) {
      in.opened = now;
      activity_ = now;
    }
  }
  if (clock_.end_steps && !had_end) {
    end_seen_ = now;
    summary_.outcome = transport::to_string(clock_.outcome);
    summary_.steps = *clock_.end_steps;
  }
  for (const transport::StatusMsg& s : transport_.take_status()) {
    const auto fields = parse_status(s.data);
    if (!fields || !gate_.admit(*fields)) continue;
    if (status_text(*fields, "event") == "belief") {
      const auto step = status_uint(*fields, "step");
      const auto replica = status_uint(*fields, "replica");
      const std::string hex = status_text(*fields, "digest");
      if (!step || !replica || hex.size() != 16 || *step > 0xFFFFFFFFu || *replica > 0xFFFFFFFFu)
        continue;
      std::uint64_t digest = 0;
      try {
        digest = std::stoull(hex, nullptr, 16);
      } catch (const std::exception&) {
        continue;
      }
      note_digest(static_cast<std::uint32_t>(*step), static_cast<std::uint32_t>(*replica), digest);
    }
  }
  for (const transport::BeliefMsg& m : transport_.take_beliefs()) on_belief(m);
  for (const transport::ProposalMsg& p : transport_.take_proposals()) {
    // The planner sends its proposal again until it sees the command: an identical repeat is no
    // news.
    if (const auto it = recent_proposals_.find(p.step);
        it != recent_proposals_.end() && it->second == p.joint_action)
      continue;
    if (const auto it = inputs_.find(p.step); it != inputs_.end() && it->second.proposal &&
                                              it->second.proposal->joint_action == p.joint_action &&
                                              it->second.proposal->source == p.source)
      continue;
    if (p.step < step_ || p.joint_action >= model_.num_joint_actions()) {
      ++summary_.dropped_proposals;
      events_.warn("proposal for step " + std::to_string(p.step) + " (joint action " +
                   std::to_string(p.joint_action) +
                   (p.step < step_ ? ") arrived after the step was decided: dropped"
                                   : ") out of range: dropped"));
      continue;
    }
    auto& in = inputs_[p.step];
    if (in.proposal) {
      ++summary_.dropped_proposals;
      if (in.proposal->joint_action != p.joint_action)
        events_.warn("a second, different proposal for step " + std::to_string(p.step) + " from " +
                     p.source + ": the first (from " + in.proposal->source + ") stands");
      continue;
    }
    in.proposal = p;
  }
  if (paper_) {
    for (const transport::ObservationMsg& m : transport_.take_observations()) {
      if (m.step < step_) continue;
      std::optional<sim::LocalObservation> z = local_observation(model_, m, nullptr);
      if (!z) continue;
      auto& slots = inputs_[m.step].observations;
      slots.resize(model_.num_agents());
      if (!slots[m.agent]) slots[m.agent] = std::move(*z);
    }
  }
}

void ArbiterService::note_digest(std::uint32_t step, std::uint32_t replica, std::uint64_t digest) {
  // A replica formed b^step: every agent's observation of that step exists, so the mission is not
  // stalled on a dead agent (a restarted arbiter may simply not have matched every endpoint yet),
  // and an agent lost at or before that step is back.
  if (step >= step_ && !digest_seen_.count(step)) {
    digest_seen_.insert(step);
    activity_ = Clock::now();
  }
  for (std::size_t r = 0; r < agents_.size(); ++r)
    if (agents_[r].lost && step >= agents_[r].lost_at)
      mark_back(r,
                "its observation of step " + std::to_string(step) + " is in replica " +
                    std::to_string(replica) + "'s belief",
                Clock::now());
  if (const auto used = used_digest_.find(step); used != used_digest_.end()) {
    if (used->second != digest && !latched_) {
      latched_ = Latch{FallbackCause::kInconsistent,
                       "inconsistent: replica " + std::to_string(replica) + " reported digest " +
                           hex_digest(digest) + " for step " + std::to_string(step) +
                           ", the command used " + hex_digest(used->second)};
      events_.error(latched_->reason + "; every later step gets the fallback");
    }
    return;
  }
  if (step < step_) return;
  inputs_[step].digests.emplace(replica, digest);
}

void ArbiterService::on_belief(const transport::BeliefMsg& m) {
  note_digest(m.step, m.replica, m.digest);
  // Belief safety (run_mission's count): every step's posterior, the final one included.
  const bool judged_before_resume = judged_through_ && m.step <= *judged_through_;
  if (!judged_.count(m.step) && !judged_before_resume) {
    if (const auto b = belief_of(model_, m)) {
      judged_[m.step] = true;
      const std::vector<double> h = model_.h(*b);
      if (m.step == 0) {
        audit_.start(h);
      } else if (audit_.started() && (!clock_.end_steps || m.step <= *clock_.end_steps)) {
        audit_.judge(h);
        summary_.belief_safety_violations = audit_.violations();
      }
    }
  }
  if (resume_previous_ && m.step == *resume_previous_ && used_digest_.count(m.step) &&
      used_digest_[m.step] == m.digest) {
    if (auto b = belief_of(model_, m)) {
      previous_belief_ = std::move(b);
      previous_step_ = m.step;
      resume_previous_.reset();
    }
  }
  if (m.step < step_) return;
  auto& in = inputs_[m.step];
  if (!in.belief) in.belief = m;
}

bool ArbiterService::try_decide(Clock::time_point now) {
  if (clock_.end_steps && step_ >= *clock_.end_steps) return false;
  auto it = inputs_.find(step_);
  if (it == inputs_.end() || !it->second.opened) return false;  // the world has not opened the step
  StepInputs& in = it->second;
  if (latched_) {
    command_fallback(in, latched_->cause, latched_->reason);
    return true;
  }
  if (const std::vector<std::string> lost = lost_agents(); !lost.empty()) {
    std::string names;
    for (const std::string& n : lost) names += (names.empty() ? "" : ", ") + n;
    command_fallback(in, FallbackCause::kLost,
                     "lost: agent" + std::string(lost.size() > 1 ? "s " : " ") + names +
                         " silent longer than the " + std::to_string(options_.agent_lease.count()) +
                         " ms lease");
    return true;
  }
  // Replicas must agree bit for bit before anything is decided on their belief.
  if (in.digests.size() > 1) {
    const std::uint64_t first = in.digests.begin()->second;
    for (const auto& [replica, d] : in.digests) {
      if (d != first) {
        latched_ = Latch{FallbackCause::kInconsistent,
                         "inconsistent: replicas disagree on the belief of step " +
                             std::to_string(step_) + " (replica " +
                             std::to_string(in.digests.begin()->first) + " " + hex_digest(first) +
                             ", replica " + std::to_string(replica) + " " + hex_digest(d) + ")"};
        events_.error(latched_->reason + "; every later step gets the fallback");
        command_fallback(in, latched_->cause, latched_->reason);
        return true;
      }
    }
  }
  const bool have_observations = !paper_ || step_ == 0 ||
                                 (in.observations.size() == model_.num_agents() &&
                                  std::all_of(in.observations.begin(), in.observations.end(),
                                              [](const auto& o) { return o.has_value(); }));
  if (in.belief && in.proposal && have_observations) {
    std::string why;
    std::unique_ptr<sim::BeliefState> b = belief_of(model_, *in.belief, &why);
    if (!b) {
      command_fallback(in, FallbackCause::kBeliefMismatch,
                       "inconsistent: belief of step " + std::to_string(step_) +
                           " does not fit the model: " + why);
      return true;
    }
    const std::uint32_t decided = step_;
    decide_step(in, *b);  // advances step_ (and drops `in`)
    previous_belief_ = std::move(b);
    previous_step_ = decided;
    return true;
  }
  if (now - *in.opened < options_.step_timeout) return false;
  std::string missing;
  if (!in.belief) missing += "the belief";
  if (!in.proposal) missing += std::string(missing.empty() ? "" : " and ") + "the proposal";
  if (!have_observations)
    missing += std::string(missing.empty() ? "" : " and ") + "the observations";
  command_fallback(in, FallbackCause::kLate,
                   "late: " + missing + " of step " + std::to_string(step_) +
                       " did not arrive within " + std::to_string(options_.step_timeout.count()) +
                       " ms");
  return true;
}

void ArbiterService::decide_step(StepInputs& in, const sim::BeliefState& b) {
  const std::size_t proposed = in.proposal->joint_action;
  // The paper lookahead judges from b^{t−1} and z^t; the first decision has no previous step.
  sim::JointObservation z;
  std::optional<sim::PreviousBelief> previous;
  if (paper_ && step_ > 0 && previous_step_ && *previous_step_ + 1 == step_ && previous_belief_) {
    for (const auto& o : in.observations) z.push_back(*o);
    previous.emplace(sim::PreviousBelief{*previous_belief_, z});
  }
  const sim::MissionDecision d = model_.decide(b, previous ? &*previous : nullptr, proposed);
  const DecisionReport& report = d.report;
  const std::size_t taken = report.action;
  const std::vector<double>& h = d.h;
  const double h_min = d.h_min;
  const std::optional<double> margin = report.candidates[taken].margin;
  const bool violation = report.feasible && !report.candidates[taken].admissible;

  transport::CommandMsg c;
  c.step = step_;
  c.mission = model_.identity();
  c.joint_action = static_cast<std::uint32_t>(taken);
  c.local_actions = local_actions(model_, taken);
  c.proposed = static_cast<std::int32_t>(proposed);
  c.h = finite_or(h_min, 0.0);
  c.margin = finite_or(margin.value_or(std::numeric_limits<double>::lowest()),
                       std::numeric_limits<double>::lowest());
  c.filtered = taken != proposed;
  c.feasible = report.feasible;
  c.fallback = false;
  c.reason = report.reason;

  // Write-ahead: the line (with its check) is on disk before anyone can act on the command.
  if (log_.enabled()) {
    LogDecision line;
    line.step = step_;
    line.proposed = static_cast<std::uint32_t>(proposed);
    line.source = in.proposal->source;
    line.command = static_cast<std::uint32_t>(taken);
    line.moves = moves(model_, taken);
    line.filtered = c.filtered;
    line.feasible = report.feasible;
    line.proposal_admissible = report.candidates[proposed].admissible;
    line.constraint_violation = violation;
    line.h = h;
    line.h_min = h_min;  // written null when not finite
    line.margin = margin;
    line.reason = report.reason;
    line.belief_replica = in.belief->replica;
    line.belief_digest = in.belief->digest;
    line.digests = in.digests;
    add_safety_fields(line);
    write_line(line);
  }
  transport_.publish(c);

  ++summary_.decisions;
  summary_.interventions += taken != proposed ? 1 : 0;
  summary_.constraint_violations += violation ? 1 : 0;
  used_digest_[step_] = in.belief->digest;
  record_decision(c);
  inputs_.erase(inputs_.begin(), inputs_.upper_bound(step_));
  digest_seen_.erase(digest_seen_.begin(), digest_seen_.upper_bound(step_));
  ++step_;
  forget_old_steps();
}

void ArbiterService::command_fallback(StepInputs& in,
                                      FallbackCause cause,
                                      const std::string& reason) {
  const std::size_t fallback = model_.fallback_policy().commanded();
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
  if (log_.enabled()) {  // write-ahead, as every decision
    LogDecision line;
    line.step = step_;
    if (in.proposal) {
      line.proposed = in.proposal->joint_action;
      line.source = in.proposal->source;
    }
    line.command = static_cast<std::uint32_t>(fallback);
    line.moves = moves(model_, fallback);
    line.fallback = true;
    line.filtered = c.filtered;
    line.reason = reason;
    line.cause = cause;
    if (in.belief) line.belief_digest = in.belief->digest;
    line.digests = in.digests;
    add_safety_fields(line);
    write_line(line);
  }
  transport_.publish(c);
  events_.warn("step " + std::to_string(step_) + ": fallback commanded: " + reason);

  ++summary_.decisions;
  ++summary_.fallbacks;
  summary_.interventions += c.filtered ? 1 : 0;
  if (in.belief) used_digest_[step_] = in.belief->digest;
  record_decision(c);
  // The belief used next step must be b^{t} of a decided step; a fallback breaks the chain.
  previous_belief_.reset();
  previous_step_.reset();
  inputs_.erase(inputs_.begin(), inputs_.upper_bound(step_));
  digest_seen_.erase(digest_seen_.begin(), digest_seen_.upper_bound(step_));
  ++step_;
  forget_old_steps();
}

void ArbiterService::record_decision(const transport::CommandMsg& c) {
  if (c.proposed >= 0) recent_proposals_[c.step] = static_cast<std::uint32_t>(c.proposed);
  if (!options_.keep_history) return;
  commanded_.push_back(c.joint_action);
  proposed_.push_back(c.proposed);
}

void ArbiterService::forget_old_steps() {
  // Memory must not grow with the steps: nothing older than the DDS histories (1000 samples) can
  // still arrive, so steps this far back are forgotten (their digests and belief-safety judgement).
  constexpr std::uint32_t kRemembered = 2048;
  if (step_ <= kRemembered) return;
  const std::uint32_t floor = step_ - kRemembered;
  used_digest_.erase(used_digest_.begin(), used_digest_.lower_bound(floor));
  judged_.erase(judged_.begin(), judged_.lower_bound(floor));
  recent_proposals_.erase(recent_proposals_.begin(), recent_proposals_.lower_bound(floor));
  if (!judged_through_ || *judged_through_ < floor - 1) judged_through_ = floor - 1;
}

void ArbiterService::finish() {
  finished_ = true;
  LogEnd end;
  end.outcome = summary_.outcome;
  end.steps = summary_.steps;
  end.decisions = summary_.decisions;
  end.interventions = summary_.interventions;
  end.constraint_violations = summary_.constraint_violations;
  end.belief_safety_violations = summary_.belief_safety_violations;
  end.fallbacks = summary_.fallbacks;
  end.dropped_proposals = summary_.dropped_proposals;
  end.agents_lost = summary_.agents_lost;
  end.agent_clashes = summary_.agent_clashes;
  (void)log_.write(end);  // as before: the mission is over, a failed end line does not stop it
  events_.info("mission ended (" + summary_.outcome + ", " + std::to_string(summary_.steps) +
               " steps, " + std::to_string(summary_.interventions) + " interventions, " +
               std::to_string(summary_.fallbacks) + " fallbacks)");
  transport_.publish(mission_status(model_.identity(),
                                    {{"process", "arbiter"},
                                     {"event", "done"},
                                     {"decisions", std::to_string(summary_.decisions)},
                                     {"interventions", std::to_string(summary_.interventions)}}));
}

}  // namespace beliefguard::services
