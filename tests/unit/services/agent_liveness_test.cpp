// AgentLiveness: an agent is lost only when silent and the mission stalled, back on its heartbeat
// or a belief holding its observation; two processes of one agent, or two arbiters, fail closed.
#include "agent_liveness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <variant>

namespace beliefguard::services {
namespace {

using namespace std::chrono_literals;

constexpr auto kLease = 1000ms;

template <typename Line>
std::vector<Line> lines_of(const std::vector<LivenessNews>& news) {
  std::vector<Line> out;
  for (const LivenessNews& n : news)
    if (n.line && std::holds_alternative<Line>(*n.line)) out.push_back(std::get<Line>(*n.line));
  return out;
}

struct Fixture {
  Clock::time_point t0 = Clock::now();
  AgentLiveness live{{"uav", "segway"}, kLease, "self0000", false};
  void heartbeats(Clock::time_point at) {
    (void)live.heard_agent(0, "agent-uav", "aaaa", true, 0, at);
    (void)live.heard_agent(1, "agent-segway", "bbbb", true, 0, at);
  }
};

TEST(AgentLiveness, ASilentAgentIsLostOnlyWhileTheMissionStalls) {
  Fixture f;
  f.heartbeats(f.t0);
  (void)f.live.writers(4);
  // Silent for 2 s, but the steps went on: not lost.
  f.live.mission_moved(f.t0 + 1900ms);
  EXPECT_TRUE(f.live.check(3, f.t0 + 2s).empty());
  // The segway goes on; the uav stays silent while nothing moves.
  (void)f.live.heard_agent(1, "agent-segway", "bbbb", true, 3, f.t0 + 2900ms);
  const std::vector<LivenessNews> news = f.live.check(3, f.t0 + 3s);
  const auto lost = lines_of<LogAgentLost>(news);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].agent, "uav");
  EXPECT_EQ(lost[0].step, 3u);
  EXPECT_EQ(lost[0].silent_ms, 3000);
  EXPECT_EQ(lost[0].stalled_ms, 1100);
  EXPECT_EQ(lost[0].alive_writers, 4);
  EXPECT_EQ(news[0].event.level, EventLevel::kError);
  EXPECT_EQ(f.live.lost(), std::vector<std::string>{"uav"});
  // Reported once: a second check names only the segway, silent by now too.
  const auto later = lines_of<LogAgentLost>(f.live.check(3, f.t0 + 4s));
  ASSERT_EQ(later.size(), 1u);
  EXPECT_EQ(later[0].agent, "segway");
}

TEST(AgentLiveness, BackOnAnAliveHeartbeatOrOnABeliefHoldingItsObservation) {
  Fixture f;
  f.heartbeats(f.t0);
  ASSERT_EQ(lines_of<LogAgentLost>(f.live.check(5, f.t0 + 2s)).size(), 2u);
  // A ready heartbeat may be a stale sample: not back.
  EXPECT_TRUE(f.live.heard_agent(0, "agent-uav", "aaaa", false, 5, f.t0 + 2100ms).empty());
  const auto back =
      lines_of<LogAgentBack>(f.live.heard_agent(0, "agent-uav", "cccc", true, 5, f.t0 + 2200ms));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].evidence, "its heartbeat, a new incarnation");
  EXPECT_EQ(back[0].incarnation, "cccc");
  // The segway, lost at step 5: a belief of step 4 does not hold its observation, one of 5 does.
  EXPECT_TRUE(f.live.belief_formed(4, 0, 5, f.t0 + 2300ms).empty());
  const auto formed = lines_of<LogAgentBack>(f.live.belief_formed(5, 1, 5, f.t0 + 2400ms));
  ASSERT_EQ(formed.size(), 1u);
  EXPECT_EQ(formed[0].agent, "segway");
  EXPECT_EQ(formed[0].evidence, "its observation of step 5 is in replica 1's belief");
  EXPECT_TRUE(f.live.lost().empty());
}

TEST(AgentLiveness, TwoProcessesOfOneAgentClashAndLatch) {
  Fixture f;
  std::vector<LivenessNews> news;
  for (auto t = 0ms; t < 2s; t += 250ms) {
    (void)f.live.heard_agent(0, "agent-uav", "aaaa", true, 0, f.t0 + t);
    (void)f.live.heard_agent(0, "agent-uav", "dddd", true, 0, f.t0 + t + 100ms);
    f.live.mission_moved(f.t0 + t);
    for (LivenessNews& n : f.live.check(0, f.t0 + t + 100ms)) news.push_back(std::move(n));
  }
  const auto clash = lines_of<LogAgentClash>(news);
  ASSERT_EQ(clash.size(), 1u) << "reported once";
  EXPECT_EQ(clash[0].incarnations, (std::vector<std::string>{"aaaa", "dddd"}));
  const auto latched =
      std::find_if(news.begin(), news.end(), [](const auto& n) { return n.latch; });
  ASSERT_NE(latched, news.end());
  EXPECT_EQ(latched->latch->cause, FallbackCause::kAgentClash);
  EXPECT_EQ(latched->latch->reason.rfind("inconsistent: two processes claim agent uav", 0), 0u);
}

TEST(AgentLiveness, ASecondArbiterIsReportedOnceWithThisOnesIncarnation) {
  Fixture f;
  std::vector<LivenessNews> news;
  for (auto t = 0ms; t < 2s; t += 250ms) {
    f.live.heard_arbiter("self0000", f.t0 + t);
    f.live.heard_arbiter("other000", f.t0 + t + 50ms);
    f.heartbeats(f.t0 + t);
    f.live.mission_moved(f.t0 + t);
    for (LivenessNews& n : f.live.check(0, f.t0 + t + 50ms)) news.push_back(std::move(n));
  }
  const auto clash = lines_of<LogArbiterClash>(news);
  ASSERT_EQ(clash.size(), 1u);
  EXPECT_EQ(clash[0].self, "self0000");
  EXPECT_EQ(clash[0].incarnations, (std::vector<std::string>{"other000", "self0000"}));
}

TEST(AgentLiveness, AResumedArbiterCountsAnAgentItNeverHeardAfterAGrace) {
  const Clock::time_point t0 = Clock::now();
  AgentLiveness fresh({"uav"}, kLease, "self0000", false);
  AgentLiveness resumed({"uav"}, kLease, "self0000", true);
  (void)fresh.check(0, t0);
  (void)resumed.check(0, t0);
  EXPECT_TRUE(lines_of<LogAgentLost>(fresh.check(0, t0 + 6s)).empty());
  const auto lost = lines_of<LogAgentLost>(resumed.check(0, t0 + 6s));
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].silent_ms, 2000);  // counted from the grace's end minus the lease
}

TEST(AgentLiveness, WriterCountsAreReportedWhenTheyChange) {
  Fixture f;
  EXPECT_EQ(f.live.writers(3).size(), 1u);
  EXPECT_TRUE(f.live.writers(3).empty());
  const std::vector<LivenessNews> fewer = f.live.writers(2);
  ASSERT_EQ(fewer.size(), 1u);
  EXPECT_EQ(fewer[0].event.text, "liveliness: 2 live writers on the belief topic (most so far 3)");
}

}  // namespace
}  // namespace beliefguard::services
