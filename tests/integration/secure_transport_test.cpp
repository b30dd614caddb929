// DDS Security on the real transports, within each vendor and across them (each direction): a
// mission keyring made by `beliefguard keys`, identities that may say only what their role says,
// and a plain participant that hears nothing and injects nothing.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <tuple>

#include "beliefguard/transport/transport.hpp"
#include "beliefguard/transport/vendors.hpp"
#include "cli_runner.hpp"
#include "fastdds_in_one_process.hpp"
#include "keyring.hpp"

namespace beliefguard::transport {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr std::uint64_t kMission = 0x5EC0BE11u;

const fs::path& keyring() {
  static const fs::path dir = [] {
    const fs::path d = testing::scratch_dir() / "secure-keyring";
    fs::remove_all(d);
    const testing::CliRun r = testing::run_cli(
        "keys --scenario " + testing::repo_file("deploy/scenarios/subt-12x12.yaml") +
        " --replicas 2 --out " + d.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d;
  }();
  return dir;
}

TransportOptions options(std::uint32_t domain,
                         const std::string& vendor,
                         const std::string& identity,
                         bool secure = true) {
  TransportOptions o;
  o.domain = domain;
  o.participant_name = identity;
  o.qos_file = std::string(BELIEFGUARD_QOS_DIR) + "/" + vendor + ".xml";
  o.loopback = true;
  o.mission = kMission;
  if (secure) o.security = services::secure_participant(keyring(), identity, vendor, domain, "");
  return o;
}

CommandMsg command(std::uint32_t step) {
  CommandMsg c;
  c.step = step;
  c.mission = kMission;
  c.joint_action = 3;
  c.local_actions = {0, 0, 3};
  c.reason = "secret-reason-" + std::to_string(step);
  return c;
}

ObservationMsg observation(std::uint32_t step, std::uint32_t agent) {
  ObservationMsg o;
  o.step = step;
  o.agent = agent;
  o.mission = kMission;
  o.kind = ObservationKind::kFlat;
  o.observation = 1;
  return o;
}

// A secure pair matches only after the handshake and key exchange: seconds on a quiet machine, and
// once over 20 s beside a full test run under load (then the wait ends as soon as it matches).
constexpr auto kSecureMatchWithin = std::chrono::seconds(60);

// Publishes with `publish(i)` every 50 ms until `received()` holds or `limit` passes.
template <typename Publish, typename Received>
bool publish_until(Publish publish, Received received, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  for (std::uint32_t i = 0; std::chrono::steady_clock::now() < end; ++i) {
    publish(i);
    std::this_thread::sleep_for(50ms);
    if (received()) return true;
  }
  return false;
}

// (writer's vendor, reader's vendor). Not Cyclone DDS to Cyclone DDS: a second secure Cyclone
// participant in one process is judged by the first one's permissions (Cyclone loads its security
// plugins once per domain), so that pair runs as separate processes in mission_process_test.
class SecureTransport : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {
 protected:
  std::string writer_vendor() const { return std::get<0>(GetParam()); }
  std::string reader_vendor() const { return std::get<1>(GetParam()); }
  std::uint32_t domain(std::uint32_t base) const {
    const std::uint32_t pair =
        (writer_vendor() == "fastdds" ? 0 : 2) + (reader_vendor() == "fastdds" ? 0 : 1);
    return base + pair;
  }
};

TEST_P(SecureTransport, TheArbitersCommandsReachAnAgent) {
  auto arbiter = make_transport(writer_vendor(), options(domain(200), writer_vendor(), "arbiter"));
  auto agent = make_transport(reader_vendor(), options(domain(200), reader_vendor(), "agent-uav"));
  agent->subscribe(Topic::kCommand);
  std::vector<CommandMsg> got;
  ASSERT_TRUE(publish_until([&](std::uint32_t i) { arbiter->publish(command(i)); },
                            [&] {
                              for (CommandMsg& c : agent->take<CommandMsg>())
                                got.push_back(std::move(c));
                              return !got.empty();
                            },
                            kSecureMatchWithin))
      << "no command arrived over a secure " << writer_vendor() << " → " << reader_vendor()
      << " pair";
  EXPECT_EQ(got.front().reason.rfind("secret-reason-", 0), 0u);
  EXPECT_EQ(agent->counters(Topic::kCommand).refused, 0u);
}

TEST_P(SecureTransport, AnAgentMayObserveOnlyInItsOwnName) {
  auto uav = make_transport(writer_vendor(), options(domain(204), writer_vendor(), "agent-uav"));
  auto arbiter = make_transport(reader_vendor(), options(domain(204), reader_vendor(), "arbiter"));
  arbiter->subscribe(Topic::kObservation);
  // Its own DDS refuses a command writer: the permissions grant the agent no command topic.
  try {
    uav->publish(command(0));
    ADD_FAILURE() << "an agent identity published a command";
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("may not publish rt/beliefguard/command"),
              std::string::npos)
        << e.what();
  }
  // … nor a belief writer (beliefs are the replicas').
  try {
    BeliefMsg b;
    b.mission = kMission;
    uav->publish(b);
    ADD_FAILURE() << "an agent identity published a belief";
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("may not publish rt/beliefguard/belief"),
              std::string::npos)
        << e.what();
  }
  // Observations claiming the segway (robot 2) are refused on receipt; its own get through.
  std::vector<ObservationMsg> got;
  ASSERT_TRUE(publish_until(
      [&](std::uint32_t i) {
        uav->publish(observation(i, 2));
        uav->publish(observation(i, 0));
      },
      [&] {
        for (ObservationMsg& o : arbiter->take<ObservationMsg>()) got.push_back(std::move(o));
        return got.size() >= 3;
      },
      kSecureMatchWithin));
  for (const ObservationMsg& o : got) EXPECT_EQ(o.agent, 0u) << "a forged observation arrived";
  EXPECT_GE(arbiter->counters(Topic::kObservation).refused, 3u);
}

