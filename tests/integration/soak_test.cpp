// `beliefguard soak` as CI runs it: the 10 000-step mission over Fast DDS with random kill -9 /
// restart faults of every kind of process but the world. Every fault is survived, no command
// reaches the robots without a check; every process's memory is measured (DDS domain 187).
// (Over mixed vendors a restarted Cyclone replica can fail to catch up: see the README's limits.)
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <string>

#include "cli_runner.hpp"

namespace beliefguard {
namespace {

TEST(Soak, RandomFaultsAreSurvivedAndEveryCommandIsChecked) {
  const std::filesystem::path out = testing::scratch_dir() / "soak";
  const testing::CliRun run = testing::run_cli(
      "soak --minutes 6 --faults 8 --fault-seed 3 --dds fastdds --domain 187 --json --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json r = run.lines().back();
  EXPECT_EQ(r["unchecked_commands"], 0);
  EXPECT_EQ(r["executed_steps"], 10000) << r.dump();
  EXPECT_EQ(r["outcome"], "timeout");  // the soak scenario's step limit, as `simulate --seed 4` says
  EXPECT_EQ(r["kills"], 8) << r.dump();
  EXPECT_EQ(r["kills_survived"], r["kills"]) << r.dump();
  EXPECT_EQ(r["constraint_violations"], 0);
  for (const auto& p : r["processes"]) {
    EXPECT_EQ(p["exit"], 0) << p.dump();
    // Memory is measured for every process (one incarnation long enough to judge), not yet bounded
    // here: a restarted replica was seen to grow 3.7 MB over 5000 steps after its histories filled
    // (unexplained, see the README's limits); the figures are printed for the record.
    EXPECT_GT(p["rss_kb_early"].get<double>(), 0) << p.dump();
    EXPECT_GT(p["rss_kb_late"].get<double>(), 0) << p.dump();
    std::cout << p["name"] << ": RSS " << p["rss_kb_early"] << " kB after the histories filled, " << p["rss_kb_late"]
              << " kB at the end, peak " << p["peak_rss_kb"] << " kB\n";
  }
}

}  // namespace
}  // namespace beliefguard
