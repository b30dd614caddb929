// Hot standby and state transfer with real processes: `beliefguard run --replicas 2` with belief-0
// (the owner) killed by SIGKILL mid-mission, over Fast DDS, Cyclone DDS and mixed vendors; a
// restarted and a late replica catch up. A test participant watches the belief and status topics
// like the arbiter does, which gives the failover time (owner killed → first belief from the
// standby).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/transport/transport.hpp"
#include "cli_runner.hpp"
#include "mission_codec.hpp"
#include "mission_fixture.hpp"
#include "status.hpp"

namespace beliefguard {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

const std::string kScenario =
    std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/scenarios/subt-12x12.yaml";
const std::string kQosDir = std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/qos";

// subt-12x12 with a 1500-step limit: seed 4 then runs the whole 1500 steps (several seconds at full
// speed), time enough for a late process's discovery; the shipped 200 steps take about one second.
std::string long_scenario() {
  std::string text = testing::slurp(kScenario);
  const std::string from = "step_limit: 200";
  const std::size_t at = text.find(from);
  if (at == std::string::npos)
    throw std::runtime_error(kScenario + ": no \"" + from + "\" to lengthen");
  text.replace(at, from.size(), "step_limit: 1500");
  return testing::write_scratch("subt-12x12-long.yaml", text).string();
}

// b^0 … b^steps of the fault-free mission (run_mission's actions through the world's streams, as
// `beliefguard run` replays its log), as the digests every replica must publish.
std::vector<std::string> reference_digests(const grid::GridModel& model,
                                           std::uint64_t seed,
                                           const sim::MissionResult& ref) {
  sim::GridTruth truth(model, seed);
  std::optional<grid::GridBelief> b = model.update(model.initial_belief(), 0, truth.sense());
  std::vector<std::string> out;
  out.push_back(transport::hex_digest(transport::belief_digest(testing::values_of(*b))));
  for (const sim::StepRecord& rec : ref.steps_taken) {
    truth.move(rec.taken);
    b = model.update(*b, rec.taken, truth.sense());
    if (!b) break;
    out.push_back(transport::hex_digest(transport::belief_digest(testing::values_of(*b))));
  }
  return out;
}

/// A participant reading what the arbiter reads: beliefs (exclusive ownership, same profile) and
/// status.
class Watcher {
 public:
  struct Belief {
    Clock::time_point at;
    std::uint32_t replica, step;
    std::string digest;
  };
  /// `pids` is the launcher's pids.txt: when `victim` leaves it, the kill fault has fired.
  Watcher(const std::string& vendor,
          std::uint32_t domain,
          std::filesystem::path pids,
          std::string victim)
      : pids_(std::move(pids)), victim_(std::move(victim)) {
    transport::TransportOptions o;
    o.domain = domain;
    o.participant_name = "test-watcher";
    o.qos_file = kQosDir + "/" + vendor + ".xml";
    o.loopback = true;
    t_ = transport::make_transport(vendor, o);
    t_->subscribe(transport::Topic::kBelief);
    t_->subscribe(transport::Topic::kStatus);
    thread_ = std::thread([this] {
      while (!stop_) {
        t_->wait(20ms);
        const auto now = Clock::now();
        const std::lock_guard<std::mutex> lock(mutex_);
        for (const auto& m : t_->take<transport::BeliefMsg>())
          beliefs_.push_back({now, m.replica, m.step, transport::hex_digest(m.digest)});
        for (const auto& s : t_->take<transport::StatusMsg>())
          if (auto line = transport::read_status(s)) status_.push_back(std::move(*line));
        if (!killed_at_) {
          // The launcher rewrites pids.txt right after the SIGKILL (and its waitpid).
          const std::string listed = testing::slurp(pids_);
          if (listed.find(victim_ + " ") != std::string::npos)
            seen_victim_ = true;
          else if (seen_victim_ && listed.find("group ") != std::string::npos)
            killed_at_ = now;
        }
      }
    });
  }
  ~Watcher() {
    stop_ = true;
    thread_.join();
  }
  std::vector<Belief> beliefs() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return beliefs_;
  }
  std::vector<transport::StatusLine> status() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }
  std::optional<Clock::time_point> killed_at() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return killed_at_;
  }
  /// replica → (step → digest) from the status topic's `event=belief`.
  std::map<std::uint32_t, std::map<std::uint32_t, std::string>> digests() {
    std::map<std::uint32_t, std::map<std::uint32_t, std::string>> out;
    for (const auto& line : status())
      if (const auto* d = std::get_if<transport::BeliefDigest>(&line.event))
        out[d->replica][d->step] = transport::hex_digest(d->digest);
    return out;
  }

 private:
  std::unique_ptr<transport::Transport> t_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<Belief> beliefs_;
  std::vector<transport::StatusLine> status_;
  std::filesystem::path pids_;
  std::string victim_;
  bool seen_victim_ = false;
  std::optional<Clock::time_point> killed_at_;
};

