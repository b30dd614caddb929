#include "run_report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <variant>

#include "decision_log_format.hpp"
#include "json_text.hpp"

namespace beliefguard::cli {
namespace {

using nlohmann::ordered_json;

ordered_json memory_json(const std::optional<services::MemoryGrowth>& g) {
  if (!g) return nullptr;
  return {{"from_step", g->from_step},
          {"to_step", g->to_step},
          {"rss_kb_filled", g->rss_kb_filled},
          {"rss_kb_mid", g->rss_kb_mid},
          {"rss_kb_end", g->rss_kb_end},
          {"growth_kb_per_1000_steps",
           std::round(g->kb_per_1000_steps * 100.0) / 100.0},  // kB: 2 places
          {"samples", g->samples}};
}

ordered_json process_json(const ProcessRecord& p) {
  return {{"name", p.name},
          {"exit", services::nullable(p.exit)},
          {"starts", p.starts},
          {"killed", p.killed},
          {"peak_rss_kb", p.peak_rss_kb},
          {"memory", memory_json(p.memory)}};
}

ordered_json fault_json(const FiredFault& f) {
  return {{"spec", f.spec},
          {"fired", true},
          {"step", services::nullable(f.step)},
          {"ms", f.ms},
          {"carried_out", f.note.empty()}};
}

ordered_json not_fired_json(const std::string& spec) {
  return {
      {"spec", spec}, {"fired", false}, {"step", nullptr}, {"ms", nullptr}, {"carried_out", false}};
}

// The steps to report: the end line's; without one, what the log holds (a soak stopped by its time
// bound: what the world executed).
std::uint64_t steps_of(const RunReport& r) {
  if (r.end.outcome != "none") return r.end.steps;
  return r.bounded_stop ? r.executed_steps : r.steps_decided;
}

void write_memory_table(const RunReport& r, std::ostream& out) {
  out << "memory (RSS, kB) over each process's longest incarnation, from "
      << r.memory_judged_after_steps
      << " steps into it (the DDS histories filled) to its end: process | peak | steps judged "
         "| RSS at their start | 50% | end | growth in kB per 1000 steps (fit over the second "
         "half)\n";
  for (const ProcessRecord& p : r.processes) {
    out << "  " << p.name << " | " << p.peak_rss_kb << " | ";
    if (!p.memory) {
      out << "no incarnation long enough to judge\n";
      continue;
    }
    const services::MemoryGrowth& g = *p.memory;
    char slope[32];
    std::snprintf(slope, sizeof slope, "%+.1f", g.kb_per_1000_steps);
    out << g.from_step << "–" << g.to_step << " | " << g.rss_kb_filled << " | " << g.rss_kb_mid
        << " | " << g.rss_kb_end << " | " << slope << '\n';
  }
}

// "success after 27 steps"; without an end line, what the steps are.
std::string outcome_text(const RunReport& r) {
  const std::string steps = std::to_string(steps_of(r));
  if (r.end.outcome != "none") return r.end.outcome + " after " + steps + " steps";
  if (r.bounded_stop) return "stopped by the time bound after " + steps + " steps executed";
  return "no outcome (no end line in the decision log) after " + steps + " steps decided";
}

}  // namespace

DecisionLogRead read_decision_log(const std::filesystem::path& decision_log) {
  DecisionLogRead r;
  std::ifstream in(decision_log);
  std::uint64_t n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.empty()) continue;
    services::DecisionLogRecord record;
    try {
      record =
          services::parse_decision_log_line(line, decision_log.string() + ":" + std::to_string(n));
    } catch (const services::DecisionLogError& e) {
      r.errors.push_back(e.what());
      continue;
    }
    if (const auto* end = std::get_if<services::LogEnd>(&record)) {
      r.end.outcome = end->outcome;
      r.end.steps = end->steps;
      r.end.interventions = end->interventions;
      r.end.constraint_violations = end->constraint_violations;
      r.end.belief_safety_violations = end->belief_safety_violations;
    } else if (const auto* d = std::get_if<services::LogDecision>(&record)) {
      sim::LoggedStep step;
      step.commanded = d->command;
      step.proposed = d->proposed;
      r.logged.push_back(step);
    }
  }
  return r;
}

