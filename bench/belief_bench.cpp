// Belief update and one safety decision on real models (Hallway2, TagAvoid, Mars,
// fireFighting_2_4_3), in ns per call and per non-zero touched, with ratios against one sparse
// matrix–vector product (Tᵀ_a b, Eigen), a bare sparse update (the floor) and a dense update
// measured in the same run.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "beliefguard/barrier/barrier.hpp"
#include "beliefguard/belief/belief_filter.hpp"
#include "beliefguard/io/model_loader.hpp"
#include "beliefguard/synthesis/flat_oracle.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace {

using namespace beliefguard;
namespace fs = std::filesystem;

struct Workload {
  std::string name;
  Mpomdp model;
  // A sampled closed-loop trace: beliefs b_t and the (a_t, z_t) that followed them.
  std::vector<Belief> beliefs;
  std::vector<std::pair<std::size_t, std::size_t>> steps;
  // non-zeros of T rows under the belief's support + O column, per update
  double mean_touched = 0.0;
};

fs::path shared_data() {
  if (const char* env = std::getenv("BELIEFGUARD_SHARED_DATA")) return env;
  return BELIEFGUARD_SHARED_DATA_DIR;
}

Workload make_workload(const std::string& name, const fs::path& file) {
  Workload w{name, load_model(file.string()).model, {}, {}, 0.0};
  const Mpomdp& m = w.model;
  std::mt19937_64 rng(42);
  auto draw = [&rng](const Eigen::VectorXd& p) {
    std::discrete_distribution<std::size_t> d(p.data(), p.data() + p.size());
    return d(rng);
  };
  Belief b = m.start;
  double touched = 0.0;
  for (int t = 0; t < 64; ++t) {
    const std::size_t a = rng() % m.num_joint_actions();
    const Belief pred = predict(m, b, a);
    const std::size_t z = draw(observation_likelihoods(m, pred, a));
    for (Eigen::Index q = 0; q < b.size(); ++q)
      if (b[q] != 0.0) touched += static_cast<double>(m.transitions[a].row(q).nonZeros());
    touched += static_cast<double>(m.observations[a].col(static_cast<Eigen::Index>(z)).nonZeros());
    w.beliefs.push_back(b);
    w.steps.emplace_back(a, z);
    b = update(m, b, a, z);
  }
  w.mean_touched = touched / 64.0;
  return w;
}

std::vector<Workload>& workloads() {
  static std::vector<Workload> all;
  return all;
}

// The project's update (what update() and try_update() run), into a reused vector.
void bm_update(benchmark::State& state, const Workload* w) {
  Belief out;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto [a, z] = w->steps[i];
    benchmark::DoNotOptimize(update_into(w->model, w->beliefs[i], a, z, out));
    benchmark::DoNotOptimize(out.data());
    i = (i + 1) % w->steps.size();
  }
  state.counters["nnz_touched"] = w->mean_touched;
  state.counters["per_nnz"] =
      benchmark::Counter(w->mean_touched * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The same in two calls, keeping the predicted belief (the decision oracle's lookaheads).
void bm_predict_correct(benchmark::State& state, const Workload* w) {
  Belief pred, out;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto [a, z] = w->steps[i];
    predict_into(w->model, w->beliefs[i], a, pred);
    benchmark::DoNotOptimize(correct_into(w->model, pred, a, z, out));
    benchmark::DoNotOptimize(out.data());
    i = (i + 1) % w->steps.size();
  }
}

// Baseline 1: one sparse matrix–vector product Tᵀ_a b with Eigen, the floor of any exact update.
void bm_spmv(benchmark::State& state, const Workload* w) {
  Eigen::VectorXd out;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto [a, z] = w->steps[i];
    out.noalias() = w->model.transitions[a].transpose() * w->beliefs[i];
    benchmark::DoNotOptimize(out.data());
    i = (i + 1) % w->steps.size();
  }
}

// Baseline 3: the bare sparse floor. Like the project's update it skips states without mass: the
// CSR rows of T_a of the states with b(q) > 0 scattered into Tᵀ_a b, times O's column for z,
// normalised. Plain loops over Eigen's raw CSR/CSC arrays: a reference, not the product.
void bm_sparse_floor(benchmark::State& state, const Workload* w) {
  Eigen::VectorXd pred, out;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto [a, z] = w->steps[i];
    const TransitionMatrix& t = w->model.transitions[a];
    const ObservationMatrix& o = w->model.observations[a];
    const double* b = w->beliefs[i].data();
    const auto n = w->beliefs[i].size();
    const auto* t_begin = t.outerIndexPtr();
    const auto* t_col = t.innerIndexPtr();
    const double* t_val = t.valuePtr();
    pred.setZero(n);
    double* p = pred.data();
    for (Eigen::Index q = 0; q < n; ++q) {
      if (!(b[q] > 0.0)) continue;
      for (auto k = t_begin[q]; k < t_begin[q + 1]; ++k) p[t_col[k]] += b[q] * t_val[k];
    }
    out.setZero(n);
    double* r = out.data();
    const auto* o_row = o.innerIndexPtr();
    const double* o_val = o.valuePtr();
    double sum = 0.0;
    for (auto k = o.outerIndexPtr()[z]; k < o.outerIndexPtr()[z + 1]; ++k) {
      r[o_row[k]] = o_val[k] * p[o_row[k]];
      sum += r[o_row[k]];
    }
    out /= sum;
    benchmark::DoNotOptimize(out.data());
    i = (i + 1) % w->steps.size();
  }
}