struct FaultRun {
  testing::CliRun cli;
  nlohmann::json last;
  std::vector<nlohmann::json> decisions;
  std::vector<Watcher::Belief> beliefs;
  std::map<std::uint32_t, std::map<std::uint32_t, std::string>> digests;
  std::vector<transport::StatusLine> status;
  std::optional<Clock::time_point> killed_at;
  std::filesystem::path out;
};

/// Every replica's announcement that it caught up, in arrival order.
std::vector<transport::ReplicaCaughtUp> caught_up(const FaultRun& r) {
  std::vector<transport::ReplicaCaughtUp> out;
  for (const auto& line : r.status)
    if (const auto* c = std::get_if<transport::ReplicaCaughtUp>(&line.event)) out.push_back(*c);
  return out;
}

FaultRun run_with_faults(const std::string& scenario,
                         const std::string& vendor,
                         std::uint32_t domain,
                         std::uint64_t seed,
                         std::uint32_t replicas,
                         const std::string& faults) {
  FaultRun r;
  r.out = testing::scratch_dir() / ("replication-" + vendor + "-" + std::to_string(domain));
  std::filesystem::remove_all(r.out);
  const std::string services_vendor = vendor == "mixed" ? "cyclonedds" : vendor;
  {
    Watcher watcher(services_vendor, domain, r.out / "pids.txt", "belief-0");
    r.cli = testing::run_cli(
        "run --scenario " + scenario + " --seed " + std::to_string(seed) + " --dds " + vendor +
        " --domain " + std::to_string(domain) + " --replicas " + std::to_string(replicas) + " " +
        faults +
        // Failover takes about a second; the step deadline keeps a margin for loaded machines.
        " --step-timeout-ms 10000 --timeout 120 --json --out " + r.out.string());
    std::this_thread::sleep_for(200ms);
    r.beliefs = watcher.beliefs();
    r.digests = watcher.digests();
    r.status = watcher.status();
    r.killed_at = watcher.killed_at();
  }
  const auto lines = r.cli.lines();
  if (!lines.empty()) r.last = lines.back();
  std::ifstream in(r.out / "decisions.jsonl");
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("command")) r.decisions.push_back(j);
  }
  return r;
}

struct Reference {
  sim::MissionResult mission;
  std::vector<std::string> digests;  // b^0 … b^steps
};

Reference reference(const std::string& scenario, std::uint64_t seed) {
  const GridScenario sc = load_scenario(scenario);
  const grid::GridModel model(sc.params);
  Reference ref;
  ref.mission = sim::run_mission(model, sc.mission, sim::Policy::kFilter, seed);
  ref.digests = reference_digests(model, seed, ref.mission);
  return ref;
}

// The mission is the fault-free one: outcome, steps, every command once, no fallback, and every
// belief the arbiter used is bit for bit the fault-free belief.
void expect_mission_unchanged(const FaultRun& r, const Reference& ref) {
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.err;
  EXPECT_EQ(r.last["outcome"], sim::to_string(ref.mission.outcome));
  EXPECT_EQ(r.last["steps"], ref.mission.steps);
  EXPECT_EQ(r.last["interventions"], ref.mission.interventions);
  ASSERT_EQ(r.decisions.size(), ref.mission.steps_taken.size());
  ASSERT_EQ(ref.digests.size(), ref.mission.steps + 1);
  for (std::size_t t = 0; t < r.decisions.size(); ++t) {
    EXPECT_EQ(r.decisions[t]["step"], t);
    EXPECT_EQ(r.decisions[t]["command"], ref.mission.steps_taken[t].taken) << "step " << t;
    EXPECT_EQ(r.decisions[t]["proposed"], ref.mission.steps_taken[t].proposed) << "step " << t;
    EXPECT_EQ(r.decisions[t]["fallback"], false)
        << "step " << t << ": " << r.decisions[t]["reason"];
    EXPECT_EQ(r.decisions[t]["belief_digest"], ref.digests[t]) << "step " << t;
  }
}

