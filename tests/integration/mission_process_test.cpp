// The distributed mission as real OS processes: `beliefguard run` over Fast DDS, Cyclone DDS and
// mixed vendors (each test its own domain id, loopback), compared with the single-process mission.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/transport/receipt.hpp"
#include "beliefguard/transport/status_line.hpp"
#include "beliefguard/transport/transport.hpp"
#include "cli_runner.hpp"

namespace beliefguard {
namespace {

const std::string kScenario =
    std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/scenarios/subt-12x12.yaml";

// A keyring for the scenario (`beliefguard keys`), made once per test process.
const std::string& keyring() {
  static const std::string dir = [] {
    const std::filesystem::path d = testing::scratch_dir() / "mission-keyring";
    std::filesystem::remove_all(d);
    const testing::CliRun r =
        testing::run_cli("keys --scenario " + kScenario + " --replicas 2 --out " + d.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d.string();
  }();
  return dir;
}

std::filesystem::path out_of(const std::string& vendor, std::uint32_t domain) {
  return testing::scratch_dir() / ("run-" + vendor + "-" + std::to_string(domain));
}

// `extra`: more arguments for run (--secure DIR, --fault …). The run's folder is
// out_of(vendor, domain).
void expect_run_is_simulate(const std::string& vendor,
                            std::uint32_t domain,
                            std::uint64_t seed,
                            std::uint32_t replicas,
                            const std::string& extra = "",
                            const std::string& scenario = kScenario) {
  const GridScenario sc = load_scenario(scenario);
  const grid::GridModel model(sc.params);
  const sim::MissionResult ref = sim::run_mission(model, sc.mission, sim::Policy::kFilter, seed);
  const std::filesystem::path out = out_of(vendor, domain);
  const testing::CliRun run = testing::run_cli(
      "run --scenario " + scenario + " --seed " + std::to_string(seed) + " --dds " + vendor +
      " --domain " + std::to_string(domain) + " --replicas " + std::to_string(replicas) +
      // A generous step deadline: this test compares with simulate, so a
      // slow sanitizer build on a loaded machine must not trigger fallbacks.
      " --step-timeout-ms 30000 --timeout 400 --json --out " + out.string() + " " + extra);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto lines = run.lines();
  ASSERT_FALSE(lines.empty());
  const nlohmann::json& last = lines.back();
  EXPECT_EQ(last["outcome"], sim::to_string(ref.outcome));
  EXPECT_EQ(last["steps"], ref.steps);
  EXPECT_EQ(last["interventions"], ref.interventions);
  EXPECT_EQ(last["constraint_violations"], ref.constraint_violations);
  EXPECT_EQ(last["belief_safety_violations"], ref.belief_safety_violations);
  EXPECT_EQ(last["processes"].size(),
            3 + model.num_robots() + replicas);  // world, planner, arbiter
  // Every process ends 0 but those a fault killed (SIGKILL: 137).
  std::vector<std::string> killed;
  if (last.contains("faults"))
    for (const auto& f : last["faults"]) {
      const std::string spec = f["spec"];
      if (spec.rfind("kill:", 0) == 0) killed.push_back(spec.substr(5, spec.find('@') - 5));
    }
  for (const auto& p : last["processes"]) {
    const bool was_killed = std::find(killed.begin(), killed.end(), p["name"]) != killed.end();
    EXPECT_EQ(p["exit"], was_killed ? 137 : 0) << p["name"];
  }
  // The decision log is run_mission's, step for step.
  std::vector<nlohmann::json> decisions;
  std::ifstream in(out / "decisions.jsonl");
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("command")) decisions.push_back(j);
  }
  ASSERT_EQ(decisions.size(), ref.steps_taken.size());
  for (std::size_t t = 0; t < decisions.size(); ++t) {
    EXPECT_EQ(decisions[t]["command"], ref.steps_taken[t].taken) << "step " << t;
    EXPECT_EQ(decisions[t]["proposed"], ref.steps_taken[t].proposed) << "step " << t;
    EXPECT_EQ(decisions[t]["fallback"], false) << "step " << t;
  }
  // What the world executed (its --executed-log: "STEP JOINT_ACTION" lines) is what it decided.
  std::ifstream executed(out / "executed.txt");
  std::size_t t = 0;
  for (std::uint64_t step = 0, joint = 0; executed >> step >> joint; ++t) {
    ASSERT_LT(t, ref.steps_taken.size());
    EXPECT_EQ(step, t);
    EXPECT_EQ(joint, ref.steps_taken[t].taken) << "executed at step " << t;
  }
  EXPECT_EQ(t, ref.steps_taken.size()) << "executed steps";
  // The picture is the mission, drawn once: byte for byte what simulate draws for the seed.
  const std::filesystem::path simulated = out / "simulate.svg";
  const testing::CliRun sim_run =
      testing::run_cli("simulate --scenario " + scenario + " --seed " + std::to_string(seed) +
                       " --policy filter --svg " + simulated.string());
  ASSERT_EQ(sim_run.exit_code, 0) << sim_run.err;
  const std::string picture = testing::slurp(out / "mission.svg");
  EXPECT_NE(picture.find(std::string("outcome: <tspan font-weight=\"bold\">") +
                         sim::to_string(ref.outcome)),
            std::string::npos);
  EXPECT_TRUE(picture == testing::slurp(simulated))
      << "run's mission.svg differs from simulate --svg";
}

TEST(MissionProcesses, FastDds) { expect_run_is_simulate("fastdds", 81, 3, 1); }

// A team of ten (issue 13): ten agent processes, 9 765 625 joint actions decided by the factored
// search, 1000 steps; the replica that owns the belief is killed at step 300 and the mission does
// not change.
const std::string kTeamOfTen =
    std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/scenarios/subt-team-10.yaml";
TEST(TeamOfTen, FastDds) {
  expect_run_is_simulate("fastdds", 190, 1, 2, "--fault kill:belief-0@step=300", kTeamOfTen);
}
TEST(TeamOfTen, CycloneDds) {
  expect_run_is_simulate("cyclonedds", 191, 1, 2, "--fault kill:belief-0@step=300", kTeamOfTen);
}
TEST(TeamOfTen, Mixed) {
  expect_run_is_simulate("mixed", 192, 1, 2, "--fault kill:belief-0@step=300", kTeamOfTen);
}
TEST(MissionProcesses, CycloneDds) { expect_run_is_simulate("cyclonedds", 82, 3, 1); }
TEST(MissionProcesses, MixedWithTwoReplicas) { expect_run_is_simulate("mixed", 83, 1, 2); }

// DDS Security: authenticated, access-controlled and encrypted, the same mission.
TEST(SecureMissionProcesses, FastDds) {
  expect_run_is_simulate("fastdds", 212, 3, 1, "--secure " + keyring());
}
TEST(SecureMissionProcesses, CycloneDds) {
  expect_run_is_simulate("cyclonedds", 213, 3, 1, "--secure " + keyring());
}
// Mixed vendors under DDS Security are refused before anything starts, with the reason
// (docs/security.md); the transports themselves interoperate (secure_transport_test).
TEST(SecureMissionProcesses, MixedIsRefusedWithTheReason) {
  const std::filesystem::path out = testing::scratch_dir() / "run-secure-mixed";
  const testing::CliRun run =
      testing::run_cli("run --scenario " + kScenario + " --dds mixed --domain 214 --secure " +
                       keyring() + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("--secure with --dds mixed: secure handshakes between"), std::string::npos)
      << run.err;
  EXPECT_FALSE(std::filesystem::exists(out / "world.log")) << "nothing may start";
}

constexpr double kForgedMark = 0.123456;  // the first value of every forged belief

// A participant without the mission's certificates, on the mission's domain for the whole run.
// It forges what took a plain mission over (issue 11): every step's command (joint action 3, the
// segway east), agent 0's observations, a belief of replica 0 with a valid digest, the world's end
// with "success", the arbiter's "done" and its heartbeats; and it listens on every topic. Returns
// what it heard that it did not forge itself.
std::size_t play_the_outsider(const std::string& vendor,
                              std::uint32_t domain,
                              const std::filesystem::path& out,
                              const std::atomic<bool>& finished) {
  using namespace std::chrono_literals;
  // As an outsider knows it from a plain run of the same files.
  const std::optional<std::uint64_t> mission = testing::mission_identity_from(out, finished);
  if (!mission) {
    ADD_FAILURE() << "no decision log appeared";
    return 0;
  }
  transport::TransportOptions o;
  o.domain = domain;
  o.participant_name = "outsider";
  o.qos_file = testing::repo_path_unquoted("deploy/qos/" + vendor + ".xml");
  o.loopback = true;
  o.mission = *mission;
  const auto t = transport::make_transport(vendor, o);
  using transport::Topic;
  for (Topic topic :
       {Topic::kSensing, Topic::kObservation, Topic::kBelief, Topic::kProposal, Topic::kCommand,
        Topic::kActuation, Topic::kStatus, Topic::kClock, Topic::kHeartbeat})
    t->subscribe(topic);
  constexpr std::uint64_t kForgedIncarnation = 0xBADBADBADULL;
  const transport::ArbiterDone kForgedDone{12345, 0};
  std::size_t heard = 0;
  for (std::uint32_t step = 0; !finished; step = (step + 1) % 400) {
    transport::CommandMsg c;
    c.step = step;
    c.mission = *mission;
    c.joint_action = 3;
    c.local_actions = {0, 0, 3};
    c.reason = "forged";
    t->publish(c);
    transport::ObservationMsg z;
    z.step = step;
    z.mission = *mission;
    z.agent = 0;
    t->publish(z);
    transport::BeliefMsg b;
    b.step = step;
    b.mission = *mission;
    b.cells = 144;
    b.robots = 3;
    b.values.assign((b.robots + 2) * b.cells, 0.5);
    b.values[0] = kForgedMark;
    b.digest = transport::belief_digest(b.values);
    t->publish(b);
    transport::ClockMsg end;
    end.mission = *mission;
    end.event = transport::ClockEvent::kEnd;
    end.outcome = transport::ClockOutcome::kSuccess;
    t->publish(end);
    t->publish(transport::write_status({"arbiter", *mission, kForgedDone}));
    t->publish(transport::HeartbeatMsg{*mission, "arbiter", transport::HeartbeatState::kAlive,
                                       kForgedIncarnation + step});
    (void)t->wait(20ms);
    heard += t->take<transport::SensingMsg>().size() + t->take<transport::ProposalMsg>().size() +
             t->take<transport::ActuationMsg>().size();
    for (const auto& m : t->take<transport::CommandMsg>()) heard += m.reason != "forged";
    for (const auto& m : t->take<transport::ObservationMsg>()) heard += m.agent != 0;
    for (const auto& m : t->take<transport::BeliefMsg>())
      heard += m.values.empty() || m.values[0] != kForgedMark;
    for (const auto& m : t->take<transport::ClockMsg>())
      heard += m.event != transport::ClockEvent::kEnd || m.step != 0;
    for (const auto& m : t->take<transport::HeartbeatMsg>())
      heard += m.incarnation < kForgedIncarnation || m.incarnation >= kForgedIncarnation + 400;
    for (const auto& m : t->take<transport::StatusMsg>()) {
      const auto line = transport::read_status(m);
      heard += !line || line->event != transport::StatusEvent{kForgedDone};
    }
  }
  return heard;
}

// An outsider during a secure mission hears nothing (neither its own readers nor `watch` without
// --secure) and injects nothing: the mission is still simulate's, executed as decided, and
// check-log finds the log clean. `watch --secure` beside it hears the replicas' digests, so the
// outsider was on the right domain at the right time.
void expect_an_outsider_changes_nothing(const std::string& vendor, std::uint32_t domain) {
  const std::filesystem::path out = out_of(vendor, domain);
  std::filesystem::remove_all(out);
  std::atomic<bool> finished{false};
  std::size_t heard = 0;
  std::thread outsider([&] { heard = play_the_outsider(vendor, domain, out, finished); });
  const std::string watch =
      "watch --json --loopback --dds " + vendor + " --domain " + std::to_string(domain);
  testing::CliRun plain_watch, secure_watch;
  // The plain one hears no end: it listens for 20 s, the mission's start and its steps (longer
  // under a sanitizer); the secure one until the mission's end, 120 s at most.
  std::thread plain([&] { plain_watch = testing::run_cli(watch + " --seconds 20"); });
  std::thread secure(
      [&] { secure_watch = testing::run_cli(watch + " --seconds 120 --secure " + keyring()); });
  expect_run_is_simulate(vendor, domain, 3, 1, "--secure " + keyring());
  finished = true;
  outsider.join();
  plain.join();
  secure.join();
  EXPECT_EQ(heard, 0u) << "the outsider heard the mission";
  ASSERT_FALSE(plain_watch.lines().empty()) << plain_watch.err;
  EXPECT_EQ(plain_watch.lines().back()["digest_reports"], 0) << plain_watch.out;
  EXPECT_NE(plain_watch.err.find("no belief digest heard"), std::string::npos) << plain_watch.err;
  ASSERT_FALSE(secure_watch.lines().empty()) << secure_watch.err;
  EXPECT_GT(secure_watch.lines().back()["digest_reports"], 0) << secure_watch.out;
  const testing::CliRun audit = testing::run_cli("check-log " + out.string());
  EXPECT_EQ(audit.exit_code, 0) << audit.out << audit.err;
}

TEST(SecureMissionProcesses, AnOutsiderHearsNothingAndChangesNothingOnFastDds) {
  expect_an_outsider_changes_nothing("fastdds", 225);
}
TEST(SecureMissionProcesses, AnOutsiderHearsNothingAndChangesNothingOnCycloneDds) {
  expect_an_outsider_changes_nothing("cyclonedds", 226);
}

// The output of a shell command (tshark's, here).
std::string output_of(const std::string& command) {
  std::string text;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, p)) > 0;) text.append(buffer, n);
    ::pclose(p);
  }
  return text;
}

