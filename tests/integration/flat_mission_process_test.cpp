// Your model over DDS: `beliefguard run --model M --spec S --steps N` lives the mission of
// `beliefguard shield M --spec S --closed-loop N` — per step the decision log's proposed, command,
// filtered, feasible and h_min equal the shield's nominal, action, filtered, feasible and h, bit
// for bit — over Fast DDS, Cyclone DDS and mixed vendors, for MADP and Cassandra models, Algorithms
// 1-3, every lookahead, and with the owner replica killed mid-mission. Each test its own domain id.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "beliefguard/config/mission_loader.hpp"
#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/transport/transport.hpp"
#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace beliefguard {
namespace {

namespace fs = std::filesystem;

struct FlatCase {
  std::string model;  // a path
  std::string spec;
  std::size_t steps = 12;
  std::uint64_t seed = 1;
  std::string vendor = "cyclonedds";
  std::uint32_t domain = 0;
  std::string algorithm;  // "": the spec's
  std::string lookahead;  // "": the spec's
  std::string fault;      // e.g. kill:belief-0@step=4
  std::string extra;      // more run flags
  /// Runs beside `beliefguard run` (its --out folder; `finished` is set once the run returned).
  std::function<void(const fs::path& out, const std::atomic<bool>& finished)> beside;
};

std::string spec_with_lookahead(const FlatCase& c) {
  if (c.lookahead.empty()) return c.spec;
  return testing::write_scratch(fs::path(c.spec).stem().string() + "-" + c.lookahead + ".yaml",
                                "lookahead: " + c.lookahead + "\n" + testing::slurp(c.spec))
      .string();
}

std::vector<nlohmann::json> json_lines(const std::string& text, const char* key) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains(key)) out.push_back(std::move(j));
  }
  return out;
}

void expect_run_is_shield(const FlatCase& c) {
  const std::string spec = spec_with_lookahead(c);
  const std::string algorithm = c.algorithm.empty() ? "" : " --algorithm " + c.algorithm;
  const std::string common =
      c.model + " --spec " + spec + " --seed " + std::to_string(c.seed) + algorithm;
  const testing::CliRun shield =
      testing::run_cli("shield " + common + " --closed-loop " + std::to_string(c.steps));
  ASSERT_EQ(shield.exit_code, 0) << shield.err;
  const std::vector<nlohmann::json> reference = json_lines(shield.out, "nominal");
  ASSERT_EQ(reference.size(), c.steps);

  const fs::path out = testing::scratch_dir() / ("flat-" + std::to_string(c.domain));
  fs::remove_all(out);
  std::atomic<bool> finished{false};
  std::thread beside;
  if (c.beside) beside = std::thread([&] { c.beside(out, finished); });
  const testing::CliRun run =
      testing::run_cli("run --model " + common + " --steps " + std::to_string(c.steps) + " --dds " +
                       c.vendor + " --domain " + std::to_string(c.domain) + " --replicas 2" +
                       (c.fault.empty() ? "" : " --fault " + c.fault) + " " + c.extra +
                       // A generous step deadline: a slow sanitizer build on a loaded machine must
                       // not trigger fallbacks.
                       " --step-timeout-ms 30000 --timeout 150 --json --out " + out.string());
  finished = true;
  if (beside.joinable()) beside.join();
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json last = run.lines().back();
  EXPECT_EQ(last["outcome"], "completed");
  EXPECT_EQ(last["steps"], c.steps);
  EXPECT_EQ(last["unchecked_commands"], 0);
  if (!c.fault.empty()) {
    EXPECT_EQ(last["faults"][0]["carried_out"], true) << last.dump();
    EXPECT_LT(last["faults"][0]["step"].get<std::size_t>() + 20, c.steps)
        << "the fault must land mid-mission";
  }

  const std::vector<nlohmann::json> decisions =
      json_lines(testing::slurp(out / "decisions.jsonl"), "command");
  ASSERT_EQ(decisions.size(), c.steps) << "every step decided once";
  for (std::size_t t = 0; t < c.steps; ++t) {
    const nlohmann::json& d = decisions[t];
    const nlohmann::json& r = reference[t];
    SCOPED_TRACE("step " + std::to_string(t));
    EXPECT_EQ(d["step"], t);
    EXPECT_EQ(d["fallback"], false) << d["reason"];
    EXPECT_EQ(d["proposed"], r["nominal"]);
    EXPECT_EQ(d["command"], r["action"]);
    EXPECT_EQ(d["filtered"], r["filtered"]);
    EXPECT_EQ(d["feasible"], r["feasible"]);
    // Both print 17 significant digits: equal text is equal bits.
    EXPECT_EQ(d["h_min"].get<double>(), r["h"].get<double>());
  }
}