// Every digest `replica` announced is the fault-free one; returns how many it announced.
std::size_t expect_digests_are_reference(const FaultRun& r,
                                         std::uint32_t replica,
                                         const Reference& ref) {
  const auto it = r.digests.find(replica);
  if (it == r.digests.end()) return 0;
  for (const auto& [step, d] : it->second) {
    EXPECT_LT(step, ref.digests.size());
    if (step < ref.digests.size()) {
      EXPECT_EQ(d, ref.digests[step]) << "replica " << replica << " step " << step;
    }
  }
  return it->second.size();
}

// Owner killed → first belief of the standby at a reader with the arbiter's QoS (the watcher). The
// kill time is when the launcher rewrote pids.txt without the owner (polled every ≤ 20 ms).
std::optional<double> failover_ms(const FaultRun& r) {
  if (!r.killed_at) return std::nullopt;
  for (const Watcher::Belief& b : r.beliefs)
    if (b.replica == 1 && b.at > *r.killed_at)
      return std::chrono::duration<double, std::milli>(b.at - *r.killed_at).count();
  return std::nullopt;
}

void kill_owner(const std::string& vendor, std::uint32_t domain) {
  const std::uint64_t seed = 2;  // an 82-step mission: the kill lands mid-mission
  const Reference ref = reference(kScenario, seed);
  ASSERT_GT(ref.mission.steps, 8u);
  const FaultRun r =
      run_with_faults(kScenario, vendor, domain, seed, 2, "--fault kill:belief-0@step=4");
  SCOPED_TRACE(r.cli.err);
  expect_mission_unchanged(r, ref);
  // Before the kill the arbiter used the owner's beliefs, after it the standby's.
  ASSERT_FALSE(r.decisions.empty());
  EXPECT_TRUE(std::any_of(r.decisions.begin(), r.decisions.end(),
                          [](const auto& d) { return d["belief_replica"] == 0; }));
  EXPECT_EQ(r.decisions.back()["belief_replica"], 1);
  // The standby published every step, bit for bit the fault-free beliefs (b^0 … b^steps).
  EXPECT_EQ(expect_digests_are_reference(r, 1, ref), ref.mission.steps + 1);
  EXPECT_LT(expect_digests_are_reference(r, 0, ref), ref.mission.steps + 1)
      << "the owner was killed";
  for (const auto& p : r.last["processes"])
    if (p["name"] != "belief-0") {
      EXPECT_EQ(p["exit"], 0) << p["name"];
    }
  const auto f = failover_ms(r);
  ASSERT_TRUE(f) << "no kill seen, or no belief of the standby after it";
  std::cout << "[ failover ] " << vendor
            << ": owner killed → standby's first belief at the watcher: " << *f << " ms\n";
  EXPECT_LT(*f, 5000.0) << "the default step deadline";
}

TEST(ReplicationProcesses, KillTheOwnerFastDds) { kill_owner("fastdds", 131); }
TEST(ReplicationProcesses, KillTheOwnerCycloneDds) { kill_owner("cyclonedds", 132); }
TEST(ReplicationProcesses, KillTheOwnerMixed) { kill_owner("mixed", 133); }

