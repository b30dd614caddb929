// `beliefguard soak` as CI runs it: the 10 000-step mission over Fast DDS, and over mixed vendors
// (agents on Fast DDS, services on Cyclone DDS), with random kill -9 / restart faults of every kind
// of process but the world. Every fault is survived, no command reaches the robots without a check;
// no process's memory grows with the steps (DDS domains 187 and 189).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>

#include "cli_runner.hpp"

namespace beliefguard {
namespace {

void soak(const std::string& dds, int domain) {
  const std::filesystem::path out = testing::scratch_dir() / ("soak-" + dds);
  const testing::CliRun run =
      testing::run_cli("soak --minutes 6 --faults 8 --fault-seed 3 --dds " + dds + " --domain " +
                       std::to_string(domain) + " --json --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json r = run.lines().back();
  EXPECT_EQ(r["unchecked_commands"], 0);
  EXPECT_EQ(r["executed_steps"], 10000) << r.dump();
  EXPECT_EQ(r["outcome"],
            "timeout");  // the soak scenario's step limit, as `simulate --seed 4` says
  EXPECT_EQ(r["kills"], 8) << r.dump();
  EXPECT_EQ(r["kills_survived"], r["kills"]) << r.dump();
  EXPECT_EQ(r["constraint_violations"], 0);
  // Memory must not grow with the steps: over each process's longest incarnation, from 1200 steps
  // in (the DDS histories filled) to its end, the slope of RSS over the second half (the median of
  // five windows' slopes). What remains is not per step: RSS steps up 0.1-0.6 MB when another
  // process is killed or restarted, or a replica falls behind and catches up from a snapshot (Fast
  // DDS's pools and per-reader change lists reach a new high-water mark), then stays flat; once in
  // CI the mixed soak's arbiter stepped up 4.8 MB in one go, which a slope over the whole half read
  // as 1585 kB per 1000 steps and the windows' median reads as flat. Five soaks like this one
  // (fault seeds 3 ×3, 1, 2) measured at most 177 kB per 1000 steps (the world) and 164 (a
  // replica); a fault-free soak on a loaded machine, 320 (a replica that fell behind twice). 600
  // leaves room for that and fails a process that keeps ~0.6 kB or more a step (the world kept ~57
  // bytes: a 50 000-step run shows that). Faults inside the judged half may each add a step-up on
  // top, more than the median skips when they cluster there (a replica kill is held for a catch-up:
  // seen with three faults in it).
  constexpr double kMaxGrowthKbPer1000Steps = 600;
  constexpr double kStepUpPerFaultKb = 600;
  auto allowance = [&](const nlohmann::json& m) {
    const double from = m["from_step"].get<double>(), to = m["to_step"].get<double>(),
                 mid = from + (to - from) / 2;
    int faults = 0;
    for (const auto& f : r["faults"])
      if (f["carried_out"].get<bool>() && f["step"].is_number() && f["step"].get<double>() >= mid &&
          f["step"].get<double>() <= to)
        ++faults;
    return kMaxGrowthKbPer1000Steps + kStepUpPerFaultKb * faults * 1000.0 / std::max(1.0, to - mid);
  };
  for (const auto& p : r["processes"]) {
    EXPECT_EQ(p["exit"], 0) << p.dump();
    ASSERT_TRUE(p["memory"].is_object()) << "no incarnation long enough to judge: " << p.dump();
    const nlohmann::json& m = p["memory"];
    EXPECT_GT(m["rss_kb_filled"].get<double>(), 0) << p.dump();
    EXPECT_GE(m["samples"].get<int>(), 10) << p.dump();
    EXPECT_LE(m["growth_kb_per_1000_steps"].get<double>(), allowance(m)) << p.dump();
    std::cout << p["name"] << ": steps " << m["from_step"] << "-" << m["to_step"] << ", RSS "
              << m["rss_kb_filled"] << " / " << m["rss_kb_mid"] << " / " << m["rss_kb_end"]
              << " kB (start, 50%, end), growth " << m["growth_kb_per_1000_steps"]
              << " kB per 1000 steps (allowed " << allowance(m) << "), peak " << p["peak_rss_kb"]
              << " kB\n";
  }
}

TEST(Soak, RandomFaultsAreSurvivedAndEveryCommandIsChecked) { soak("fastdds", 187); }
// Across vendors a restarted Cyclone replica waits seconds for Fast DDS discovery: this soak once
// stalled (a replica kill while the other was still catching up; a stale replica 0 keeping the
// topic on Cyclone).
TEST(Soak, RandomFaultsAreSurvivedOverMixedVendors) { soak("mixed", 189); }

}  // namespace
}  // namespace beliefguard
