// Teams of many robots (issue 13): one decision of subt-team-6 and subt-team-10 by the factored
// search under `predicted` and `worst_case`, against enumeration where it can run (team-6); the
// belief update per cell·robot across team sizes (linear: equal ratios); and the whole in-process
// step of the 12×12 case study (belief update, planner, arbiter decision).
#include <benchmark/benchmark.h>

#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/grid/nominal_planner.hpp"
#include "beliefguard/sim/grid_step.hpp"
#include "beliefguard/sim/grid_truth.hpp"
#include "beliefguard/sim/mission.hpp"

namespace {

using namespace beliefguard;

/// A scenario's mission lived with the filter under `predicted`: the beliefs, proposals and
/// observations of its first steps, the states every benchmark cycles through.
struct Lived {
  GridScenario scenario;
  std::unique_ptr<grid::GridModel> model;
  std::vector<grid::GridBelief> beliefs;  // b^t
  std::vector<std::size_t> proposed;      // the planner's at b^t
  std::vector<std::size_t> taken;         // executed at t
  std::vector<grid::GridObservation> z;   // z^{t+1}
};

const Lived& lived(const std::string& name, std::size_t steps) {
  static std::map<std::string, Lived> cache;
  Lived& l = cache[name];
  if (l.model) return l;
  l.scenario =
      load_scenario(std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml");
  l.model = std::make_unique<grid::GridModel>(l.scenario.params);
  const grid::GridModel& m = *l.model;
  const grid::NominalPlanner planner(m, l.scenario.mission.planner);
  sim::GridTruth truth(m, 1);
  grid::GridBelief b = *m.update(m.initial_belief(), 0, truth.sense());
  sim::GridDecisionSettings settings = sim::decision_settings(l.scenario.mission);
  const Algorithm algorithm =
      sim::algorithm_for(sim::Policy::kFilter, m.params().carriers().size());
  for (std::size_t t = 0; t < steps && !truth.outcome(); ++t) {
    const std::size_t proposed = planner.propose(b);
    const std::size_t a =
        sim::decide_grid_step(m, settings, algorithm, b, nullptr, proposed).report.action;
    truth.move(a);
    grid::GridObservation z = truth.sense();
    std::optional<grid::GridBelief> next = m.update(b, a, z);
    if (!next) break;
    l.beliefs.push_back(b);
    l.proposed.push_back(proposed);
    l.taken.push_back(a);
    l.z.push_back(std::move(z));
    b = std::move(*next);
  }
  return l;
}

void bm_decision(benchmark::State& state,
                 const std::string& name,
                 Lookahead lookahead,
                 Search search) {
  const Lived& l = lived(name, 200);
  sim::GridDecisionSettings settings = sim::decision_settings(l.scenario.mission);
  settings.lookahead = lookahead;
  settings.search = search;
  const Algorithm algorithm =
      sim::algorithm_for(sim::Policy::kFilter, l.model->params().carriers().size());
  // Every 10th step of the mission's first 200 in each iteration, so every run judges the same
  // beliefs (the team bunched at the start costs more than the team spread out).
  std::size_t decisions = 0;
  for (auto _ : state) {
    decisions = 0;
    for (std::size_t t = 0; t < l.beliefs.size(); t += 10, ++decisions)
      benchmark::DoNotOptimize(sim::decide_grid_step(*l.model, settings, algorithm, l.beliefs[t],
                                                     nullptr, l.proposed[t]));
  }
  state.counters["decisions"] = static_cast<double>(decisions);
}

void bm_update(benchmark::State& state, const std::string& name) {
  const Lived& l = lived(name, 200);
  std::size_t t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(l.model->update(l.beliefs[t], l.taken[t], l.z[t]));
    t = (t + 1) % l.beliefs.size();
  }
  state.counters["cell_robots"] =
      static_cast<double>(l.model->map().num_cells() * l.model->num_robots());
}

// The in-process step of a mission: b^{t+1} from the step's observation, the planner's proposal
// at it, and the arbiter's decision (Algorithm 3, `predicted`).
void bm_step(benchmark::State& state, const std::string& name) {
  const Lived& l = lived(name, 200);
  const grid::NominalPlanner planner(*l.model, l.scenario.mission.planner);
  const sim::GridDecisionSettings settings = sim::decision_settings(l.scenario.mission);
  const Algorithm algorithm =
      sim::algorithm_for(sim::Policy::kFilter, l.model->params().carriers().size());
  std::size_t t = 0;
  for (auto _ : state) {
    const std::optional<grid::GridBelief> b = l.model->update(l.beliefs[t], l.taken[t], l.z[t]);
    const std::size_t proposed = planner.propose(*b);
    benchmark::DoNotOptimize(
        sim::decide_grid_step(*l.model, settings, algorithm, *b, nullptr, proposed));
    t = (t + 1) % l.beliefs.size();
  }
}

class TeamReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      ns_[r.benchmark_name()] = r.GetAdjustedRealTime();
      if (auto it = r.counters.find("cell_robots"); it != r.counters.end())
        cell_robots_[r.benchmark_name()] = it->second;
      if (auto it = r.counters.find("decisions"); it != r.counters.end())
        ns_[r.benchmark_name()] /= it->second;  // per decision
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto ms = [&](const std::string& k) { return ns_[k] / 1e6; };
    std::cout << std::fixed << std::setprecision(3) << "\none decision, ms (target: team-10 ≤ 1 "
              << "predicted, ≤ 10 worst_case):\n";
    for (const char* team : {"subt-team-6", "subt-team-10"})
      for (const char* l : {"predicted", "worst_case"}) {
        const std::string k = std::string("decision/") + team + "/" + l;
        std::cout << "  " << std::setw(34) << std::left << k << ms(k + "/factored") << '\n';
      }
    for (const char* team : {"subt-12x12", "subt-team-6"})
      for (const char* l : {"predicted", "worst_case"}) {
        const std::string k = std::string("decision/") + team + "/" + l;
        const double f = ns_[k + "/factored"], e = ns_[k + "/enumerate"];
        if (f > 0 && e > 0)
          std::cout << "  " << team << " " << l << ": " << ms(k + "/factored")
                    << " ms factored, enumeration / factored = " << std::setprecision(2) << e / f
                    << std::setprecision(3) << '\n';
      }
    std::cout << "\nbelief update, ns per cell·robot (linear: equal across teams):\n";
    for (const auto& [k, n] : cell_robots_)
      std::cout << "  " << std::setw(34) << std::left << k << ns_[k] / n << '\n';
    std::cout << "\nwhole in-process step of subt-12x12, µs (target ≤ 20): "
              << ns_["step/subt-12x12"] / 1e3 << '\n';
  }

 private:
  std::map<std::string, double> ns_;
  std::map<std::string, double> cell_robots_;
};

}  // namespace

int main(int argc, char** argv) {
  for (const char* team : {"subt-12x12", "subt-team-6", "subt-team-10"})
    for (const Lookahead l : {Lookahead::kPredicted, Lookahead::kWorstCase}) {
      const std::string k = std::string("decision/") + team + "/" + to_string(l);
      benchmark::RegisterBenchmark((k + "/factored").c_str(), bm_decision, team, l,
                                   Search::kFactored);
      if (std::string(team) != "subt-team-10")
        benchmark::RegisterBenchmark((k + "/enumerate").c_str(), bm_decision, team, l,
                                     Search::kEnumerate);
    }
  for (const char* s : {"subt-12x12", "subt-team-6", "subt-team-10"})
    benchmark::RegisterBenchmark((std::string("update/") + s).c_str(), bm_update, s);
  benchmark::RegisterBenchmark("step/subt-12x12", bm_step, "subt-12x12");
  benchmark::Initialize(&argc, argv);
  TeamReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
