// The decision log read back for a resume: the typed records (decision_log_format.hpp), checked
// for what a resume relies on — one mission, steps consecutive from 0, joint actions in range.
#include "decision_log.hpp"

#include <cmath>
#include <limits>
#include <variant>

namespace beliefguard::services {
namespace {

// Folds the records into the state, line by line.
class Resume {
 public:
  Resume(const std::string& where, std::size_t joint_actions)
      : where_(where), joint_actions_(joint_actions) {}

  void take(const DecisionLogEntry& e) {
    place_ = where_ + ":" + std::to_string(e.line);
    if (state_.ended) fail("a line after the mission's end");
    if (const auto* start = std::get_if<LogStart>(&e.record)) {
      if (header_) fail("a second start line");
      header_ = true;
      state_.scenario = start->scenario;
      state_.mission = start->mission;
      state_.seed = start->seed;
      state_.algorithm = start->algorithm;
      state_.lookahead = start->lookahead;
      return;
    }
    if (!header_) fail("the start line must come first");
    if (const auto* d = std::get_if<LogDecision>(&e.record)) {
      decision(*d);
    } else if (std::holds_alternative<LogEnd>(e.record)) {
      state_.ended = true;
    } else if (std::holds_alternative<LogResume>(e.record)) {
      ++state_.resumes;
    } else if (std::holds_alternative<LogAgentLost>(e.record)) {
      ++state_.agents_lost;
    } else if (std::holds_alternative<LogAgentClash>(e.record)) {
      ++state_.agent_clashes;
    }  // agent_back, arbiter_clash: nothing to rebuild (an arbiter clash latches by its fallbacks)
  }

  DecisionLogState finish(std::size_t lines) {
    if (!header_ && lines > 0) throw DecisionLogError(where_, "no start line");
    return std::move(state_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw DecisionLogError(place_, what); }

  void decision(const LogDecision& line) {
    if (line.step != state_.decisions.size())
      fail("step " + std::to_string(line.step) + " where step " +
           std::to_string(state_.decisions.size()) + " was expected");
    if (line.command >= joint_actions_)
      fail("joint action " + std::to_string(line.command) + " out of range");
    if (line.proposed && *line.proposed >= joint_actions_)
      fail("proposed joint action " + std::to_string(*line.proposed) + " out of range");
    // Without its cause a resumed arbiter could not tell whether the fallback latched.
    if (line.fallback && !line.cause) fail("a fallback without a \"cause\"");
    LoggedDecision d;
    transport::CommandMsg& c = d.command;
    c.step = line.step;
    c.joint_action = line.command;
    if (line.proposed) c.proposed = static_cast<std::int32_t>(*line.proposed);
    c.fallback = line.fallback;
    c.filtered = line.filtered;
    c.feasible = line.feasible.value_or(false);
    c.h = line.h_min.value_or(0.0);
    // As published: a fallback carries no report (0), a decision's missing margin is the lowest
    // double.
    c.margin = line.margin.value_or(line.fallback ? 0.0 : std::numeric_limits<double>::lowest());
    c.reason = line.reason;
    d.constraint_violation = line.constraint_violation.value_or(false);
    d.belief_digest = line.belief_digest;
    d.cause = line.cause;
    if (line.belief_safety_violations)
      state_.belief_safety_violations = *line.belief_safety_violations;
    if (line.judged_through) state_.judged_through = line.judged_through;
    if (line.step == 0 && !line.fallback) {
      for (const double v : line.h)
        if (!std::isfinite(v)) fail("\"h\" holds a value that is not a finite number");
      state_.h_at_start = line.h;
    }
    state_.decisions.push_back(std::move(d));
  }

  const std::string& where_;
  std::size_t joint_actions_;
  std::string place_;
  bool header_ = false;
  DecisionLogState state_;
};

}  // namespace

std::size_t complete_prefix(const std::string& text) {
  const std::size_t last = text.rfind('\n');
  return last == std::string::npos ? 0 : last + 1;
}

DecisionLogState read_decision_log(std::istream& in,
                                   const std::string& where,
                                   std::size_t joint_actions) {
  Resume resume(where, joint_actions);
  std::size_t lines = 0;
  for_each_decision_log_line(in, where, [&](const DecisionLogEntry& e) {
    resume.take(e);
    lines = e.line;
  });
  return resume.finish(lines);
}

}  // namespace beliefguard::services