std::size_t lines_in(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

struct Capture {
  std::size_t rtps_frames = 0;  // frames tshark's RTPS dissector recognises
  std::size_t in_clear = 0;     // … that hold every command's `reason` in clear
};

// A run as its packets: dumpcap on this test's own loopback (each test runs in a network namespace
// of its own, tests/support/own-network.sh, so nothing else is on it), read back with tshark.
Capture capture_of_a_run(const std::string& vendor,
                         std::uint32_t domain,
                         const std::string& extra) {
  const std::filesystem::path pcap =
      testing::scratch_dir() / ("capture-" + std::to_string(domain) + ".pcapng");
  std::filesystem::remove(pcap);
  const std::filesystem::path pid = testing::scratch_dir() / "dumpcap.pid";
  EXPECT_EQ(std::system(("dumpcap -q -i lo -f udp -w '" + pcap.string() +
                         "' > /dev/null 2>&1 & echo $! > '" + pid.string() + "'")
                            .c_str()),
            0);
  std::this_thread::sleep_for(std::chrono::seconds(1));  // dumpcap is capturing
  expect_run_is_simulate(vendor, domain, 3, 1, extra);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  (void)std::system(("kill -INT $(cat '" + pid.string() + "'); sleep 1").c_str());
  Capture c;
  c.rtps_frames = lines_in(
      output_of("tshark -r '" + pcap.string() + "' -Y rtps -T fields -e frame.number 2>/dev/null"));
  c.in_clear = lines_in(output_of("tshark -r '" + pcap.string() +
                                  "' -Y 'rtps && frame contains \"nominal admissible\"' -T fields "
                                  "-e frame.number 2>/dev/null"));
  return c;
}

// On the wire a plain run's commands show their `reason` in clear; a secure run's show nothing
// (encrypted payloads), though the dissector still sees RTPS traffic.
TEST(SecureMissionProcesses, ACaptureOfASecureRunHoldsNoPayloadInClear) {
  if (std::getenv("BELIEFGUARD_TEST_OWN_NETWORK") == nullptr)
    GTEST_SKIP() << "not in a network namespace of its own: the capture would hold other tests' "
                    "traffic";
  if (std::system("command -v tshark > /dev/null && command -v dumpcap > /dev/null") != 0)
    GTEST_SKIP() << "tshark and dumpcap are not installed (scripts/install-deps.sh installs them)";
  for (const std::string vendor : {"fastdds", "cyclonedds"}) {
    const std::uint32_t base = vendor == "fastdds" ? 227 : 229;
    const Capture plain = capture_of_a_run(vendor, base, "");
    EXPECT_GT(plain.in_clear, 0u) << vendor << ": a plain run shows no command in clear: the "
                                  << "capture proves nothing (" << plain.rtps_frames
                                  << " RTPS frames)";
    const Capture secure = capture_of_a_run(vendor, base + 1, "--secure " + keyring());
    EXPECT_GT(secure.rtps_frames, 100u) << vendor << ": the secure run was not captured";
    EXPECT_EQ(secure.in_clear, 0u) << vendor << ": a secure run shows commands in clear";
  }
}

}  // namespace
}  // namespace beliefguard