FlatCase make_case(std::string model,
                   std::string spec,
                   std::size_t steps,
                   std::uint64_t seed,
                   std::string vendor,
                   std::uint32_t domain,
                   std::string algorithm = "",
                   std::string lookahead = "") {
  FlatCase c;
  c.model = std::move(model);
  c.spec = std::move(spec);
  c.steps = steps;
  c.seed = seed;
  c.vendor = std::move(vendor);
  c.domain = domain;
  c.algorithm = std::move(algorithm);
  c.lookahead = std::move(lookahead);
  return c;
}

std::string madp(const std::string& name) {
  const fs::path dir = testing::shared_data_dir();
  return dir.empty() ? std::string() : (dir / "dpomdp" / "madp" / (name + ".dpomdp")).string();
}
std::string spec(const std::string& name) {
  return (testing::project_data_dir() / "spec" / (name + "-safety.yaml")).string();
}

FlatCase shipped_two_lane(const std::string& vendor, std::uint32_t domain) {
  return make_case(testing::repo_file("deploy/models/two_lane.dpomdp"),
                   testing::repo_file("deploy/models/two_lane-safety.yaml"), 16, 3, vendor, domain,
                   "", "");
}
FlatCase tiger(const std::string& vendor, std::uint32_t domain) {
  return make_case((testing::project_data_dir() / "cli" / "tiger.pomdp").string(),
                   (testing::project_data_dir() / "cli" / "tiger-safety.yaml").string(), 20, 1,
                   vendor, domain, "filter", "");
}

#define REQUIRE_MADP(name) \
  if (madp(name).empty())  \
  GTEST_SKIP() << "../shared/data not found (set BELIEFGUARD_SHARED_DATA): " name " skipped"

const char* const kVendors[] = {"fastdds", "cyclonedds", "mixed"};

class FlatMissionProcesses : public ::testing::TestWithParam<int> {
 protected:
  std::string vendor() const { return kVendors[GetParam()]; }
  std::uint32_t domain(std::uint32_t base) const {
    return base + static_cast<std::uint32_t>(GetParam());
  }
};

TEST_P(FlatMissionProcesses, TwoLaneShipped) {
  expect_run_is_shield(shipped_two_lane(vendor(), domain(100)));
}

TEST_P(FlatMissionProcesses, TigerCassandraSingleAgent) {
  expect_run_is_shield(tiger(vendor(), domain(103)));
}

TEST_P(FlatMissionProcesses, Dectiger) {
  REQUIRE_MADP("dectiger");
  expect_run_is_shield(
      make_case(madp("dectiger"), spec("dectiger"), 20, 2, vendor(), domain(106), "", ""));
}

TEST_P(FlatMissionProcesses, Mars) {
  REQUIRE_MADP("Mars");
  expect_run_is_shield(make_case(madp("Mars"), spec("Mars"), 12, 2, vendor(), domain(109), "", ""));
}

TEST_P(FlatMissionProcesses, FireFighting2025States) {
  REQUIRE_MADP("fireFighting_2_4_3");
  expect_run_is_shield(make_case(madp("fireFighting_2_4_3"), spec("fireFighting_2_4_3"), 12, 1,
                                 vendor(), domain(112), "", ""));
}

TEST_P(FlatMissionProcesses, MarsAlgorithm1) {
  REQUIRE_MADP("Mars");
  expect_run_is_shield(
      make_case(madp("Mars"), spec("Mars"), 12, 3, vendor(), domain(115), "greedy", ""));
}

TEST_P(FlatMissionProcesses, MarsAlgorithm2) {
  REQUIRE_MADP("Mars");
  expect_run_is_shield(
      make_case(madp("Mars"), spec("Mars"), 12, 3, vendor(), domain(118), "per-agent", ""));
}

TEST_P(FlatMissionProcesses, MarsWorstCase) {
  REQUIRE_MADP("Mars");
  expect_run_is_shield(
      make_case(madp("Mars"), spec("Mars"), 12, 2, vendor(), domain(121), "", "worst_case"));
}

TEST_P(FlatMissionProcesses, MarsPaperLookahead) {
  REQUIRE_MADP("Mars");
  expect_run_is_shield(
      make_case(madp("Mars"), spec("Mars"), 12, 2, vendor(), domain(124), "", "paper"));
}

TEST_P(FlatMissionProcesses, OwnerReplicaKilledMidMissionChangesNothing) {
  // Long enough that the kill lands mid-mission: unpaced, a step takes about a millisecond.
  FlatCase c = shipped_two_lane(vendor(), domain(127));
  c.steps = 600;
  c.fault = "kill:belief-0@step=60";
  expect_run_is_shield(c);
}

