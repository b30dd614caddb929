#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>

#include "beliefguard/belief/belief_filter.hpp"
#include "beliefguard/config/safety_spec.hpp"
#include "beliefguard/io/model_loader.hpp"
#include "beliefguard/sim/flat_mission.hpp"
#include "beliefguard/synthesis/flat_oracle.hpp"
#include "beliefguard/synthesis/synthesis.hpp"
#include "json_out.hpp"
#include "trace_reader.hpp"

namespace beliefguard::cli {
namespace {

/// A trace problem: `TRACE:LINE: error: message`, exit code attached.
struct TraceFailure {
  int exit_code;
  std::string message;
};

std::string trace_error(const std::string& trace, int line, const std::string& message) {
  return trace + ":" + std::to_string(line) + ": error: " + message;
}

LoadedModel load_or_report(const std::string& file, std::ostream& err) {
  LoadedModel loaded = load_model(file);
  for (const Diagnostic& w : loaded.warnings) err << w.to_string() << '\n';
  return loaded;
}

std::size_t nonzeros(const std::vector<TransitionMatrix>& ms) {
  std::size_t n = 0;
  for (const auto& m : ms) n += static_cast<std::size_t>(m.nonZeros());
  return n;
}
std::size_t nonzeros(const std::vector<ObservationMatrix>& ms) {
  std::size_t n = 0;
  for (const auto& m : ms) n += static_cast<std::size_t>(m.nonZeros());
  return n;
}

std::size_t parse_joint(
    const Mpomdp& m, const std::string& text, bool action, const TraceReader& reader, int line) {
  std::string why;
  const std::optional<std::size_t> index =
      action ? m.find_joint_action(text, &why) : m.find_joint_observation(text, &why);
  if (!index) throw TraceFailure{kExitBadInput, trace_error(reader.name(), line, why)};
  return *index;
}

/// Opens the trace file, or standard input when absent.
struct TraceSource {
  std::ifstream file;
  std::istream* stream = nullptr;
  std::string name;
};

void open_trace(TraceSource& source, const std::optional<std::string>& path, std::istream& in) {
  if (!path || *path == "-") {
    source.stream = &in;
    source.name = "<stdin>";
    return;
  }
  source.file.open(*path);
  if (!source.file) throw TraceFailure{kExitBadInput, *path + ": error: cannot open trace file"};
  source.stream = &source.file;
  source.name = *path;
}

void write_belief_line(std::ostream& out,
                       const Mpomdp& m,
                       std::size_t step,
                       std::optional<std::size_t> action,
                       std::optional<std::size_t> observation,
                       const Belief& b) {
  ordered_json line{{"step", step}};
  if (action) {
    line["action"] = *action;
    line["observation"] = services::nullable(observation);
  }
  line["belief"] = json_array(b);
  line["rewards"] = json_array(expected_rewards(m, b));
  out << services::json_line(line) << '\n';
}

}  // namespace

// ---------------------------------------------------------------------------------------------
int run_check_model(const CheckModelOptions& options, std::ostream& out, std::ostream& err) {
  try {
    const LoadedModel loaded = load_or_report(options.file, err);
    const Mpomdp& m = loaded.model;
    const std::size_t t_nnz = nonzeros(m.transitions), o_nnz = nonzeros(m.observations);
    if (options.json) {
      ordered_json agents = ordered_json::array();
      for (const AgentSpec& agent : m.agents)
        agents.push_back({{"name", agent.name},
                          {"actions", agent.actions},
                          {"observations", agent.observations}});
      ordered_json warnings = ordered_json::array();
      for (const Diagnostic& d : loaded.warnings) warnings.push_back(d.to_string());
      ordered_json line{{"file", options.file},
                        {"agents", agents},
                        {"states", m.num_states()},
                        {"joint_actions", m.num_joint_actions()},
                        {"joint_observations", m.num_joint_observations()},
                        {"discount", m.discount},
                        {"values", m.values == ValueSense::kReward ? "reward" : "cost"},
                        {"nonzeros", {{"T", t_nnz}, {"O", o_nnz}}},
                        {"warnings", warnings}};
      if (options.states) line["state_names"] = m.states;  // state q at position q
      out << services::json_line(line) << '\n';
    } else {
      out << "model:              " << options.file << '\n';
      out << "agents:             " << m.num_agents() << '\n';
      for (std::size_t i = 0; i < m.num_agents(); ++i) {
        const AgentSpec& agent = m.agents[i];
        auto list = [](const std::vector<std::string>& names) {
          std::string s;
          for (std::size_t k = 0; k < names.size(); ++k) s += (k ? " " : "") + names[k];
          return s;
        };
        out << "  " << i << " " << agent.name << ": " << agent.actions.size() << " actions ("
            << list(agent.actions) << "), " << agent.observations.size() << " observations ("
            << list(agent.observations) << ")\n";
      }
      out << "states:             " << m.num_states() << '\n';
      out << "joint actions:      " << m.num_joint_actions() << '\n';
      out << "joint observations: " << m.num_joint_observations() << '\n';
      out << "discount:           " << m.discount << '\n';
      out << "values:             " << (m.values == ValueSense::kReward ? "reward" : "cost")
          << '\n';
      out << "non-zeros:          T " << t_nnz << ", O " << o_nnz << '\n';
      if (options.states) {
        out << "state names (index name):\n";
        for (std::size_t q = 0; q < m.num_states(); ++q)
          out << "  " << q << ' ' << m.states[q] << '\n';
      }
    }
    return kExitOk;
  } catch (const InputError& e) {
    err << e.what() << '\n';
    return kExitBadInput;
  }
}

// ---------------------------------------------------------------------------------------------
int run_filter(const FilterOptions& options,
               std::istream& in,
               std::ostream& out,
               std::ostream& err) {
  Mpomdp m;
  try {
    m = load_or_report(options.file, err).model;
  } catch (const InputError& e) {
    err << e.what() << '\n';
    return kExitBadInput;
  }
  try {
    TraceSource source;
    open_trace(source, options.trace, in);
    TraceReader reader(*source.stream, source.name);
    Belief b = m.start;
    write_belief_line(out, m, 0, std::nullopt, std::nullopt, b);
    std::size_t step = 0;
    while (std::optional<TraceLine> line = reader.next()) {
      if (line->fields.size() != 2)
        throw TraceFailure{kExitBadInput,
                           trace_error(reader.name(), line->line,
                                       "expected 'ACTION OBSERVATION', found " +
                                           std::to_string(line->fields.size()) + " fields")};
      const std::size_t a = parse_joint(m, line->fields[0], true, reader, line->line);
      const std::size_t z = parse_joint(m, line->fields[1], false, reader, line->line);
      try {
        b = update(m, b, a, z);
      } catch (const ImpossibleObservation& e) {
        throw TraceFailure{kExitImpossible, trace_error(reader.name(), line->line, e.what())};
      }
      write_belief_line(out, m, ++step, a, z, b);
    }
    out.flush();
    return kExitOk;
  } catch (const TraceFailure& f) {
    out.flush();
    err << f.message << '\n';
    return f.exit_code;
  } catch (const InputError& e) {  // the trace reader's: a line too long, not text, unreadable
    out.flush();
    err << e.what() << '\n';
    return kExitBadInput;
  }
}

// ---------------------------------------------------------------------------------------------
namespace {

struct ShieldSetup {
  Mpomdp model;
  SafetySpec spec;
  Algorithm algorithm = Algorithm::kGreedy;
  Lookahead lookahead = Lookahead::kPredicted;
  std::vector<NamedBarrier> constraints;
};

void write_decision(std::ostream& out,
                    std::size_t step,
                    const DecisionReport& report,
                    std::optional<std::size_t> true_state,
                    std::optional<std::size_t> observation,
                    std::optional<double> h_posterior) {
  ordered_json line{{"step", step},
                    {"h", report.h},
                    {"algorithm", to_string(report.algorithm)},
                    {"nominal", services::nullable(report.nominal)},
                    {"action", report.action},
                    {"filtered", report.filtered},
                    {"feasible", report.feasible}};
  if (true_state) {
    line["true_state"] = *true_state;
    line["observation"] = services::nullable(observation);
    line["h_posterior"] = services::nullable(h_posterior);
  }
  line["reason"] = report.reason;
  ordered_json candidates = ordered_json::array();
  for (const CandidateReport& c : report.candidates)
    candidates.push_back({{"action", c.action},
                          {"h_next", services::nullable(c.h_next)},
                          {"margin", services::nullable(c.margin)},
                          {"reward", c.reward},
                          {"admissible", c.admissible},
                          {"rejected_by", c.rejected_by}});
  line["candidates"] = std::move(candidates);
  out << services::json_line(line) << '\n';
}

std::string table_header(bool with_state) {
  std::ostringstream s;
  s << std::left << std::setw(5) << "step" << std::setw(12) << "h" << std::setw(22) << "nominal"
    << std::setw(22) << "action" << std::setw(9) << "filtered" << std::setw(9) << "feasible"
    << std::setw(11) << "admissible" << (with_state ? "state after     " : "") << "reason";
  return s.str();
}

void write_table_row(std::ostream& out,
                     const Mpomdp& m,
                     std::size_t step,
                     const DecisionReport& report,
                     const std::string& true_state = {}) {
  std::ostringstream h;
  h << std::setprecision(5) << report.h;
  out << std::left << std::setw(5) << step << std::setw(12) << h.str() << std::setw(22)
      << (report.nominal ? m.joint_action_name(*report.nominal) : std::string("-")) << std::setw(22)
      << m.joint_action_name(report.action) << std::setw(9) << (report.filtered ? "yes" : "")
      << std::setw(9) << (report.feasible ? "yes" : "NO") << std::setw(11)
      << (std::to_string(report.num_admissible) + "/" + std::to_string(report.num_candidates));
  if (!true_state.empty()) out << std::setw(16) << true_state;
  out << report.reason << '\n';
}

sim::FlatDecisionSettings decision_settings(const ShieldSetup& s) {
  return {s.constraints, s.algorithm, s.lookahead, s.spec.alpha0, s.spec.fallback};
}

struct LoopSummary {
  std::size_t steps = 0;
  std::size_t interventions = 0;
  std::size_t infeasible = 0;
  std::size_t unsafe_beliefs = 0;  // realised posteriors with h < 0
  double min_h = std::numeric_limits<double>::infinity();
  std::size_t final_state = 0;
};

/// One closed-loop run; `shielded` false executes the nominal action unchecked (for comparison).
LoopSummary closed_loop(const ShieldSetup& s,
                        std::size_t steps,
                        std::uint64_t seed,
                        bool shielded,
                        std::ostream* json,
                        std::ostream* table) {
  const Mpomdp& m = s.model;
  const sim::FlatDecisionSettings settings = decision_settings(s);
  sim::FlatTruth truth(m, seed);
  Belief b = m.start;
  std::optional<PreviousStep> previous;
  LoopSummary summary;
  summary.min_h = sim::min_h(sim::constraint_h(s.constraints, b));
  for (std::size_t t = 0; t < steps; ++t) {
    const std::size_t nominal = sim::myopic_action(m, b);
    std::size_t action = nominal;
    DecisionReport report;
    if (shielded) {
      report = sim::decide_flat_step(m, settings, b, previous ? &*previous : nullptr, nominal);
      action = report.action;
      summary.interventions += report.filtered ? 1 : 0;
      summary.infeasible += report.feasible ? 0 : 1;
    }
    const std::size_t z = truth.step(action);
    Belief next = update(m, b, action, z);
    const double h_after = sim::min_h(sim::constraint_h(s.constraints, next));
    if (shielded) {
      if (json) write_decision(*json, t, report, truth.state(), z, h_after);
      if (table) write_table_row(*table, m, t, report, m.states[truth.state()]);
    }
    summary.min_h = std::min(summary.min_h, h_after);
    summary.unsafe_beliefs += h_after < 0.0 ? 1 : 0;
    previous = PreviousStep{b, z};
    b = std::move(next);
    ++summary.steps;
  }
  summary.final_state = truth.state();
  return summary;
}

ShieldSetup setup_shield(const ShieldOptions& options, std::ostream& err) {
  ShieldSetup s;
  s.model = load_or_report(options.file, err).model;
  s.spec = load_safety_spec(options.spec, s.model);
  s.algorithm = s.spec.algorithm;
  s.lookahead = s.spec.lookahead;
  if (options.algorithm) {
    const std::optional<Algorithm> a = algorithm_from_string(*options.algorithm);
    if (!a)
      throw_input_error(
          "--algorithm", {},
          "unknown algorithm '" + *options.algorithm + "' (greedy | per-agent | filter)");
    s.algorithm = *a;
  }
  if (options.lookahead) {
    const std::optional<Lookahead> l = lookahead_from_string(*options.lookahead);
    if (!l)
      throw_input_error(
          "--lookahead", {},
          "unknown lookahead '" + *options.lookahead + "' (predicted | worst_case | paper)");
    s.lookahead = *l;
  }
  s.constraints = constraints_for(s.spec, s.algorithm, options.spec);
  return s;
}

// `shield --closed-loop N`: the shielded and the bare nominal planner on one seed, side by side.
int shield_closed_loop(const ShieldSetup& s, const ShieldOptions& options, std::ostream& out) {
  const bool table = options.format == OutputFormat::kTable;
  if (table) out << table_header(true) << '\n';
  const LoopSummary shielded = closed_loop(s, *options.closed_loop_steps, options.seed, true,
                                           table ? nullptr : &out, table ? &out : nullptr);
  const LoopSummary bare =
      closed_loop(s, *options.closed_loop_steps, options.seed, false, nullptr, nullptr);
  if (table) {
    out << "\nclosed loop, seed " << options.seed << ", " << shielded.steps << " steps, algorithm "
        << to_string(s.algorithm) << ", lookahead " << to_string(s.lookahead) << ", alpha "
        << s.spec.alpha0 << '\n';
    out << "  shielded:   " << shielded.interventions << " interventions, " << shielded.infeasible
        << " infeasible steps, min h(b_t) = " << std::setprecision(4) << shielded.min_h
        << ", steps with h(b_t) < 0: " << shielded.unsafe_beliefs << ", final true state "
        << s.model.states[shielded.final_state] << '\n';
    out << "  unshielded: min h(b_t) = " << bare.min_h
        << ", steps with h(b_t) < 0: " << bare.unsafe_beliefs << ", final true state "
        << s.model.states[bare.final_state]
        << "  (the nominal planner's actions executed unchecked, same seed)\n";
  } else {
    out << services::json_line({{"summary",
                                 {{"steps", shielded.steps},
                                  {"interventions", shielded.interventions},
                                  {"infeasible_steps", shielded.infeasible},
                                  {"min_h", shielded.min_h},
                                  {"belief_safety_violations", shielded.unsafe_beliefs},
                                  {"final_state", s.model.states[shielded.final_state]},
                                  {"unshielded_min_h", bare.min_h},
                                  {"unshielded_belief_safety_violations", bare.unsafe_beliefs},
                                  {"unshielded_final_state", s.model.states[bare.final_state]}}}})
        << '\n';
  }
  return kExitOk;
}

// The shield between steps: the belief, the step before (for the paper's lookahead), the step.
class ShieldRun {
 public:
  explicit ShieldRun(const ShieldSetup& s)
      : s_(s), settings_(decision_settings(s)), b_(s.model.start) {}

