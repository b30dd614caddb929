// The mission across hosts: deploy/netns/run.sh puts every process in its own network namespace
// (deploy/netns/topology.conf) and runs `beliefguard run --placement`; the outcome and decision log
// must be the single-process mission's. Skipped, saying why, where network namespaces cannot be
// created.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission.hpp"
#include "cli_runner.hpp"
#include "run_is_simulate.hpp"

namespace beliefguard {
namespace {

namespace fs = std::filesystem;
const std::string kSource = BELIEFGUARD_SOURCE_DIR;
const std::string kScenario = kSource + "/deploy/scenarios/subt-12x12.yaml";

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Unique per test process and test: parallel runs (ctest -j, other users) never share a namespace
/// name.
std::string prefix_for(char tag) { return "mh" + std::to_string(::getpid() % 10000000) + tag; }

/// Empty when namespaces can be made here, else why not.
std::string namespaces_unavailable() {
  if (::geteuid() != 0) return "not root: ip netns add needs CAP_SYS_ADMIN";
  const std::string probe = prefix_for('p');
  if (shell("ip netns add " + probe + " >/dev/null 2>&1") != 0)
    return "ip netns add is not permitted here (no CAP_SYS_ADMIN, or no iproute2)";
  shell("ip netns delete " + probe + " >/dev/null 2>&1");
  return {};
}

class MultiHost : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = namespaces_unavailable(); !why.empty())
      GTEST_SKIP() << "multi-host runs skipped: " << why;
  }
  void TearDown() override {
    // run.sh removes its namespaces on every exit path; this covers a run.sh that was itself
    // killed.
    if (!prefix_.empty())
      shell(kSource + "/deploy/netns/netns.sh down " + prefix_ + " >/dev/null 2>&1");
  }

  /// hosts: deploy/docker/host.sh on every host (compose.yml's command lines) instead of
  /// `beliefguard run`.
  void expect_netns_run_is_simulate(const std::string& vendor,
                                    bool multicast,
                                    std::uint32_t domain,
                                    std::uint64_t seed,
                                    char tag,
                                    bool hosts = false) {
    const GridScenario sc = load_scenario(kScenario);
    const grid::GridModel model(sc.params);
    const sim::MissionResult ref = sim::run_mission(model, sc.mission, sim::Policy::kFilter, seed);
    prefix_ = prefix_for(tag);
    const fs::path out =
        testing::scratch_dir() /
        ("netns-" + vendor + (multicast ? "-mc" : "-peers") + (hosts ? "-hosts" : ""));
    const fs::path stdout_file = out.string() + ".stdout", stderr_file = out.string() + ".stderr";
    // A generous step deadline: this compares with simulate, so a loaded machine must not trigger
    // fallbacks.
    const std::string command =
        std::string(hosts ? "BG_STEP_TIMEOUT_MS=30000 " : "") + "'" + kSource +
        "/deploy/netns/run.sh' --dds " + vendor + (multicast ? "" : " --no-multicast") +
        (hosts ? " --hosts" : "") + " --seed " + std::to_string(seed) + " --domain " +
        std::to_string(domain) + " --prefix " + prefix_ +
        " --bin '" BELIEFGUARD_CLI_PATH "' --timeout 180 --json --out '" + out.string() + "'" +
        (hosts ? "" : " -- --step-timeout-ms 30000") + " > '" + stdout_file.string() + "' 2> '" +
        stderr_file.string() + "'";
    const int code = shell(command);
    const std::string err = testing::slurp(stderr_file);
    ASSERT_EQ(code, 0) << err;
    // Every namespace of the run is gone.
    EXPECT_EQ(shell("ip netns list | grep -q '^" + prefix_ + "-'"), 1)
        << "namespaces " << prefix_ << "-* left behind";

    testing::CliRun run;
    run.out = testing::slurp(stdout_file);
    const auto lines = run.lines();
    ASSERT_FALSE(lines.empty()) << err;
    const nlohmann::json& last = lines.back();
    testing::expect_report_is(last, ref);
    if (hosts) {
      EXPECT_EQ(last["event"],
                "end");  // the arbiter's end line; host.sh's exit codes are run.sh's status
    } else {
      EXPECT_EQ(last["processes"].size(),
                3 + model.num_robots() + 2);  // world, planner, arbiter, two replicas
      for (const auto& p : last["processes"]) EXPECT_EQ(p["exit"], 0) << p["name"];
    }
    // Each process really ran on its own host: the placement puts it in the topology's namespace.
    const std::string placement = testing::slurp(out / "placement.conf");
    EXPECT_NE(placement.find("agent-uav " + prefix_ + "-uav"), std::string::npos) << placement;
    EXPECT_NE(placement.find("belief-1 " + prefix_ + "-belief1"), std::string::npos) << placement;
    const std::string agent_log = testing::slurp(out / "agent-uav.log");
    EXPECT_NE(
        agent_log.find(multicast ? "discovery multicast" : "discovery unicast peers 10.77.0.10"),
        std::string::npos)
        << agent_log.substr(0, 2000);
    testing::expect_decision_log_is(out, ref);
  }

  std::string prefix_;
};