// A process started with other files (here the spec with another α) is never merged into the
// mission: the world refuses it by name with both identities, it exits 2 saying so, and the mission
// is the one its own files describe.
TEST_P(FlatMissionProcesses, AProcessOfAnotherSpecIsRefusedAndChangesNothing) {
  const FlatCase c = shipped_two_lane(vendor(), domain(90));
  std::string other =
      testing::slurp(testing::repo_path_unquoted("deploy/models/two_lane-safety.yaml"));
  other.replace(other.find("alpha: 0.3"), 10, "alpha: 0.2");
  const fs::path other_spec =
      testing::write_scratch("two_lane-other-alpha-" + vendor() + ".yaml", other);
  const std::string agent_vendor = vendor() == "mixed" ? "fastdds" : vendor();
  const fs::path log = testing::scratch_dir() / ("foreign-agent-" + vendor() + ".log");
  const fs::path bin = fs::path(BELIEFGUARD_CLI_PATH).parent_path();
  services::ProcessGroup foreign;
  ASSERT_EQ(
      foreign.start("foreign-agent",
                    {(bin / "beliefguard-agent").string(), "--model",
                     testing::repo_path_unquoted("deploy/models/two_lane.dpomdp"), "--spec",
                     other_spec.string(), "--steps", "16", "--agent", "uav", "--dds", agent_vendor,
                     "--domain", std::to_string(c.domain), "--loopback", "--qos",
                     testing::repo_path_unquoted("deploy/qos/" + agent_vendor + ".xml")},
                    log),
      "");
  expect_run_is_shield(c);
  const std::optional<int> exit = foreign.wait("foreign-agent", std::chrono::seconds(20));
  if (!exit) FAIL() << "the agent of the other spec was never refused\n" << testing::slurp(log);
  EXPECT_EQ(*exit, 2) << testing::slurp(log);
  const std::string text = testing::slurp(log);
  EXPECT_TRUE(
      std::regex_search(text, std::regex("the world of mission [0-9a-f]{16} refused this process: "
                                         "it was started for mission [0-9a-f]{16}")))
      << text;
}

// The agents played by one plain DDS participant of the test's, written from
// idl/beliefguard/AGENT.md: the launcher starts no agent process; the participant announces each
// agent on the heartbeat topic, follows the clock, turns sensing into observations and executes
// each open step's local actions. With `robots` (the --world external case) it is the robots as
// well: it keeps the truth (the core library's simulation of the model, drawn with the seed the
// world would use) and senses after acting. The mission is the shield's.
struct Robots {
  std::unique_ptr<sim::MissionModel> model;
  std::unique_ptr<sim::MissionTruth> truth;
};

