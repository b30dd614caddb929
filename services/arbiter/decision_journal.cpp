// The decision log's lines as the arbiter writes them (write-ahead: a line is flushed before its
// command is published), and a resume's reading of an earlier arbiter's lines.
#include "decision_journal.hpp"

#include <stdexcept>
#include <utility>

#include "mission_codec.hpp"

namespace beliefguard::services {
namespace {

constexpr std::size_t kRepublishDepth = 1000;

// Each agent's local action, by name.
std::vector<std::string> moves(const sim::MissionModel& model, std::size_t a) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < model.num_agents(); ++i)
    out.push_back(model.local_action_name(i, model.local_action(a, i)));
  return out;
}

void add_safety_fields(LogDecision& line, const BeliefSafetyCount& safety) {
  line.belief_safety_violations = safety.violations();
  line.judged_through = safety.through();
}

}  // namespace

void ArbiterSummary::count(const transport::CommandMsg& c, bool constraint_violation) {
  ++decisions;
  interventions += c.filtered ? 1 : 0;
  constraint_violations += constraint_violation ? 1 : 0;
  fallbacks += c.fallback ? 1 : 0;
}

LogStart start_line(const sim::MissionModel& model,
                    const FallbackPolicy& fallback,
                    const std::string& scenario,
                    std::uint64_t seed,
                    std::chrono::milliseconds step_timeout) {
  LogStart start;
  start.scenario = scenario;
  start.mission = transport::hex_digest(model.identity());
  start.model = sim::to_string(model.kind());
  start.seed = seed;
  start.algorithm = to_string(model.algorithm());
  start.lookahead = to_string(model.lookahead());
  if (fallback.declared()) start.fallback = static_cast<std::uint32_t>(*fallback.declared());
  start.step_timeout_ms = static_cast<std::uint64_t>(step_timeout.count());
  start.robots = model.agent_names();
  return start;
}

void check_resumable(const DecisionLogState& state, const LogStart& mine) {
  const auto differs = [](const std::string& what, const std::string& logged,
                          const std::string& ours) {
    if (logged != ours)
      throw std::invalid_argument("the decision log was written for " + what + " " + logged +
                                  ", this arbiter has " + ours + ": refusing to resume from it");
  };
  differs("scenario", state.scenario, mine.scenario);
  differs("mission", state.mission, mine.mission);
  differs("seed", std::to_string(state.seed), std::to_string(mine.seed));
  differs("algorithm", state.algorithm, mine.algorithm);
  differs("lookahead", state.lookahead, mine.lookahead);
}

ArbiterSummary summary_of(const DecisionLogState& state) {
  ArbiterSummary s;
  for (const LoggedDecision& d : state.decisions) s.count(d.command, d.constraint_violation);
  s.agents_lost = state.agents_lost;
  s.agent_clashes = state.agent_clashes;
  s.belief_safety_violations = state.belief_safety_violations;
  return s;
}

std::optional<LatchedFallback> latch_of(const DecisionLogState& state) {
  for (const LoggedDecision& d : state.decisions)
    if (d.command.fallback && d.cause && FallbackPolicy::latches(*d.cause))
      return LatchedFallback{*d.cause, d.command.reason};
  return std::nullopt;
}

std::vector<transport::CommandMsg> commands_to_republish(const DecisionLogState& state,
                                                         const sim::MissionModel& model) {
  std::vector<transport::CommandMsg> out;
  const std::size_t n = state.decisions.size();
  for (std::size_t i = n > kRepublishDepth ? n - kRepublishDepth : 0; i < n; ++i) {
    // The log holds the decision, not the wire's stamps: this mission's identity and the local
    // actions.
    transport::CommandMsg c = state.decisions[i].command;
    c.mission = model.identity();
    c.local_actions = local_actions(model, c.joint_action);
    out.push_back(std::move(c));
  }
  return out;
}

void DecisionJournal::decision(const transport::CommandMsg& c,
                               const StepInput& in,
                               const sim::MissionDecision& d,
                               const BeliefSafetyCount& safety) {
  if (!enabled()) return;
  const DecisionReport& report = d.report;
  const CandidateReport& taken = report.candidate(c.joint_action);
  LogDecision line;
  line.step = c.step;
  line.proposed = in.proposal->joint_action;
  line.source = in.proposal->source;
  line.command = c.joint_action;
  line.moves = moves(model_, c.joint_action);
  line.filtered = c.filtered;
  line.feasible = report.feasible;
  line.proposal_admissible = report.candidate(in.proposal->joint_action).admissible;
  line.constraint_violation = report.feasible && !taken.admissible;
  line.h = d.h;
  line.h_min = d.h_min;  // written null when not finite
  line.margin = taken.margin;
  line.reason = report.reason;
  line.belief_replica = in.belief->replica;
  line.belief_digest = in.belief->digest;
  line.digests = in.digests;
  add_safety_fields(line, safety);
  write(line);
}

void DecisionJournal::fallback(const transport::CommandMsg& c,
                               const StepInput& in,
                               FallbackCause cause,
                               const BeliefSafetyCount& safety) {
  if (!enabled()) return;
  LogDecision line;
  line.step = c.step;
  if (in.proposal) {
    line.proposed = in.proposal->joint_action;
    line.source = in.proposal->source;
  }
  line.command = c.joint_action;
  line.moves = moves(model_, c.joint_action);
  line.fallback = true;
  line.filtered = c.filtered;
  line.reason = c.reason;
  line.cause = cause;
  if (in.belief) line.belief_digest = in.belief->digest;
  line.digests = in.digests;
  add_safety_fields(line, safety);
  write(line);
}

void DecisionJournal::write(const DecisionLogRecord& line) {
  if (!log_.write(line))
    throw std::runtime_error(
        "the decision log cannot be written: nothing is commanded without its log line");
}

void DecisionJournal::end(const ArbiterSummary& summary) {
  LogEnd end;
  end.outcome = summary.outcome;
  end.steps = summary.steps;
  end.decisions = summary.decisions;
  end.interventions = summary.interventions;
  end.constraint_violations = summary.constraint_violations;
  end.belief_safety_violations = summary.belief_safety_violations;
  end.fallbacks = summary.fallbacks;
  end.dropped_proposals = summary.dropped_proposals;
  end.agents_lost = summary.agents_lost;
  end.agent_clashes = summary.agent_clashes;
  (void)log_.write(end);
}

}  // namespace beliefguard::services