// Bad placement or topology input is refused before anything starts, naming the file, the line and
// the value (no namespaces needed).
TEST(Placement, UnknownNamespaceIsRefusedWithFileAndLine) {
  const fs::path placement =
      testing::write_scratch("placement-missing.conf", "# comment\nworld bg-no-such-ns-here\n");
  const testing::CliRun run =
      testing::run_cli("run --placement '" + placement.string() + "' --out '" +
                       (testing::scratch_dir() / "placement-missing").string() + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find(placement.string() + ":2: namespace 'bg-no-such-ns-here' does not exist"),
            std::string::npos)
      << run.err;
}

TEST(Placement, MalformedLineIsRefused) {
  const fs::path placement = testing::write_scratch("placement-bad.conf", "world\n");
  const testing::CliRun run =
      testing::run_cli("run --placement '" + placement.string() + "' --out '" +
                       (testing::scratch_dir() / "placement-bad").string() + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find(placement.string() + ":1: 'world': expected PROCESS NAMESPACE"),
            std::string::npos)
      << run.err;
}

TEST(Peers, ABadAddressOrPeersWithLoopbackAreRefused) {
  const std::string agent = fs::path(BELIEFGUARD_CLI_PATH).parent_path() / "beliefguard-agent";
  const fs::path err = testing::scratch_dir() / "peers.err";
  const std::string common =
      "'" + agent + "' --agent uav --scenario '" + kScenario + "' --dds cyclonedds";
  EXPECT_EQ(shell(common + " --peers 10.77.0.10,10.77.0.300 2> '" + err.string() + "'"), 2);
  EXPECT_NE(testing::slurp(err).find("'10.77.0.300' is not an IPv4 address"), std::string::npos)
      << testing::slurp(err);
  EXPECT_EQ(shell(common + " --peers 10.77.0.10 --loopback 2> '" + err.string() + "'"), 2);
  EXPECT_NE(testing::slurp(err).find("excludes"), std::string::npos) << testing::slurp(err);
  const testing::CliRun run = testing::run_cli(
      "run --peers 10.77.0.10,x --out '" + (testing::scratch_dir() / "peers-run").string() + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("'x' is not an IPv4 address"), std::string::npos) << run.err;
}

TEST(Topology, BadAddressIsRefusedWithFileAndLine) {
  const fs::path topo =
      testing::write_scratch("topology-bad.conf", "subnet 10.9.0.0/24\nhost a 10.9.1.4 world\n");
  const fs::path err = testing::scratch_dir() / "topology-bad.err";
  EXPECT_EQ(shell("'" + kSource + "/deploy/netns/netns.sh' peers --topology '" + topo.string() +
                  "' 2> '" + err.string() + "'"),
            2);
  EXPECT_NE(testing::slurp(err).find(topo.string() + ":2: address '10.9.1.4' of host 'a'"),
            std::string::npos)
      << testing::slurp(err);
}

TEST(Topology, PeersAreTheHostsAddresses) {
  const fs::path out = testing::scratch_dir() / "peers.out";
  ASSERT_EQ(shell("'" + kSource + "/deploy/netns/netns.sh' peers > '" + out.string() + "'"), 0);
  EXPECT_EQ(testing::slurp(out),
            "10.77.0.10,10.77.0.20,10.77.0.21,10.77.0.31,10.77.0.32,10.77.0.33\n");
}

TEST_F(MultiHost, FastDdsMulticast) { expect_netns_run_is_simulate("fastdds", true, 110, 3, 'a'); }
TEST_F(MultiHost, CycloneDdsMulticast) {
  expect_netns_run_is_simulate("cyclonedds", true, 111, 3, 'b');
}
TEST_F(MultiHost, MixedMulticast) { expect_netns_run_is_simulate("mixed", true, 112, 1, 'c'); }
TEST_F(MultiHost, FastDdsUnicastPeers) {
  expect_netns_run_is_simulate("fastdds", false, 113, 1, 'd');
}
TEST_F(MultiHost, CycloneDdsUnicastPeers) {
  expect_netns_run_is_simulate("cyclonedds", false, 114, 1, 'e');
}
TEST_F(MultiHost, MixedUnicastPeers) { expect_netns_run_is_simulate("mixed", false, 115, 3, 'f'); }
// The Docker topology's command lines (deploy/docker/host.sh, as compose.yml runs it), in the
// namespaces.
TEST_F(MultiHost, MixedComposeCommandLines) {
  expect_netns_run_is_simulate("mixed", true, 116, 2, 'g', true);
}

}  // namespace
}  // namespace beliefguard