// Baseline 2: the same update with dense T and O (what a naive implementation does).
void bm_dense_update(benchmark::State& state, const Workload* w) {
  const std::size_t na = w->model.num_joint_actions();
  std::vector<Eigen::MatrixXd> t(na), o(na);
  for (std::size_t a = 0; a < na; ++a) {
    t[a] = Eigen::MatrixXd(w->model.transitions[a]);
    o[a] = Eigen::MatrixXd(w->model.observations[a]);
  }
  Eigen::VectorXd out;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto [a, z] = w->steps[i];
    out.noalias() = t[a].transpose() * w->beliefs[i];
    out.array() *= o[a].col(static_cast<Eigen::Index>(z)).array();
    out /= out.sum();
    benchmark::DoNotOptimize(out.data());
    i = (i + 1) % w->steps.size();
  }
}

// One Algorithm 1 decision: predicted lookahead for every joint action, a two-atom barrier.
void bm_decision(benchmark::State& state, const Workload* w, Lookahead lookahead) {
  const std::size_t n = w->model.num_states();
  std::vector<std::size_t> first_half, last_quarter;
  for (std::size_t q = 0; q < n; ++q) (q < n / 2 ? first_half : last_quarter).push_back(q);
  last_quarter.erase(last_quarter.begin(),
                     last_quarter.begin() + static_cast<std::ptrdiff_t>(last_quarter.size() / 2));
  const Barrier barrier =
      Barrier::any({Barrier::at_least(first_half, 0.2), Barrier::at_most(last_quarter, 0.9)});
  const std::vector<NamedBarrier> constraints{{"", barrier}};
  DecisionOptions options;
  options.algorithm = Algorithm::kGreedy;
  options.alpha0 = 0.3;
  std::size_t i = 0;
  for (auto _ : state) {
    const FlatOracle oracle(w->model, constraints, lookahead, w->beliefs[i], nullptr);
    benchmark::DoNotOptimize(decide(oracle, options, std::nullopt));
    i = (i + 1) % w->beliefs.size();
  }
  state.counters["joint_actions"] = static_cast<double>(w->model.num_joint_actions());
}

// Loading (read + parse + build, including the R(q,a) reduction) of the model file itself.
void bm_load(benchmark::State& state, std::string path) {
  for (auto _ : state) benchmark::DoNotOptimize(load_model(path));
}

/// Console output plus a closing table of ratios to the baselines of the same run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    // With --benchmark_repetitions the median of the repetitions stands for the benchmark.
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration || r.aggregate_name == "median")
        ns_[r.run_name.str()] = r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    // A benchmark filtered out of this run prints as "-".
    auto cell = [](double num, double den, int precision) {
      if (num == 0.0 || den == 0.0) return std::string("-");
      std::ostringstream out;
      out << std::fixed << std::setprecision(precision) << num / den;
      return out.str();
    };
    std::cout << "\nratios in this run (time / baseline):\n"
              << std::left << std::setw(20) << "model";
    for (const char* h : {"update ns", "update/floor", "2-call/floor", "update/SpMV",
                          "dense/update", "decision ns", "decision/update"})
      std::cout << std::setw(16) << h;
    std::cout << '\n';
    for (const Workload& w : workloads()) {
      const double up = ns_["update/" + w.name], pc = ns_["predict_correct/" + w.name],
                   fl = ns_["sparse_floor/" + w.name], sp = ns_["spmv/" + w.name],
                   de = ns_["dense_update/" + w.name], dc = ns_["decision_predicted/" + w.name];
      std::cout << std::setw(20) << w.name;
      for (const std::string& c :
           {cell(up, 1.0, 0), cell(up, fl, 2), cell(pc, fl, 2), cell(up, sp, 2), cell(de, up, 1),
            cell(dc, 1.0, 0), cell(dc, up, 1)})
        std::cout << std::setw(16) << c;
      std::cout << '\n';
    }
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = shared_data();
  const std::vector<std::pair<std::string, fs::path>> models{
      {"Hallway2", data / "pomdp/sarsop/Hallway2.pomdp"},
      {"TagAvoid", data / "pomdp/sarsop/TagAvoid.pomdp"},
      {"Mars", data / "dpomdp/madp/Mars.dpomdp"},
      {"fireFighting_2_4_3", data / "dpomdp/madp/fireFighting_2_4_3.dpomdp"},
  };
  for (const auto& [name, path] : models) {
    if (!fs::exists(path)) {
      std::cerr << "belief_bench: " << path << " not found, skipping " << name
                << " (set BELIEFGUARD_SHARED_DATA)\n";
      continue;
    }
    workloads().push_back(make_workload(name, path));
  }
  for (const auto& [name, path] : models)
    if (fs::exists(path))
      benchmark::RegisterBenchmark(("load/" + name).c_str(), bm_load, path.string())
          ->Unit(benchmark::kMillisecond);
  for (const Workload& w : workloads()) {
    benchmark::RegisterBenchmark(("update/" + w.name).c_str(), bm_update, &w);
    benchmark::RegisterBenchmark(("predict_correct/" + w.name).c_str(), bm_predict_correct, &w);
    benchmark::RegisterBenchmark(("spmv/" + w.name).c_str(), bm_spmv, &w);
    benchmark::RegisterBenchmark(("sparse_floor/" + w.name).c_str(), bm_sparse_floor, &w);
    benchmark::RegisterBenchmark(("dense_update/" + w.name).c_str(), bm_dense_update, &w);
    benchmark::RegisterBenchmark(("decision_predicted/" + w.name).c_str(), bm_decision, &w,
                                 Lookahead::kPredicted);
    benchmark::RegisterBenchmark(("decision_worst_case/" + w.name).c_str(), bm_decision, &w,
                                 Lookahead::kWorstCase);
  }
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
