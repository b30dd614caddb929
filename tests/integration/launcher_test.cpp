// `beliefguard run` as a user drives it: faults injected with --fault, a fault that never fires,
// a bad spec, Ctrl-C stopping every process; `beliefguard watch` beside a run and against a
// replica that publishes a wrong digest; the executed log after a kill of the world (each test its
// own DDS domain id, 180–188; 187 and 189 are the soaks).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/transport/transport.hpp"
#include "cli_runner.hpp"
#include "status.hpp"

namespace beliefguard {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kScenario =
    std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/scenarios/subt-12x12.yaml";

std::map<std::string, pid_t> read_pids(const fs::path& file) {
  std::map<std::string, pid_t> pids;
  std::ifstream in(file);
  std::string name;
  pid_t pid = 0;
  while (in >> name >> pid) pids[name] = pid;
  return pids;
}

std::vector<nlohmann::json> decisions(const fs::path& log) {
  std::vector<nlohmann::json> out;
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("command")) out.push_back(j);
  }
  return out;
}

TEST(Launcher, KillingTheStandbyReplicaLeavesTheMissionUnchanged) {
  const std::uint64_t seed = 7;  // a 27-step mission: the kill lands mid-mission
  const GridScenario sc = load_scenario(kScenario);
  const grid::GridModel model(sc.params);
  const sim::MissionResult ref = sim::run_mission(model, sc.mission, sim::Policy::kFilter, seed);
  const fs::path out = testing::scratch_dir() / "kill-standby";
  const testing::CliRun run =
      testing::run_cli("run --scenario " + kScenario + " --seed " + std::to_string(seed) +
                       " --dds cyclonedds --domain 180 --replicas 2 --fault kill:belief-1@step=5"
                       " --step-timeout-ms 30000 --timeout 120 --json --out " +
                       out.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json last = run.lines().back();
  EXPECT_EQ(last["outcome"], sim::to_string(ref.outcome));
  EXPECT_EQ(last["steps"], ref.steps);
  ASSERT_EQ(last["faults"].size(), 1u);
  EXPECT_EQ(last["faults"][0]["spec"], "kill:belief-1@step=5");
  EXPECT_EQ(last["faults"][0]["carried_out"], true);
  // At step 5: the world holds the mission after it until the launcher has killed the replica (a
  // step takes ~1 ms, the launcher looks every 50 ms: it used to land after steps 20–24).
  EXPECT_EQ(last["faults"][0]["step"], 5);
  for (const auto& p : last["processes"]) {
    if (p["name"] == "belief-1") {
      EXPECT_EQ(p["killed"], 1);
      EXPECT_EQ(p["exit"], 128 + SIGKILL);
    } else {
      EXPECT_EQ(p["exit"], 0) << p["name"];
      EXPECT_EQ(p["killed"], 0) << p["name"];
    }
  }
  const std::vector<nlohmann::json> d = decisions(out / "decisions.jsonl");
  ASSERT_EQ(d.size(), ref.steps_taken.size());
  for (std::size_t t = 0; t < d.size(); ++t) {
    EXPECT_EQ(d[t]["step"], t);
    EXPECT_EQ(d[t]["command"], ref.steps_taken[t].taken) << "step " << t;
    EXPECT_EQ(d[t]["fallback"], false) << "step " << t;
    // Dead from step 6 on: no later step has its belief.
    if (t >= 6) {
      EXPECT_FALSE(d[t]["digests"].contains("1")) << "step " << t << ": " << d[t];
    }
  }
}

TEST(Launcher, TheExecutedLogSurvivesAKillOfTheWorld) {
  // The world writes executed.txt as it executes each step (flushed), not at exit: killed with -9
  // it leaves every step it executed, in order, each the command the decision log holds for that
  // step. The soak scenario: long enough that the kill lands mid-mission (subt-12x12's 27 steps
  // take less than the launcher's 50 ms poll).
  const fs::path out = testing::scratch_dir() / "kill-world";
  const auto t0 = std::chrono::steady_clock::now();
  const testing::CliRun run =
      testing::run_cli("run --scenario " + std::string(BELIEFGUARD_SOURCE_DIR) +
                       "/deploy/scenarios/soak-12x12.yaml --seed 4 --dds fastdds --domain 188"
                       " --fault kill:world@step=1000 --step-timeout-ms 10000 --timeout 120 --json"
                       " --out " +
                       out.string());
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  EXPECT_EQ(run.exit_code, 1) << "a mission without its world has no outcome: " << run.err;
  // The run ends promptly once its world is gone (it waited 2 step timeouts + 5 s, 25 s here: the
  // long step timeout keeps that apart from a slow sanitizer build's report), and says how many
  // steps were decided (it said "none after 0 steps").
  const nlohmann::json summary = run.lines().back();
  EXPECT_EQ(summary["outcome"], "none");
  EXPECT_EQ(summary["steps"], 1001) << summary;
  EXPECT_NE(run.err.find("the world was killed by a fault after step 1000"), std::string::npos)
      << run.err;
  const std::int64_t fired_ms = summary["faults"][0]["ms"].get<std::int64_t>();
  std::cout << "kill of the world to the launcher's exit: " << ms - fired_ms << " ms\n";
  EXPECT_LT(ms - fired_ms, 15000) << "the run did not end promptly after its world was killed";
  const std::vector<nlohmann::json> d = decisions(out / "decisions.jsonl");
  std::ifstream in(out / "executed.txt");
  ASSERT_TRUE(in) << "no executed.txt: " << run.err;
  std::size_t executed = 0;
  for (std::size_t step = 0, action = 0; in >> step >> action; ++executed) {
    EXPECT_EQ(step, executed);
    ASSERT_LT(step, d.size()) << "executed a step that was never decided";
    EXPECT_EQ(d[step]["command"], action) << "step " << step;
  }
  // Killed once step 1000 was decided and before step 1001 opened (the world holds there): step
  // 1000 itself may or may not have been executed by then.
  EXPECT_GE(executed, 1000u);
  EXPECT_LE(executed, 1001u);
}

TEST(Launcher, AFaultAfterTheMissionsEndIsReportedNotFiredAndFailsNothing) {
  const fs::path out = testing::scratch_dir() / "never-fires";
  const testing::CliRun run =
      testing::run_cli("run --scenario " + kScenario +
                       " --seed 3 --dds cyclonedds --domain 181 --replicas 2"
                       " --fault kill:belief-1@step=150 --timeout 120 --json --out " +
                       out.string());
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("fault kill:belief-1@step=150 not fired: the mission ended (success "
                         "after "),
            std::string::npos)
      << run.err;
  const nlohmann::json last = run.lines().back();
  EXPECT_EQ(last["outcome"], "success");
  ASSERT_EQ(last["faults"].size(), 1u) << last;
  EXPECT_EQ(last["faults"][0]["spec"], "kill:belief-1@step=150");
  EXPECT_EQ(last["faults"][0]["fired"], false);
  EXPECT_EQ(last["faults"][0]["carried_out"], false);
}