  DecisionReport decide(std::optional<std::size_t> nominal) const {
    return sim::decide_flat_step(s_.model, settings_, b_, previous_ ? &*previous_ : nullptr,
                                 nominal);
  }

  /// The update by what was executed and observed; an impossible observation throws (exit 3) and
  /// leaves the belief as it was.
  void apply(std::size_t executed, std::size_t z, const TraceReader& reader, int line) {
    std::optional<Belief> next = try_update(s_.model, b_, executed, z);
    if (!next) {
      try {
        (void)update(s_.model, b_, executed, z);  // for the typed message naming action and z
      } catch (const ImpossibleObservation& e) {
        throw TraceFailure{kExitImpossible, trace_error(reader.name(), line, e.what())};
      }
    }
    previous_ = PreviousStep{b_, z};
    b_ = std::move(*next);
    ++step_;
  }

  void write(std::ostream& out, bool table, const DecisionReport& report) const {
    if (table)
      write_table_row(out, s_.model, step_, report);
    else
      write_decision(out, step_, report, std::nullopt, std::nullopt, std::nullopt);
  }

 private:
  const ShieldSetup& s_;
  const sim::FlatDecisionSettings settings_;  // once, not a copy of the constraints per step
  Belief b_;
  std::optional<PreviousStep> previous_;
  std::size_t step_ = 0;
};

TraceFailure fields_error(const TraceReader& reader,
                          const TraceLine& line,
                          const std::string& expected) {
  return {kExitBadInput, trace_error(reader.name(), line.line,
                                     "expected '" + expected + "', found " +
                                         std::to_string(line.fields.size()) + " fields")};
}

// `shield --trace FILE`: one decision per trace line, then the update by what was executed and
// observed.
void shield_trace(const ShieldSetup& s, TraceReader& reader, bool table, std::ostream& out) {
  const Mpomdp& m = s.model;
  ShieldRun run(s);
  while (std::optional<TraceLine> line = reader.next()) {
    if (line->fields.size() != 2 && line->fields.size() != 3)
      throw fields_error(reader, *line, "EXECUTED OBSERVATION [NOMINAL]");
    const std::size_t executed = parse_joint(m, line->fields[0], true, reader, line->line);
    const std::size_t z = parse_joint(m, line->fields[1], false, reader, line->line);
    std::optional<std::size_t> nominal;
    if (line->fields.size() == 3)
      nominal = parse_joint(m, line->fields[2], true, reader, line->line);
    if (s.algorithm == Algorithm::kFilter && !nominal)
      throw TraceFailure{
          kExitBadInput,
          trace_error(reader.name(), line->line,
                      "algorithm 'filter' needs a NOMINAL joint action (third field)")};
    run.write(out, table, run.decide(nominal));
    run.apply(executed, z, reader, line->line);
  }
}

// `shield --online`: the decision for a step leaves (flushed) before what was executed at it is
// read. A bad line ends the shield or, skipped, is reported and the same kind of line read again.
void shield_online(const ShieldSetup& s,
                   TraceReader& reader,
                   bool table,
                   bool skip_bad_lines,
                   std::ostream& out,
                   std::ostream& err) {
  const Mpomdp& m = s.model;
  ShieldRun run(s);
  // Reads lines until `take` accepts one; false at the end of input.
  const auto read_until_taken = [&](const auto& take) {
    for (;;) {
      const std::optional<TraceLine> line = reader.next();
      if (!line) return false;
      try {
        take(*line);
        return true;
      } catch (const TraceFailure& f) {
        if (!table) {
          out << services::json_line({{"error", {{"line", line->line}, {"message", f.message}}}})
              << '\n';
          out.flush();
        }
        if (!skip_bad_lines) throw;
        err << f.message << " (skipped)\n";
      }
    }
  };
  for (;;) {
    std::optional<std::size_t> nominal;
    if (s.algorithm == Algorithm::kFilter && !read_until_taken([&](const TraceLine& line) {
          if (line.fields.size() != 1) throw fields_error(reader, line, "NOMINAL");
          nominal = parse_joint(m, line.fields[0], true, reader, line.line);
        }))
      return;
    run.write(out, table, run.decide(nominal));
    out.flush();
    if (!read_until_taken([&](const TraceLine& line) {
          if (line.fields.size() != 2) throw fields_error(reader, line, "EXECUTED OBSERVATION");
          const std::size_t executed = parse_joint(m, line.fields[0], true, reader, line.line);
          const std::size_t z = parse_joint(m, line.fields[1], false, reader, line.line);
          run.apply(executed, z, reader, line.line);
        }))
      return;
  }
}

int shield_lines(const ShieldSetup& s,
                 const ShieldOptions& options,
                 std::istream& in,
                 std::ostream& out,
                 std::ostream& err) {
  const bool table = options.format == OutputFormat::kTable;
  try {
    TraceSource source;
    open_trace(source, options.online ? std::nullopt : options.trace, in);
    TraceReader reader(*source.stream, source.name);
    if (table) out << table_header(false) << '\n';
    if (options.online)
      shield_online(s, reader, table, options.skip_bad_lines, out, err);
    else
      shield_trace(s, reader, table, out);
    out.flush();
    return kExitOk;
  } catch (const TraceFailure& f) {
    out.flush();
    err << f.message << '\n';
    return f.exit_code;
  } catch (const InputError& e) {
    out.flush();
    err << e.what() << '\n';
    return kExitBadInput;
  }
}

}  // namespace

int run_shield(const ShieldOptions& options,
               std::istream& in,
               std::ostream& out,
               std::ostream& err) {
  ShieldSetup s;
  try {
    s = setup_shield(options, err);
  } catch (const InputError& e) {
    err << e.what() << '\n';
    return kExitBadInput;
  }
  return options.closed_loop_steps ? shield_closed_loop(s, options, out)
                                   : shield_lines(s, options, in, out, err);
}

}  // namespace beliefguard::cli
