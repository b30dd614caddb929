// One safety decision (GridOracle + Algorithm 3 over all 125 joint actions) and one belief update
// on 12×12, 32×32 and 64×64 grids, with growth ratios and a 125-full-predictions baseline.
#include <benchmark/benchmark.h>

#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <random>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/grid/grid_oracle.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace {

using namespace beliefguard;
using namespace beliefguard::grid;

constexpr int kSizes[] = {12, 32, 64};

// Open n×n grid with two wall segments; uav, flipper, segway near the top-left corner.
GridParams make_params(int n) {
  std::vector<bool> walls(static_cast<std::size_t>(n * n), false);
  for (int x = n / 4; x < n / 2; ++x) walls[static_cast<std::size_t>((n / 3) * n + x)] = true;
  for (int y = n / 2; y < n - 2; ++y) walls[static_cast<std::size_t>(y * n + 2 * n / 3)] = true;
  GridParams p;
  p.map = GridMap(n, n, walls, 0.9);
  const Cell mid = static_cast<Cell>((n / 2) * n + n / 2 - 2);
  p.robots.push_back(
      {"uav", RobotRole::kScout, mid, SampleSensor{2.0, 0.9, 0.05}, HabitabilitySensor{2.0, 0.65}});
  p.robots.push_back({"flipper", RobotRole::kScout, mid + 1, SampleSensor{1.0, 0.6, 0.1},
                      HabitabilitySensor{1.0, 0.95}});
  p.robots.push_back({"segway", RobotRole::kCarrier, mid + 2, std::nullopt, std::nullopt});
  return p;
}

// A belief some steps into a mission, and the step that follows it.
struct Workload {
  std::unique_ptr<GridModel> model;
  GridBelief belief;
  std::size_t action = 0;
  GridObservation observation;
};

Workload& workload(int n) {
  static std::map<int, Workload> cache;
  Workload& w = cache[n];
  if (w.model) return w;
  w.model = std::make_unique<GridModel>(make_params(n));
  const GridModel& m = *w.model;
  const GridWorld world = generate_world(m.params(), 42);
  std::mt19937_64 rng(7);
  std::vector<Cell> pos;
  for (const auto& r : m.params().robots) pos.push_back(r.start);
  w.belief = m.initial_belief();
  for (int t = 0; t < 10; ++t) {
    const std::size_t a = rng() % m.joint_actions().size();
    pos = m.move(pos, a, rng);
    if (auto next = m.update(w.belief, a, m.sense(pos, world, rng))) w.belief = std::move(*next);
  }
  w.action = rng() % m.joint_actions().size();
  pos = m.move(pos, w.action, rng);
  w.observation = m.sense(pos, world, rng);
  return w;
}

void bm_decision(benchmark::State& state, int n, Lookahead lookahead) {
  const Workload& w = workload(n);
  DecisionOptions options;
  options.algorithm = Algorithm::kFilter;
  for (auto _ : state) {
    const GridOracle oracle(*w.model, lookahead, w.belief, nullptr);
    benchmark::DoNotOptimize(decide(oracle, options, std::size_t{0}));
  }
}

void bm_update(benchmark::State& state, int n) {
  const Workload& w = workload(n);
  for (auto _ : state) benchmark::DoNotOptimize(w.model->update(w.belief, w.action, w.observation));
}

// The baseline the oracle avoids: a full prediction of every joint action, then h.
void bm_full_predictions(benchmark::State& state, int n) {
  const Workload& w = workload(n);
  for (auto _ : state)
    for (std::size_t a = 0; a < w.model->joint_actions().size(); ++a)
      benchmark::DoNotOptimize(w.model->h(w.model->predict(w.belief, a), 2));
}

std::string key(const char* what, int n) { return std::string(what) + "/" + std::to_string(n); }

class GrowthReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) ns_[r.benchmark_name()] = r.GetAdjustedRealTime();
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const char* rows[] = {"decision_predicted", "decision_worst_case", "update",
                          "full_predictions"};
    std::cout << "\nns per call, and growth with the grid (cells: 144, 1024, 4096):\n"
              << std::left << std::setw(22) << "" << std::setw(12) << "12x12" << std::setw(12)
              << "32x32" << std::setw(12) << "64x64" << std::setw(12) << "32/12"
              << "64/32\n";
    for (const char* row : rows) {
      const double a = ns_[key(row, 12)], b = ns_[key(row, 32)], c = ns_[key(row, 64)];
      std::cout << std::setw(22) << row << std::setw(12) << a << std::setw(12) << b << std::setw(12)
                << c << std::setw(12) << (a > 0 ? b / a : 0) << (b > 0 ? c / b : 0) << '\n';
    }
    std::cout << "\n125 full predictions / predicted decision:";
    for (const int n : kSizes) {
      const double d = ns_[key("decision_predicted", n)], f = ns_[key("full_predictions", n)];
      if (d > 0 && f > 0) std::cout << "  " << n << "x" << n << ": " << f / d;
    }
    std::cout << '\n';
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  for (const int n : kSizes) {
    workload(n);
    benchmark::RegisterBenchmark(key("decision_predicted", n).c_str(), bm_decision, n,
                                 Lookahead::kPredicted);
    benchmark::RegisterBenchmark(key("decision_worst_case", n).c_str(), bm_decision, n,
                                 Lookahead::kWorstCase);
    benchmark::RegisterBenchmark(key("update", n).c_str(), bm_update, n);
    benchmark::RegisterBenchmark(key("full_predictions", n).c_str(), bm_full_predictions, n);
  }
  benchmark::Initialize(&argc, argv);
  GrowthReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
