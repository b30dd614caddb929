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
#include "run_is_simulate.hpp"

namespace beliefguard {
namespace {

using testing::expect_run_is_simulate;
using testing::kScenario;
using testing::out_of;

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

TEST(MissionProcesses, FastDds) { expect_run_is_simulate("fastdds", 81, 3, 1); }

TEST(MissionProcesses, CycloneDds) { expect_run_is_simulate("cyclonedds", 82, 3, 1); }
TEST(MissionProcesses, MixedWithTwoReplicas) { expect_run_is_simulate("mixed", 83, 1, 2); }
// Every process answering on its own thread instead of the vendor's (--answer-in loop): the same
// mission.
TEST(MissionProcesses, AnsweringInTheLoopLivesTheSameMission) {
  expect_run_is_simulate("mixed", 84, 1, 2, "--answer-in loop");
}

// Two missions of different seeds on one domain at once, each under its own ROS 2 namespace: each
// is simulate's, as if alone. `watch` under one namespace hears its replicas' digests; without a
// namespace it hears neither mission.
void expect_two_namespaces_share_a_domain(const std::string& vendor, std::uint32_t domain) {
  const std::filesystem::path a = testing::scratch_dir() / ("ns-a-" + vendor);
  const std::filesystem::path b = testing::scratch_dir() / ("ns-b-" + vendor);
  const std::string watch = "watch --json --loopback --dds " +
                            (vendor == "mixed" ? std::string("cyclonedds") : vendor) +
                            " --domain " + std::to_string(domain);
  testing::CliRun watch_a, watch_none;
  std::thread watching_a(
      [&] { watch_a = testing::run_cli(watch + " --namespace team_a --seconds 120"); });
  std::thread watching_none([&] { watch_none = testing::run_cli(watch + " --seconds 20"); });
  std::thread mission_a(
      [&] { expect_run_is_simulate(vendor, domain, 3, 1, "--namespace team_a", kScenario, a); });
  expect_run_is_simulate(vendor, domain, 5, 1, "--namespace /site2/team_b", kScenario, b);
  mission_a.join();
  watching_a.join();
  watching_none.join();
  ASSERT_FALSE(watch_a.lines().empty()) << watch_a.err;
  EXPECT_GT(watch_a.lines().back()["digest_reports"], 0) << watch_a.out;
  EXPECT_EQ(watch_a.lines().back()["divergences"], 0) << watch_a.out;
  ASSERT_FALSE(watch_none.lines().empty()) << watch_none.err;
  EXPECT_EQ(watch_none.lines().back()["digest_reports"], 0) << watch_none.out;
}

TEST(NamespacedMissions, TwoShareADomainOnFastDds) {
  expect_two_namespaces_share_a_domain("fastdds", 228);
}
TEST(NamespacedMissions, TwoShareADomainOnCycloneDds) {
  expect_two_namespaces_share_a_domain("cyclonedds", 230);
}
TEST(NamespacedMissions, TwoShareADomainMixed) {
  expect_two_namespaces_share_a_domain("mixed", 231);
}

TEST(NamespacedMissions, ABadNamespaceOrAKeyringOfAnotherIsRefused) {
  const std::string base = "run --scenario " + kScenario + " --dds cyclonedds --domain 232 --out " +
                           (testing::scratch_dir() / "ns-bad").string();
  const testing::CliRun bad = testing::run_cli(base + " --namespace team-a");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("namespace 'team-a' has '-'"), std::string::npos) << bad.err;
  // The keyring was made without a namespace: its permissions name other topics.
  const testing::CliRun secure = testing::run_cli(base + " --namespace a --secure " + keyring());
  EXPECT_EQ(secure.exit_code, 2) << secure.err;
  EXPECT_NE(secure.err.find("under namespace none, not 'a' (make a keyring for it: keys "
                            "--namespace)"),
            std::string::npos)
      << secure.err;
  const testing::CliRun world =
      testing::run_cli("watch --namespace 9a --seconds 1");  // every command checks it alike
  EXPECT_EQ(world.exit_code, 2) << world.err;
}

// A secure mission under a namespace, with a keyring made for it: the same mission.
TEST(NamespacedMissions, SecureUnderItsKeyringsNamespaceOnCycloneDds) {
  const std::filesystem::path dir = testing::scratch_dir() / "mission-keyring-ns";
  std::filesystem::remove_all(dir);
  const testing::CliRun keys = testing::run_cli(
      "keys --scenario " + kScenario + " --replicas 1 --namespace team_s --out " + dir.string());
  ASSERT_EQ(keys.exit_code, 0) << keys.err;
  expect_run_is_simulate("cyclonedds", 222, 3, 1, "--namespace team_s --secure " + dir.string());
}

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