// belief-0 killed and restarted (and, with `late`, belief-2 started late): they catch up from a
// snapshot and then publish the fault-free digests, and the mission is unchanged.
void restart_and_late_start(const std::string& vendor, std::uint32_t domain, bool late) {
  const std::uint64_t seed = 4;
  // The long mission: time for a restarted or late process to discover and catch up.
  const std::string scenario = long_scenario();
  const Reference ref = reference(scenario, seed);
  ASSERT_EQ(ref.mission.steps, 1500u);
  const FaultRun r = run_with_faults(
      scenario, vendor, domain, seed, late ? 3 : 2,
      std::string("--fault kill:belief-0@step=3 --fault restart:belief-0@after=300") +
          (late ? " --fault start:belief-2@step=400" : ""));
  SCOPED_TRACE(r.cli.err);
  expect_mission_unchanged(r, ref);
  std::map<std::uint32_t, transport::ReplicaCaughtUp> caught;
  for (const transport::ReplicaCaughtUp& c : caught_up(r)) caught[c.replica] = c;
  std::vector<std::uint32_t> joined{0};
  if (late) joined.push_back(2);
  for (std::uint32_t k : joined) {
    ASSERT_TRUE(caught.count(k)) << "replica " << k << " did not say it caught up";
    const std::uint32_t first = caught[k].step;
    EXPECT_EQ(transport::hex_digest(caught[k].digest), ref.digests.at(first)) << "replica " << k;
    EXPECT_NE(caught[k].from, k);
    // Every digest it announced (both incarnations of belief-0) is the fault-free one.
    const std::size_t announced = expect_digests_are_reference(r, k, ref);
    if (k == 2) {
      EXPECT_GE(announced, ref.mission.steps + 1 - first);
    }
  }
  // The standby publishes every step unless a late joiner's history delayed one of its inputs past
  // its window: then it caught up again (and said so) rather than stay stuck.
  if (expect_digests_are_reference(r, 1, ref) < ref.mission.steps + 1) {
    EXPECT_TRUE(caught.count(1)) << "replica 1 skipped steps without catching up";
  }
  for (const auto& p : r.last["processes"]) EXPECT_EQ(p["exit"], 0) << p["name"];
}

// Fast DDS failed this 1 run in 4–5 until deploy/qos/fastdds.xml had 4 MiB socket receive buffers
// (a restarted process's transient-local history burst overflowed the 208 KiB default) and a 100 ms
// heartbeat on every writer (a lost sample waited for the 3 s default): a command came seconds late
// and the unpaced mission (2–5 ms a step) ended first. Under heavy load any process test here can
// fail on the arbiter's agent lease instead (services/belief/README.md, limits).
TEST(ReplicationProcesses, RestartCatchesUpFastDds) {
  restart_and_late_start("fastdds", 134, false);
}
TEST(ReplicationProcesses, RestartAndLateStartCatchUpCycloneDds) {
  restart_and_late_start("cyclonedds", 135, true);
}

// A replica started while the mission runs at full speed (no failover stall): it learns from the
// observations it gets that it missed earlier ones, adopts the newest snapshot and agrees from then
// on.
void late_start(const std::string& vendor, std::uint32_t domain) {
  const std::uint64_t seed = 4;
  const std::string scenario = long_scenario();
  const Reference ref = reference(scenario, seed);
  ASSERT_EQ(ref.mission.steps, 1500u);
  const FaultRun r =
      run_with_faults(scenario, vendor, domain, seed, 3, "--fault start:belief-2@step=50");
  SCOPED_TRACE(r.cli.err);
  expect_mission_unchanged(r, ref);
  std::optional<transport::ReplicaCaughtUp> caught;
  for (const transport::ReplicaCaughtUp& c : caught_up(r))
    if (c.replica == 2) caught = c;
  ASSERT_TRUE(caught) << "belief-2 did not say it caught up";
  const std::uint32_t first = caught->step;
  EXPECT_GT(first, 50u);
  EXPECT_GE(expect_digests_are_reference(r, 2, ref), ref.mission.steps + 1 - first);
  // Replicas 0 and 1 publish every step unless the late joiner's histories delayed one of their
  // inputs past their window: then they caught up again (and said so) rather than stay stuck.
  for (std::uint32_t k : {0u, 1u}) {
    if (expect_digests_are_reference(r, k, ref) < ref.mission.steps + 1) {
      const auto all = caught_up(r);
      const bool recaught =
          std::any_of(all.begin(), all.end(), [&](const auto& c) { return c.replica == k; });
      EXPECT_TRUE(recaught) << "replica " << k << " skipped steps without catching up";
    }
  }
  for (const auto& p : r.last["processes"]) EXPECT_EQ(p["exit"], 0) << p["name"];
  std::cout << "[ catch-up ] " << vendor << ": belief-2 caught up from replica " << caught->from
            << "'s b^" << caught->snapshot << ", first own b^" << first << "\n";
}

// Fast DDS: as for RestartCatchesUpFastDds (failed about 1 run in 3 before).
TEST(ReplicationProcesses, LateStartWhileTheMissionRunsFastDds) { late_start("fastdds", 137); }
TEST(ReplicationProcesses, LateStartWhileTheMissionRunsCycloneDds) {
  late_start("cyclonedds", 136);
}

}  // namespace
}  // namespace beliefguard
