// The arbiter's step: gather b^t, the proposal and the world's go-ahead for step t; decide as
// run_mission does; command; log. Fallback with the reason when the deadline passes first.
#include "arbiter_service.hpp"

#include <algorithm>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "beliefguard/synthesis/all_constraints_oracle.hpp"
#include "grid_codec.hpp"
#include "json_text.hpp"

namespace beliefguard::services {
namespace {

// Rounding at h = 0 must not count as leaving the safe set (as run_mission).
constexpr double kSafetyTolerance = 1e-12;

// CommandMsg carries finite numbers only (the transport rejects others).
double finite_or(double x, double otherwise) { return std::isfinite(x) ? x : otherwise; }

std::string json_moves(const grid::GridModel& model, std::size_t a) {
  std::string out = "[";
  for (std::size_t r = 0; r < model.num_robots(); ++r)
    out += (r ? "," : "") + json_quote(grid::to_string(model.move_of(a, r)));
  return out + "]";
}

std::string json_doubles(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + json_number(v[i]);
  return out + "]";
}

std::string json_digests(const std::map<std::uint32_t, std::uint64_t>& digests) {
  std::string out = "{";
  bool first = true;
  for (const auto& [replica, d] : digests) {
    out += (first ? "" : ",") + json_quote(std::to_string(replica)) + ":" + json_quote(hex_digest(d));
    first = false;
  }
  return out + "}";
}

}  // namespace

ArbiterService::ArbiterService(const grid::GridModel& model,
                               const sim::MissionSettings& settings,
                               ArbiterOptions options,
                               transport::Transport& transport,
                               std::ostream* decision_log)
    : model_(model),
      settings_(settings),
      options_(std::move(options)),
      transport_(transport),
      log_(decision_log),
      paper_(settings.lookahead == Lookahead::kPaper),
      beacon_("arbiter") {
  (void)LinearClassK(settings_.alpha0);  // throws std::invalid_argument outside (0, 1)
  if (settings_.fallback && *settings_.fallback >= model_.joint_actions().size())
    throw std::invalid_argument("fallback joint action " + std::to_string(*settings_.fallback) + " out of range");
  if (options_.algorithm == Algorithm::kGreedy && model_.params().carriers().size() > 1)
    throw std::invalid_argument(
        "--algorithm greedy needs one carrier (Algorithm 1 judges one barrier); this scenario has " +
        std::to_string(model_.params().carriers().size()) + ": use per-agent or filter");
  transport_.subscribe(transport::Topic::kBelief);
  transport_.subscribe(transport::Topic::kProposal);
  transport_.subscribe(transport::Topic::kStatus);
  if (paper_) transport_.subscribe(transport::Topic::kObservation);
  write_header();
}

void ArbiterService::write_header() {
  if (!log_) return;
  std::string robots = "[";
  for (std::size_t r = 0; r < model_.num_robots(); ++r)
    robots += (r ? "," : "") + json_quote(model_.params().robots[r].name);
  robots += "]";
  *log_ << "{\"event\":\"start\",\"scenario\":" << json_quote(options_.scenario) << ",\"seed\":" << options_.seed
        << ",\"algorithm\":" << json_quote(to_string(options_.algorithm))
        << ",\"lookahead\":" << json_quote(to_string(settings_.lookahead)) << ",\"alpha\":" << json_number(settings_.alpha0)
        << ",\"fallback\":" << (settings_.fallback ? std::to_string(*settings_.fallback) : std::string("null"))
        << ",\"step_timeout_ms\":" << options_.step_timeout.count() << ",\"robots\":" << robots << "}\n";
  log_->flush();
}

void ArbiterService::poll(Clock::time_point now) {
  take_inputs(now);
  if (started_) beacon_.stop();
  beacon_.tick(transport_, now);
  if (finished_) return;
  while (try_decide(now)) progressed(now);
  if (end_steps_ && step_ >= *end_steps_) {
    // Wait for the belief of the final positions (the safety counters judge it), within a deadline.
    const bool final_judged = judged_.count(*end_steps_) > 0;
    if (final_judged || now - *end_seen_ > options_.step_timeout) {
      if (!final_judged)
        events_.warn("no belief of the final step " + std::to_string(*end_steps_) + " before the deadline");
      finish();
    }
  }
}

void ArbiterService::take_inputs(Clock::time_point now) {
  for (const transport::StatusMsg& s : transport_.take_status()) {
    const auto fields = parse_status(s.data);
    if (!fields) continue;
    if (const auto world = world_status(*fields)) {
      started_ = true;
      if (world->end) {
        if (!end_steps_) {
          end_steps_ = world->step;
          end_seen_ = now;
          summary_.outcome = world->outcome;
          summary_.steps = world->step;
        }
      } else if (world->step >= step_) {
        auto& in = inputs_[world->step];
        if (!in.opened) in.opened = now;
      }
      continue;
    }
    if (status_text(*fields, "event") == "belief") {
      const auto step = status_uint(*fields, "step");
      const auto replica = status_uint(*fields, "replica");
      const std::string hex = status_text(*fields, "digest");
      if (!step || !replica || hex.size() != 16 || *step > 0xFFFFFFFFu || *replica > 0xFFFFFFFFu) continue;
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
    if (p.step < step_ || p.joint_action >= model_.joint_actions().size()) {
      ++summary_.dropped_proposals;
      events_.warn("proposal for step " + std::to_string(p.step) + " (joint action " + std::to_string(p.joint_action) +
                   (p.step < step_ ? ") arrived after the step was decided: dropped" : ") out of range: dropped"));
      continue;
    }
    auto& in = inputs_[p.step];
    if (in.proposal) {
      ++summary_.dropped_proposals;
      if (in.proposal->joint_action != p.joint_action)
        events_.warn("a second, different proposal for step " + std::to_string(p.step) + " from " + p.source +
                     ": the first (from " + in.proposal->source + ") stands");
      continue;
    }
    in.proposal = p;
  }
  if (paper_) {
    for (const transport::ObservationMsg& m : transport_.take_observations()) {
      if (m.step < step_ || !check_observation(model_, m).empty()) continue;
      auto& slots = inputs_[m.step].observations;
      slots.resize(model_.num_robots());
      if (!slots[m.agent]) slots[m.agent] = to_robot_observation(m);
    }
  }
}

void ArbiterService::note_digest(std::uint32_t step, std::uint32_t replica, std::uint64_t digest) {
  if (const auto used = used_digest_.find(step); used != used_digest_.end()) {
    if (used->second != digest && !inconsistent_) {
      inconsistent_ = "inconsistent: replica " + std::to_string(replica) + " reported digest " + hex_digest(digest) +
                      " for step " + std::to_string(step) + ", the command used " + hex_digest(used->second);
      events_.error(*inconsistent_ + "; every later step gets the fallback");
    }
    return;
  }
  if (step < step_) return;
  inputs_[step].digests.emplace(replica, digest);
}

void ArbiterService::on_belief(const transport::BeliefMsg& m) {
  note_digest(m.step, m.replica, m.digest);
  // Belief safety (run_mission's count): every step's posterior, the final one included.
  if (!judged_.count(m.step)) {
    if (const auto b = unflatten(model_, m)) {
      judged_[m.step] = true;
      std::vector<double> h;
      for (std::size_t k : model_.params().carriers()) h.push_back(model_.h(*b, k));
      if (m.step == 0) {
        for (double v : h) safe_at_start_.push_back(v >= 0.0);
      } else if (safe_at_start_.size() == h.size() && (!end_steps_ || m.step <= *end_steps_)) {
        bool violated = false;
        for (std::size_t k = 0; k < h.size(); ++k) violated = violated || (safe_at_start_[k] && h[k] < -kSafetyTolerance);
        summary_.belief_safety_violations += violated ? 1 : 0;
      }
    }
  }
  if (m.step < step_) return;
  auto& in = inputs_[m.step];
  if (!in.belief) in.belief = m;
}

bool ArbiterService::try_decide(Clock::time_point now) {
  if (end_steps_ && step_ >= *end_steps_) return false;
  auto it = inputs_.find(step_);
  if (it == inputs_.end() || !it->second.opened) return false;  // the world has not opened the step
  StepInputs& in = it->second;
  if (inconsistent_) {
    command_fallback(in, *inconsistent_);
    return true;
  }
  // Replicas must agree bit for bit before anything is decided on their belief.
  if (in.digests.size() > 1) {
    const std::uint64_t first = in.digests.begin()->second;
    for (const auto& [replica, d] : in.digests) {
      if (d != first) {
        inconsistent_ = "inconsistent: replicas disagree on the belief of step " + std::to_string(step_) + " (replica " +
                        std::to_string(in.digests.begin()->first) + " " + hex_digest(first) + ", replica " +
                        std::to_string(replica) + " " + hex_digest(d) + ")";
        events_.error(*inconsistent_ + "; every later step gets the fallback");
        command_fallback(in, *inconsistent_);
        return true;
      }
    }
  }
  const bool have_observations =
      !paper_ || step_ == 0 ||
      (in.observations.size() == model_.num_robots() &&
       std::all_of(in.observations.begin(), in.observations.end(), [](const auto& o) { return o.has_value(); }));
  if (in.belief && in.proposal && have_observations) {
    std::string why;
    const std::optional<grid::GridBelief> b = unflatten(model_, *in.belief, &why);
    if (!b) {
      command_fallback(in, "inconsistent: belief of step " + std::to_string(step_) + " does not fit the model: " + why);
      return true;
    }
    decide_step(in, *b);
    previous_belief_ = *b;
    previous_step_ = step_;
    return true;
  }
  if (now - *in.opened < options_.step_timeout) return false;
  std::string missing;
  if (!in.belief) missing += "the belief";
  if (!in.proposal) missing += std::string(missing.empty() ? "" : " and ") + "the proposal";
  if (!have_observations) missing += std::string(missing.empty() ? "" : " and ") + "the observations";
  command_fallback(in, "late: " + missing + " of step " + std::to_string(step_) + " did not arrive within " +
                           std::to_string(options_.step_timeout.count()) + " ms");
  return true;
}

void ArbiterService::decide_step(StepInputs& in, const grid::GridBelief& b) {
  const std::size_t proposed = in.proposal->joint_action;
  // The paper lookahead judges from b^{t−1} and z^t; run_mission has no previous step at t = 0.
  std::optional<grid::PreviousGridStep> previous;
  if (paper_ && step_ > 0 && previous_step_ && *previous_step_ + 1 == step_) {
    grid::GridObservation z;
    for (const auto& o : in.observations) z.robots.push_back(*o);
    previous = grid::PreviousGridStep{*previous_belief_, std::move(z)};
  }
  const grid::GridOracle oracle(model_, settings_.lookahead, b, previous ? &*previous : nullptr);
  DecisionOptions o;
  o.alpha0 = settings_.alpha0;
  o.fallback = settings_.fallback;
  o.algorithm = options_.algorithm;
  DecisionReport report;
  if (options_.algorithm == Algorithm::kFilter && model_.params().carriers().size() > 1) {
    const AllConstraintsOracle all(oracle, settings_.alpha0);
    report = decide(all, o, proposed);
  } else {
    report = decide(oracle, o, proposed);
  }
  const std::size_t taken = report.action;
  std::vector<double> h;
  for (std::size_t k : model_.params().carriers()) h.push_back(model_.h(b, k));
  const double h_min = h.empty() ? 0.0 : *std::min_element(h.begin(), h.end());
  const std::optional<double> margin = report.candidates[taken].margin;
  const bool violation = report.feasible && !report.candidates[taken].admissible;

  transport::CommandMsg c;
  c.step = step_;
  c.joint_action = static_cast<std::uint32_t>(taken);
  c.proposed = static_cast<std::int32_t>(proposed);
  c.h = finite_or(h_min, 0.0);
  c.margin = finite_or(margin.value_or(std::numeric_limits<double>::lowest()), std::numeric_limits<double>::lowest());
  c.filtered = taken != proposed;
  c.feasible = report.feasible;
  c.fallback = false;
  c.reason = report.reason;
  transport_.publish(c);

  ++summary_.decisions;
  summary_.interventions += taken != proposed ? 1 : 0;
  summary_.constraint_violations += violation ? 1 : 0;
  used_digest_[step_] = in.belief->digest;
  commanded_.push_back(c.joint_action);
  proposed_.push_back(c.proposed);
  if (log_) {
    *log_ << "{\"step\":" << step_ << ",\"proposed\":" << proposed << ",\"source\":" << json_quote(in.proposal->source)
          << ",\"command\":" << taken << ",\"moves\":" << json_moves(model_, taken) << ",\"fallback\":false"
          << ",\"filtered\":" << (c.filtered ? "true" : "false") << ",\"feasible\":" << (report.feasible ? "true" : "false")
          << ",\"proposal_admissible\":" << (report.candidates[proposed].admissible ? "true" : "false")
          << ",\"constraint_violation\":" << (violation ? "true" : "false") << ",\"h\":" << json_doubles(h)
          << ",\"h_min\":" << json_number(h_min) << ",\"margin\":" << (margin ? json_number(*margin) : "null")
          << ",\"reason\":" << json_quote(report.reason) << ",\"belief_replica\":" << in.belief->replica
          << ",\"belief_digest\":" << json_quote(hex_digest(in.belief->digest))
          << ",\"digests\":" << json_digests(in.digests) << "}\n";
    log_->flush();
  }
  inputs_.erase(inputs_.begin(), inputs_.upper_bound(step_));
  ++step_;
}

void ArbiterService::command_fallback(StepInputs& in, const std::string& reason) {
  const std::size_t fallback = settings_.fallback.value_or(0);  // no declared fallback: every robot stays
  transport::CommandMsg c;
  c.step = step_;
  c.joint_action = static_cast<std::uint32_t>(fallback);
  c.proposed = in.proposal ? static_cast<std::int32_t>(in.proposal->joint_action) : -1;
  c.filtered = !in.proposal || in.proposal->joint_action != fallback;
  c.feasible = false;
  c.fallback = true;
  c.reason = reason;
  transport_.publish(c);
  events_.warn("step " + std::to_string(step_) + ": fallback commanded: " + reason);

  ++summary_.decisions;
  ++summary_.fallbacks;
  summary_.interventions += c.filtered ? 1 : 0;
  if (in.belief) used_digest_[step_] = in.belief->digest;
  commanded_.push_back(c.joint_action);
  proposed_.push_back(c.proposed);
  if (log_) {
    *log_ << "{\"step\":" << step_ << ",\"proposed\":" << (in.proposal ? std::to_string(in.proposal->joint_action) : "null")
          << ",\"source\":" << (in.proposal ? json_quote(in.proposal->source) : "null") << ",\"command\":" << fallback
          << ",\"moves\":" << json_moves(model_, fallback) << ",\"fallback\":true"
          << ",\"filtered\":" << (c.filtered ? "true" : "false") << ",\"feasible\":null"
          << ",\"reason\":" << json_quote(reason)
          << ",\"belief_digest\":" << (in.belief ? json_quote(hex_digest(in.belief->digest)) : "null")
          << ",\"digests\":" << json_digests(in.digests) << "}\n";
    log_->flush();
  }
  // The belief used next step must be b^{t} of a decided step; a fallback breaks the chain.
  previous_belief_.reset();
  previous_step_.reset();
  inputs_.erase(inputs_.begin(), inputs_.upper_bound(step_));
  ++step_;
}

void ArbiterService::finish() {
  finished_ = true;
  if (log_) {
    *log_ << "{\"event\":\"end\",\"outcome\":" << json_quote(summary_.outcome) << ",\"steps\":" << summary_.steps
          << ",\"decisions\":" << summary_.decisions << ",\"interventions\":" << summary_.interventions
          << ",\"constraint_violations\":" << summary_.constraint_violations
          << ",\"belief_safety_violations\":" << summary_.belief_safety_violations
          << ",\"fallbacks\":" << summary_.fallbacks << ",\"dropped_proposals\":" << summary_.dropped_proposals << "}\n";
    log_->flush();
  }
  events_.info("mission ended (" + summary_.outcome + ", " + std::to_string(summary_.steps) + " steps, " +
               std::to_string(summary_.interventions) + " interventions, " + std::to_string(summary_.fallbacks) +
               " fallbacks)");
  transport_.publish(transport::StatusMsg{format_status({{"process", "arbiter"},
                                                         {"event", "done"},
                                                         {"decisions", std::to_string(summary_.decisions)},
                                                         {"interventions", std::to_string(summary_.interventions)}})});
}

}  // namespace beliefguard::services