TEST(Launcher, AFaultBeyondTheStepLimitStartsNothing) {
  const fs::path out = testing::scratch_dir() / "beyond-limit";
  const testing::CliRun run =
      testing::run_cli("run --scenario " + kScenario +
                       " --domain 182 --fault kill:belief-1@step=200 --out " + out.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--fault kill:belief-1@step=200: the mission decides steps 0..199 at "
                         "most (its step limit is 200): step 200 never comes"),
            std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(out / "pids.txt"));
}

TEST(Launcher, ABadFaultSpecStartsNothing) {
  const fs::path out = testing::scratch_dir() / "bad-spec";
  const testing::CliRun run =
      testing::run_cli("run --scenario " + kScenario +
                       " --domain 182 --fault kill:belief-9@step=1 --out " + out.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--fault kill:belief-9@step=1: no process 'belief-9'"), std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(out / "pids.txt"));
  const testing::CliRun world =
      testing::run_cli("run --scenario " + kScenario +
                       " --domain 182 --fault start:world@step=1 --out " + out.string());
  EXPECT_EQ(world.exit_code, 2);
  EXPECT_NE(world.err.find("the world opens the mission"), std::string::npos) << world.err;
}

TEST(Launcher, CtrlCStopsEveryProcess) {
  // An agent killed for good stalls the mission (the world waits for its move): the launcher is
  // then interrupted as a user would, and every child must be gone when it returns.
  const fs::path out = testing::scratch_dir() / "ctrl-c";
  fs::create_directories(out);
  const fs::path err_file = out / "launcher.err";
  std::vector<std::string> args{BELIEFGUARD_CLI_PATH,
                                "run",
                                "--scenario",
                                kScenario,
                                "--seed",
                                "7",
                                "--dds",
                                "fastdds",
                                "--domain",
                                "183",
                                "--fault",
                                "kill:agent-uav@step=2",
                                "--timeout",
                                "120",
                                "--out",
                                out.string()};
  // The launcher's stdout (its report) joins its stderr in the file: only stderr is read.
  services::ProcessGroup launcher;
  ASSERT_EQ(launcher.start("launcher", args, err_file), "");

  // Wait until the fault has fired (the agent's pid leaves pids.txt), with a bound.
  std::map<std::string, pid_t> pids;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < deadline) {
    pids = read_pids(out / "pids.txt");
    if (pids.count("world") && !pids.count("agent-uav")) break;
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(pids.count("world")) << testing::slurp(err_file);
  ASSERT_FALSE(pids.count("agent-uav")) << "the fault did not fire: " << testing::slurp(err_file);
  ASSERT_TRUE(launcher.signal("launcher", SIGINT));
  EXPECT_EQ(launcher.wait("launcher", 60s), 1);  // an exit code, not a signal
  const std::string err = testing::slurp(err_file);
  EXPECT_NE(err.find("interrupted: every process stopped"), std::string::npos) << err;
  for (const auto& [name, pid] : pids) {
    if (name == "group") continue;
    errno = 0;
    EXPECT_EQ(::kill(pid, 0), -1) << name << " (pid " << pid << ") still runs";
    EXPECT_EQ(errno, ESRCH) << name;
  }
}

// Starts `beliefguard watch` in the background in `group`; its standard output in `out_file`.
void start_watch(services::ProcessGroup& group,
                 const std::vector<std::string>& extra,
                 const fs::path& out_file) {
  std::vector<std::string> args{BELIEFGUARD_CLI_PATH, "watch",      "--dds",
                                "cyclonedds",         "--loopback", "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  services::ProcessGroup::StartOptions stdout_only;
  stdout_only.stderr_to_log = false;
  EXPECT_EQ(group.start("watch", args, out_file, stdout_only), "");
}

// The watch's exit code; a watch still running after two minutes is a failure (and is stopped).
int wait_exit(services::ProcessGroup& group) {
  const std::optional<int> exit = group.wait("watch", 120s);
  EXPECT_TRUE(exit) << "beliefguard watch still runs";
  return exit.value_or(-1);
}

std::vector<nlohmann::json> json_lines(const fs::path& file) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

TEST(Watch, FollowsEveryReplicasDigestOfARealRun) {
  const fs::path dir = testing::scratch_dir() / "watch-run";
  fs::create_directories(dir);
  services::ProcessGroup watch;
  start_watch(watch, {"--domain", "184"}, dir / "watch.out");
  const testing::CliRun run =
      testing::run_cli("run --scenario " + kScenario +
                       " --seed 7 --dds cyclonedds --domain 184 --replicas 2 --timeout 120"
                       " --step-timeout-ms 30000 --out " +
                       (dir / "run").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(wait_exit(watch), 0);
  const std::vector<nlohmann::json> lines = json_lines(dir / "watch.out");
  ASSERT_EQ(lines.size(), 1u) << "no divergence expected";
  EXPECT_EQ(lines[0]["event"], "summary");
  EXPECT_EQ(lines[0]["replicas"], 2);
  EXPECT_EQ(lines[0]["steps"], 28);  // b^0 .. b^27 of the 27-step mission
  EXPECT_EQ(lines[0]["steps_compared"], 28);
  EXPECT_EQ(lines[0]["divergences"], 0);
  EXPECT_EQ(lines[0]["outcome"], "success");
}

TEST(Watch, NamesTheStepWhereAReplicaPublishesADifferentDigest) {
  // Two replicas as a faulty deployment would have them: they agree on step 0, not on step 1.
  transport::TransportOptions o;
  o.domain = 185;
  o.participant_name = "test-replicas";
  o.qos_file = std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/qos/cyclonedds.xml";
  o.loopback = true;
  auto t = transport::make_transport("cyclonedds", o);
  auto digest = [&](int replica, int step, const std::string& d) {
    t->publish(transport::write_status(
        {"belief-" + std::to_string(replica), std::nullopt,
         transport::BeliefDigest{static_cast<std::uint32_t>(replica),
                                 static_cast<std::uint32_t>(step), std::stoull(d, nullptr, 16)}}));
  };
  digest(0, 0, "00000000000000aa");
  digest(1, 0, "00000000000000aa");
  digest(0, 1, "00000000000000bb");
  digest(1, 1, "00000000000000cc");
  const fs::path dir = testing::scratch_dir() / "watch-divergence";
  fs::create_directories(dir);
  services::ProcessGroup watch;
  start_watch(watch, {"--domain", "185", "--seconds", "4"}, dir / "watch.out");
  EXPECT_EQ(wait_exit(watch), 1);
  const std::vector<nlohmann::json> lines = json_lines(dir / "watch.out");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["event"], "divergence");
  EXPECT_EQ(lines[0]["step"], 1);
  EXPECT_EQ(lines[0]["replicas"]["0"], "00000000000000bb");
  EXPECT_EQ(lines[0]["replicas"]["1"], "00000000000000cc");
  EXPECT_EQ(lines[1]["divergences"], 1);
  EXPECT_EQ(lines[1]["steps_compared"], 2);
}

TEST(Watch, SaysSoWhenNothingIsHeard) {
  const fs::path dir = testing::scratch_dir() / "watch-silence";
  fs::create_directories(dir);
  services::ProcessGroup watch;
  start_watch(watch, {"--domain", "186", "--seconds", "1"}, dir / "watch.out");
  EXPECT_EQ(wait_exit(watch), 1);
}

}  // namespace
}  // namespace beliefguard