void play_the_agents(const std::string& vendor,
                     std::uint32_t domain,
                     const std::vector<std::string>& names,
                     const fs::path& out,
                     const std::atomic<bool>& finished,
                     Robots* robots = nullptr) {
  using namespace std::chrono_literals;
  using Clock = std::chrono::steady_clock;
  // The mission identity, from the decision log's first line (AGENT.md: "Who you are").
  const std::optional<std::uint64_t> identity = testing::mission_identity_from(out, finished);
  if (!identity) return ADD_FAILURE() << "no decision log appeared";
  const std::uint64_t mission = *identity;
  transport::TransportOptions o;
  o.domain = domain;
  o.participant_name = "robots";
  o.qos_file = testing::repo_path_unquoted("deploy/qos/" + vendor + ".xml");
  o.loopback = true;
  o.mission = mission;
  const std::unique_ptr<transport::Transport> t = transport::make_transport(vendor, o);
  for (transport::Topic topic : {transport::Topic::kClock, transport::Topic::kSensing,
                                 transport::Topic::kCommand, transport::Topic::kBelief})
    t->subscribe(topic);
  std::optional<std::uint32_t> open;
  bool ended = false;
  std::map<std::uint32_t, transport::CommandMsg> commands;
  // (step, agent)
  std::map<std::pair<std::uint32_t, std::uint32_t>, transport::ObservationMsg> unconfirmed;
  std::optional<std::uint32_t> actuated;
  Clock::time_point beacon{}, resent = Clock::now();
  auto incarnation = [](std::size_t agent) { return std::uint64_t{0x1000} + agent; };
  // AGENT.md: a step is yours once the clock opens it to your incarnation.
  auto opened_to_us = [&](const transport::ClockMsg& c) {
    if (c.agent_incarnations.size() != names.size()) return false;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (c.agent_incarnations[i] != incarnation(i)) return false;
    return true;
  };
  auto observe = [&](std::uint32_t step, std::uint32_t agent, std::uint32_t z) {
    transport::ObservationMsg m;
    m.step = step;
    m.agent = agent;
    m.mission = mission;
    m.kind = transport::ObservationKind::kFlat;
    m.observation = z;
    if (unconfirmed.emplace(std::make_pair(step, agent), m).second) t->publish(m);
  };
  while (!finished) {
    t->wait(10ms);
    const Clock::time_point now = Clock::now();
    if (now - beacon >= 200ms) {
      for (std::size_t i = 0; i < names.size(); ++i)
        t->publish(transport::HeartbeatMsg{
            mission, "agent-" + names[i],
            open ? transport::HeartbeatState::kAlive : transport::HeartbeatState::kReady,
            incarnation(i)});
      beacon = now;
    }
    for (const transport::ClockMsg& c : t->take<transport::ClockMsg>()) {
      if (c.mission != mission) continue;
      if (c.event == transport::ClockEvent::kStep && opened_to_us(c) && (!open || c.step > *open))
        open = c.step;
      ended = ended || c.event == transport::ClockEvent::kEnd;
    }
    for (const transport::SensingMsg& z : t->take<transport::SensingMsg>())
      observe(z.step, z.agent, z.observation);
    for (const transport::BeliefMsg& b :
         t->take<transport::BeliefMsg>())  // b^t formed: z^t arrived
      unconfirmed.erase(unconfirmed.begin(), unconfirmed.upper_bound({b.step, 0xFFFFFFFFu}));
    if (now - resent >= 1s) {  // AGENT.md: again every second until a belief of its step
      for (const auto& [key, m] : unconfirmed) t->publish(m);
      resent = now;
    }
    for (const transport::CommandMsg& c : t->take<transport::CommandMsg>())
      commands.emplace(c.step, c);
    if (!open || ended || (actuated && *actuated >= *open)) continue;
    const auto c = commands.find(*open);
    if (c == commands.end()) continue;
    for (std::uint32_t i = 0; i < names.size(); ++i) {
      transport::ActuationMsg a;
      a.step = *open;
      a.mission = mission;
      a.agent = i;
      a.action = c->second.local_actions.at(i);
      a.incarnation = incarnation(i);
      t->publish(a);
    }
    actuated = *open;
    if (robots != nullptr) {  // act, then sense: the observation of step open + 1
      robots->truth->execute(c->second.joint_action);
      const sim::JointObservation& z = *robots->truth->observation();
      for (std::uint32_t i = 0; i < names.size(); ++i)
        observe(*open + 1, i, std::get<std::uint32_t>(z[i]));
    }
  }
}

TEST_P(FlatMissionProcesses, APlainParticipantPlaysTheAgentsFromAgentMd) {
  FlatCase c = shipped_two_lane(vendor(), domain(93));
  c.extra = "--external-agents";
  const std::string participant_vendor = vendor() == "mixed" ? "fastdds" : vendor();
  c.beside = [this, participant_vendor](const fs::path& out, const std::atomic<bool>& finished) {
    play_the_agents(participant_vendor, domain(93), {"uav", "ugv"}, out, finished);
  };
  expect_run_is_shield(c);
}

// --world external: no simulated world, the world process keeps the clock only; the participant is
// the robots (truth, sensing, acting) and the agents. Drawn with the seed the world would use, the
// mission is still the shield's.
TEST_P(FlatMissionProcesses, WithTheWorldExternalThePlainParticipantIsTheRobots) {
  FlatCase c = shipped_two_lane(vendor(), domain(130));
  c.extra = "--world external --external-agents";
  auto robots = std::make_shared<Robots>();
  MissionFiles files;
  files.model = testing::repo_path_unquoted("deploy/models/two_lane.dpomdp");
  files.spec = testing::repo_path_unquoted("deploy/models/two_lane-safety.yaml");
  files.steps = c.steps;
  robots->model = load_mission(files);
  robots->truth = robots->model->truth(c.seed);
  const std::string participant_vendor = vendor() == "mixed" ? "fastdds" : vendor();
  c.beside = [this, participant_vendor, robots](const fs::path& out,
                                                const std::atomic<bool>& finished) {
    play_the_agents(participant_vendor, domain(130), {"uav", "ugv"}, out, finished, robots.get());
  };
  expect_run_is_shield(c);
}

INSTANTIATE_TEST_SUITE_P(Vendors,
                         FlatMissionProcesses,
                         ::testing::Range(0, 3),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::string(kVendors[i.param]) == "fastdds"
                                      ? std::string("FastDds")
                                  : std::string(kVendors[i.param]) == "cyclonedds"
                                      ? std::string("CycloneDds")
                                      : std::string("Mixed");
                         });

}  // namespace
}  // namespace beliefguard
