// A flat model's step in the services against the same step in process (fireFighting_2_4_3, 2025
// states, its spec in tests/data/spec): a belief replica's whole step over the in-memory transport
// (take the inputs, update, digest, publish) against `filter`'s update, and the arbiter's decision
// (the belief from its message, Algorithm 3) against `shield`'s, measured side by side in one run.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "belief_service.hpp"
#include "beliefguard/belief/belief_filter.hpp"
#include "beliefguard/config/mission_loader.hpp"
#include "beliefguard/sim/flat_mission_model.hpp"
#include "beliefguard/transport/memory_transport.hpp"
#include "beliefguard/transport/transport.hpp"
#include "mission_codec.hpp"

namespace {

using namespace beliefguard;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kSteps = 64;

struct Trace {
  std::unique_ptr<sim::MissionModel> mission;
  const sim::FlatMissionModel* flat = nullptr;
  std::vector<Belief> beliefs;                  // b^t
  std::vector<std::size_t> actions;             // a^t (the shield's)
  std::vector<sim::JointObservation> observed;  // z^{t+1}
};

const Trace* trace() {
  static std::unique_ptr<Trace> loaded = [] {
    const char* env = std::getenv("BELIEFGUARD_SHARED_DATA");
    const fs::path model =
        fs::path(env ? env : BELIEFGUARD_SHARED_DATA_DIR) / "dpomdp/madp/fireFighting_2_4_3.dpomdp";
    if (!fs::exists(model)) return std::unique_ptr<Trace>();
    auto out = std::make_unique<Trace>();
    out->mission = load_mission(MissionFiles{"",
                                             model.string(),
                                             BELIEFGUARD_SOURCE_DIR
                                             "/tests/data/spec/fireFighting_2_4_3-safety.yaml",
                                             kSteps,
                                             {},
                                             {},
                                             {}});
    out->flat = dynamic_cast<const sim::FlatMissionModel*>(out->mission.get());
    std::unique_ptr<sim::MissionTruth> truth = out->mission->truth(1);
    Belief b = out->flat->mpomdp().start;
    for (std::size_t t = 0; t < kSteps; ++t) {
      const std::size_t nominal = sim::myopic_action(out->flat->mpomdp(), b);
      const DecisionReport r =
          sim::decide_flat_step(out->flat->mpomdp(), out->flat->settings(), b, nullptr, nominal);
      truth->execute(r.action);
      out->beliefs.push_back(b);
      out->actions.push_back(r.action);
      out->observed.push_back(*truth->observation());
      b = update(out->flat->mpomdp(), b, r.action,
                 out->flat->joint_observation(out->observed.back()));
    }
    return out;
  }();
  return loaded.get();
}

void bm_filter_update(benchmark::State& state) {
  const Trace* t = trace();
  if (!t) return state.SkipWithError("../shared/data not found");
  std::size_t i = 0;
  for (auto _ : state) {
    Belief next = update(t->flat->mpomdp(), t->beliefs[i], t->actions[i],
                         t->flat->joint_observation(t->observed[i]));
    benchmark::DoNotOptimize(next.data());
    i = (i + 1) % kSteps;
  }
}

// One replica over the in-memory transport: the inputs of step t arrive, poll() forms b^t, digests
// it and publishes the belief and its status line; the feed drains them as a reader would.
void bm_replica_step(benchmark::State& state) {
  const Trace* t = trace();
  if (!t) return state.SkipWithError("../shared/data not found");
  std::shared_ptr<transport::MemoryBus> bus;
  std::unique_ptr<transport::MemoryTransport> feed, endpoint;
  std::unique_ptr<services::BeliefService> replica;
  std::uint32_t step = 0;
  auto fresh = [&] {
    bus = transport::MemoryBus::create();
    feed = bus->endpoint("feed");
    feed->subscribe(transport::Topic::kBelief);
    feed->subscribe(transport::Topic::kStatus);
    endpoint = bus->endpoint("belief-0");
    replica = std::make_unique<services::BeliefService>(*t->mission, services::BeliefOptions{},
                                                        *endpoint);
    replica->poll(Clock::now());  // b^0: the prior
    (void)feed->take<transport::BeliefMsg>();
    (void)feed->take<transport::StatusMsg>();
    step = 1;
  };
  fresh();
  for (auto _ : state) {
    if (step > kSteps) {
      state.PauseTiming();
      fresh();
      state.ResumeTiming();
    }
    transport::CommandMsg c;
    c.step = step - 1;
    c.mission = t->mission->identity();
    c.joint_action = static_cast<std::uint32_t>(t->actions[step - 1]);
    c.local_actions = services::local_actions(*t->mission, c.joint_action);
    feed->publish(c);
    for (std::uint32_t i = 0; i < t->mission->num_agents(); ++i)
      feed->publish(services::to_observation(
          services::to_sensing(*t->mission, step, i, t->observed[step - 1][i])));
    replica->poll(Clock::now());
    const auto beliefs = feed->take<transport::BeliefMsg>();
    if (beliefs.size() != 1 || beliefs[0].step != step)
      return state.SkipWithError("the replica did not form the step");
    (void)feed->take<transport::StatusMsg>();
    ++step;
  }
}

void bm_shield_decision(benchmark::State& state) {
  const Trace* t = trace();
  if (!t) return state.SkipWithError("../shared/data not found");
  std::size_t i = 0;
  for (auto _ : state) {
    const Belief& b = t->beliefs[i];
    const DecisionReport r =
        sim::decide_flat_step(t->flat->mpomdp(), t->flat->settings(), b, nullptr,
                              sim::myopic_action(t->flat->mpomdp(), b));
    benchmark::DoNotOptimize(r.action);
    i = (i + 1) % kSteps;
  }
}

// What the arbiter does with a step's belief message: the belief from its values, the decision.
void bm_arbiter_decision(benchmark::State& state) {
  const Trace* t = trace();
  if (!t) return state.SkipWithError("../shared/data not found");
  std::vector<transport::BeliefMsg> msgs;
  for (std::size_t i = 0; i < kSteps; ++i)
    msgs.push_back(services::make_belief_msg(*t->mission,
                                             *sim::FlatMissionModel::wrap(t->beliefs[i]),
                                             static_cast<std::uint32_t>(i), -1, 0));
  std::size_t i = 0;
  for (auto _ : state) {
    const std::unique_ptr<sim::BeliefState> b = services::belief_of(*t->mission, msgs[i]);
    const sim::MissionDecision d = t->mission->decide(*b, nullptr, t->mission->propose(*b));
    benchmark::DoNotOptimize(d.report.action);
    i = (i + 1) % kSteps;
  }
}

// The replica's own work of a step without the transport: eq. (1) on its BeliefState, the message's
// values and digest.
void bm_replica_core(benchmark::State& state) {
  const Trace* t = trace();
  if (!t) return state.SkipWithError("../shared/data not found");
  std::vector<std::unique_ptr<sim::BeliefState>> beliefs;
  for (const Belief& b : t->beliefs) beliefs.push_back(sim::FlatMissionModel::wrap(b));
  std::size_t i = 0;
  for (auto _ : state) {
    const std::unique_ptr<sim::BeliefState> next =
        t->mission->update(*beliefs[i], t->actions[i], t->observed[i]);
    const transport::BeliefMsg m =
        services::make_belief_msg(*t->mission, *next, static_cast<std::uint32_t>(i + 1), 0, 0);
    benchmark::DoNotOptimize(m.digest);
    i = (i + 1) % kSteps;
  }
}

// The parts of a replica's step beyond the update, for the ratio table.
void bm_digest(benchmark::State& state) {
  const Trace* t = trace();
  if (!t) return state.SkipWithError("../shared/data not found");
  const std::vector<double> v(t->beliefs[5].data(), t->beliefs[5].data() + t->beliefs[5].size());
  for (auto _ : state) benchmark::DoNotOptimize(transport::belief_digest(v));
}

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      if (!r.error_occurred) ns_[r.benchmark_name()] = r.GetAdjustedRealTime();
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    auto ratio = [&](const char* a, const char* b) {
      const auto x = ns_.find(a), y = ns_.find(b);
      if (x == ns_.end() || y == ns_.end() || y->second <= 0.0) return;
      std::cout << "  " << a << " / " << b << " = " << x->second / y->second << "\n";
    };
    std::cout << "\nfireFighting_2_4_3 (2025 states), one run:\n";
    ratio("replica_core", "filter_update");
    ratio("replica_step", "filter_update");
    ratio("digest", "filter_update");
    ratio("arbiter_decision", "shield_decision");
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RegisterBenchmark("filter_update", bm_filter_update);
  benchmark::RegisterBenchmark("replica_core", bm_replica_core);
  benchmark::RegisterBenchmark("replica_step", bm_replica_step);
  benchmark::RegisterBenchmark("digest", bm_digest);
  benchmark::RegisterBenchmark("shield_decision", bm_shield_decision);
  benchmark::RegisterBenchmark("arbiter_decision", bm_arbiter_decision);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