TEST_P(SecureTransport, APlainParticipantHearsNothingAndInjectsNothing) {
  auto arbiter = make_transport(writer_vendor(), options(domain(208), writer_vendor(), "arbiter"));
  auto agent = make_transport(reader_vendor(), options(domain(208), reader_vendor(), "agent-uav"));
  // Plain participants on Fast DDS: Cyclone DDS keeps one security configuration per domain and
  // process, so a plain Cyclone participant cannot join a domain a secure one of this process is
  // on (separate processes can: the mission tests).
  auto outsider = make_transport("fastdds", options(domain(208), "fastdds", "outsider", false));
  auto forger = make_transport("fastdds", options(domain(208), "fastdds", "forger", false));
  agent->subscribe(Topic::kCommand);
  outsider->subscribe(Topic::kCommand);
  std::size_t real = 0;
  ASSERT_TRUE(publish_until(
      [&](std::uint32_t i) {
        arbiter->publish(command(i));
        CommandMsg forged = command(1000 + i);
        forged.reason = "forged";
        forger->publish(forged);
      },
      [&] {
        for (const CommandMsg& c : agent->take<CommandMsg>()) {
          EXPECT_NE(c.reason, "forged") << "a plain participant's command reached the agent";
          ++real;
        }
        return real >= 5;
      },
      kSecureMatchWithin));
  // The secure arbiter's commands never reach the plain reader; the plain forger's do, which shows
  // the outsider listens on the right domain and topic.
  std::this_thread::sleep_for(1s);
  std::size_t forged = 0;
  for (const CommandMsg& c : outsider->take<CommandMsg>()) {
    EXPECT_EQ(c.reason, "forged") << "a plain participant heard a secure command";
    ++forged;
  }
  EXPECT_GT(forged, 0u) << "the outsider heard nothing at all: the test proves nothing";
}

INSTANTIATE_TEST_SUITE_P(Vendors,
                         SecureTransport,
                         ::testing::Values(std::tuple{"fastdds", "fastdds"},
                                           std::tuple{"fastdds", "cyclonedds"},
                                           std::tuple{"cyclonedds", "fastdds"}),
                         [](const auto& test) {
                           return std::get<0>(test.param) + "_to_" + std::get<1>(test.param);
                         });

}  // namespace
}  // namespace beliefguard::transport