KillCount count_kills(const std::vector<FaultSpec>& plan,
                      const std::vector<FiredFault>& fired,
                      std::optional<std::uint64_t> decided_at_stop,
                      const std::string& outcome) {
  KillCount count;
  for (std::size_t i = 0; i < fired.size(); ++i) {
    if (plan[i].action != FaultSpec::Action::kKill || !fired[i].note.empty()) continue;
    ++count.kills;
    bool restarted = false;
    for (std::size_t j = i + 1; j < fired.size(); ++j) {
      if (plan[j].process != plan[i].process || plan[j].action != FaultSpec::Action::kRestart)
        continue;
      restarted = true;
      if (fired[j].note.empty() && decided_at_stop &&
          (!fired[j].step || *decided_at_stop > *fired[j].step))
        ++count.survived;
      break;
    }
    if (!restarted && outcome != "none" && decided_at_stop && fired[i].step &&
        *decided_at_stop > *fired[i].step)
      ++count.survived;
  }
  return count;
}

std::string run_report_json(const RunReport& r) {
  // A time-bounded run that stopped before the end line says so, with the steps the world executed.
  const bool stopped = r.bounded_stop && r.end.outcome == "none";
  ordered_json processes = ordered_json::array();
  for (const ProcessRecord& p : r.processes) processes.push_back(process_json(p));
  ordered_json faults = ordered_json::array();
  for (const FiredFault& f : r.faults) faults.push_back(fault_json(f));
  for (const std::string& spec : r.not_fired) faults.push_back(not_fired_json(spec));
  return services::json_line({{"outcome", stopped ? std::string("stopped") : r.end.outcome},
                              {"steps", steps_of(r)},
                              {"interventions", r.end.interventions},
                              {"constraint_violations", r.end.constraint_violations},
                              {"belief_safety_violations", r.end.belief_safety_violations},
                              {"processes", processes},
                              {"faults", faults},
                              {"executed_steps", r.executed_steps},
                              {"unchecked_commands", r.unchecked_commands},
                              {"kills", r.kills.kills},
                              {"kills_survived", r.kills.survived}}) +
         '\n';
}

std::string run_report_text(const RunReport& r) {
  std::ostringstream out;
  out << r.mission_name << " over " << r.dds << " (domain " << r.domain << ", seed " << r.seed
      << ", " << r.replicas << (r.replicas == 1 ? " replica" : " replicas")
      << "): " << outcome_text(r) << ", " << r.end.interventions << " interventions, "
      << r.end.constraint_violations << " constraint violations, " << r.end.belief_safety_violations
      << " belief-safety violations\n";
  for (const ProcessRecord& p : r.processes) {
    out << "  " << p.name << ": exit " << (p.exit ? std::to_string(*p.exit) : std::string("?"));
    if (p.starts > 1 || p.killed > 0 || p.deferred)
      out << " (started " << p.starts << "×, killed " << p.killed << "× by faults)";
    out << '\n';
  }
  if (r.soak || !r.faults.empty())
    out << "steps executed " << r.executed_steps << ", kills " << r.kills.kills << " (survived "
        << r.kills.survived << "), commands executed without a check " << r.unchecked_commands
        << '\n';
  if (r.soak) write_memory_table(r, out);
  for (const FiredFault& f : r.faults)
    out << "  fault " << f.spec << ": "
        << (f.note.empty() ? "carried out" : "not carried out: " + f.note) << " at " << f.ms
        << " ms" << (f.step ? ", after step " + std::to_string(*f.step) : std::string()) << '\n';
  for (const std::string& spec : r.not_fired)
    out << "  fault " << spec << ": not fired (the run ended before its trigger)\n";
  out << "logs, decisions.jsonl" << (r.picture ? " and mission.svg" : "") << " in " << r.out_dir
      << '\n';
  return out.str();
}

}  // namespace beliefguard::cli
