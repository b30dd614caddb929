// The decision-log audit: one pass over the JSON lines, then the executed log against it.
#include "decision_log_check.hpp"

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <set>
#include <stdexcept>
#include <variant>

#include "commands.hpp"
#include "decision_log_format.hpp"
#include "json_text.hpp"
#include "status.hpp"

namespace beliefguard::cli {
namespace {

namespace fs = std::filesystem;

struct LoggedStep {
  std::uint64_t command = 0;
  std::uint64_t line = 0;
};

std::string where(const std::string& file, std::uint64_t line) {
  return file + ":" + std::to_string(line);
}

std::string not_a_log(const std::string& file, std::uint64_t line, const std::string& why) {
  return where(file, line) + ": not a decision log: " + why;
}

}  // namespace

DecisionLogAudit audit_decision_log(const std::string& decision_log,
                                    const std::string& executed_log) {
  std::ifstream in(decision_log);
  if (!in) throw std::runtime_error(decision_log + ": cannot open the decision log");
  DecisionLogAudit a;
  std::map<std::uint64_t, LoggedStep> steps;  // step → the first checked decision
  // step → commands shown checked (or fallbacks with a reason)
  std::map<std::uint64_t, std::set<std::uint64_t>> ok;
  std::uint64_t n = 0;
  for (std::string text; std::getline(in, text);) {
    ++n;
    if (text.empty()) continue;
    ++a.lines;
    services::DecisionLogRecord record;
    try {
      record = services::parse_decision_log_line(text, where(decision_log, n));
    } catch (const services::DecisionLogError& e) {
      if (a.lines == 1) throw NotADecisionLog(not_a_log(decision_log, n, e.detail()));
      a.problems.push_back(e.place() + ": " + e.detail());
      continue;
    }
    if (a.lines == 1 && !std::holds_alternative<services::LogStart>(record))
      throw NotADecisionLog(not_a_log(decision_log, n, "the first line is not the start line"));
    if (const auto* end = std::get_if<services::LogEnd>(&record)) a.outcome = end->outcome;
    const auto* d = std::get_if<services::LogDecision>(&record);
    if (!d) continue;  // start, end and the other event lines carry no command
    const std::uint64_t step = d->step;
    const std::uint64_t command = d->command;
    const std::string at = where(decision_log, n) + " (step " + std::to_string(step) + ")";
    const bool checked = d->feasible.has_value();
    if (!checked && !FallbackPolicy::explains(d->fallback, d->reason))
      a.problems.push_back(at + ": command " + std::to_string(command) +
                           " with neither a check nor a fallback reason");
    else
      ok[step].insert(command);

    // Replicas must agree bit for bit: every digest on the line, and the one the decision used.
    std::map<std::string, std::string> digests;
    for (const auto& [replica, digest] : d->digests)
      digests[std::to_string(replica)] = transport::hex_digest(digest);
    if (d->belief_digest && d->belief_replica)
      digests["used"] = transport::hex_digest(*d->belief_digest);
    std::set<std::string> distinct;
    for (const auto& [replica, digest] : digests) distinct.insert(digest);
    if (distinct.size() > 1) {
      std::string list;
      for (const auto& [replica, digest] : digests)
        list += (list.empty() ? "" : ", ") + replica + "=" + digest;
      a.problems.push_back(at + ": replicas disagree on the belief (" + list + ")");
    }

    if (const auto seen = steps.find(step); seen != steps.end()) {
      if (seen->second.command != command)
        a.problems.push_back(at + ": step decided twice with different commands (" +
                             std::to_string(seen->second.command) + " at line " +
                             std::to_string(seen->second.line) + ", now " +
                             std::to_string(command) + ")");
      else
        ++a.relogged;
      continue;
    }
    if (a.last_step && step != *a.last_step + 1 && step > *a.last_step)
      a.problems.push_back(at + ": steps " + std::to_string(*a.last_step + 1) + ".." +
                           std::to_string(step - 1) + " were never decided");
    if (!a.last_step && step != 0)
      a.problems.push_back(at + ": the first decision is not for step 0");
    if (a.last_step && step < *a.last_step)
      a.problems.push_back(at + ": out of order (after step " + std::to_string(*a.last_step) + ")");
    steps[step] = {command, n};
    a.last_step = a.last_step ? std::max(*a.last_step, step) : step;
    ++a.decisions;
    a.fallbacks += d->fallback ? 1 : 0;
  }

  if (a.lines == 0)
    throw NotADecisionLog(decision_log +
                          ": no line at all: not a decision log (the arbiter writes its start line "
                          "before anything else)");

  if (!executed_log.empty()) {
    std::ifstream ex(executed_log);
    if (!ex) throw std::runtime_error(executed_log + ": cannot open the executed log");
    std::uint64_t line = 0;
    for (std::string text; std::getline(ex, text);) {
      ++line;
      if (text.empty()) continue;
      std::uint64_t step = 0, action = 0;
      char extra = 0;
      if (std::sscanf(text.c_str(), "%" SCNu64 " %" SCNu64 " %c", &step, &action, &extra) != 2) {
        a.problems.push_back(where(executed_log, line) + ": expected \"STEP JOINT_ACTION\", got '" +
                             text + "'");
        continue;
      }
      ++a.executed_steps;
      const auto it = ok.find(step);
      if (it == ok.end() || !it->second.count(action)) {
        ++a.unchecked;
        a.problems.push_back(where(executed_log, line) + ": step " + std::to_string(step) +
                             ": the robots executed joint action " + std::to_string(action) +
                             ", which the decision log does not show checked");
      }
    }
  }
  return a;
}

int run_check_log(const CheckLogOptions& o, std::ostream& out, std::ostream& err) {
  fs::path log = o.path;
  std::error_code ec;
  if (fs::is_directory(log, ec)) log /= "decisions.jsonl";
  std::string executed = o.executed;
  if (executed.empty() && fs::exists(log.parent_path() / "executed.txt", ec))
    executed = (log.parent_path() / "executed.txt").string();
  DecisionLogAudit a;
  try {
    a = audit_decision_log(log.string(), executed);
  } catch (const std::exception& e) {
    err << "beliefguard check-log: " << e.what() << '\n';
    return kExitBadInput;
  }
  if (o.json) {
    out << services::json_line({{"log", log.string()},
                                {"decisions", a.decisions},
                                {"last_step", services::nullable(a.last_step)},
                                {"fallbacks", a.fallbacks},
                                {"relogged", a.relogged},
                                {"executed_steps", a.executed_steps},
                                {"unchecked_commands", a.unchecked},
                                {"outcome", services::nullable(a.outcome)},
                                {"problems", a.problems}})
        << '\n';
  } else {
    out << log.string() << ": " << a.decisions << " decisions"
        << (a.last_step ? " (steps 0.." + std::to_string(*a.last_step) + ")" : std::string())
        << ", " << a.fallbacks << " fallbacks, " << a.relogged << " re-logged after a restart";
    if (!executed.empty())
      out << "; " << a.executed_steps << " executed steps, " << a.unchecked << " without a check";
    out << "; outcome " << a.outcome.value_or("none (no end line)") << '\n';
    for (const std::string& p : a.problems) out << "  problem: " << p << '\n';
    if (a.problems.empty())
      out << "  every step decided once, every command checked, replicas agree\n";
  }
  return a.problems.empty() ? kExitOk : kExitFailure;
}

}  // namespace beliefguard::cli
