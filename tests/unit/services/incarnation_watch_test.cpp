// IncarnationWatch: a restart is one incarnation after another; two live processes are heard
// interleaved.
#include <gtest/gtest.h>

#include "status.hpp"

namespace beliefguard::services {
namespace {

using namespace std::chrono_literals;
using TimePoint = IncarnationWatch::TimePoint;

constexpr auto kLease = 1000ms;
constexpr auto kOverlap = 750ms;
constexpr auto kPeriod = 250ms;  // the agents' heartbeat period

TEST(IncarnationWatch, ARestartIsNoClash) {
  IncarnationWatch w(kLease, kOverlap);
  const TimePoint t0{};
  TimePoint t = t0;
  for (int i = 0; i < 20; ++i, t += kPeriod) w.heard("agent-uav", "aaaa", t);
  // Killed at t; restarted at once: its first heartbeat 100 ms later, and a sample of the old one
  // still in flight arrives after it.
  w.heard("agent-uav", "bbbb", t + 100ms);
  w.heard("agent-uav", "aaaa", t + 150ms);
  for (TimePoint u = t + 350ms; u < t + 5s; u += kPeriod) {
    w.heard("agent-uav", "bbbb", u);
    EXPECT_TRUE(w.clashing("agent-uav", u).empty()) << "at " << (u - t0).count();
  }
}

TEST(IncarnationWatch, TwoLiveProcessesClashOnceHeardTogetherLongEnough) {
  IncarnationWatch w(kLease, kOverlap);
  TimePoint t{};
  for (int i = 0; i < 8; ++i, t += kPeriod) w.heard("agent-uav", "aaaa", t);
  const TimePoint second = t;
  std::optional<TimePoint> clash_at;
  for (; t < second + 3s; t += kPeriod) {
    w.heard("agent-uav", "aaaa", t);
    w.heard("agent-uav", "cccc", t + 100ms);
    if (!clash_at && !w.clashing("agent-uav", t + 100ms).empty()) clash_at = t + 100ms;
  }
  ASSERT_TRUE(clash_at) << "two processes heard for 3 s must clash";
  EXPECT_GE(*clash_at - second, kOverlap);
  EXPECT_LE(*clash_at - second, kOverlap + 2 * kPeriod);
  EXPECT_EQ(w.clashing("agent-uav", t), (std::vector<std::string>{"aaaa", "cccc"}));
  // Another name is not involved.
  EXPECT_TRUE(w.clashing("agent-segway", t).empty());
  // One of them stops: the clash is over once it has been silent for the lease.
  const TimePoint stopped = t;
  for (; t < stopped + 2s; t += kPeriod) w.heard("agent-uav", "cccc", t);
  EXPECT_TRUE(w.clashing("agent-uav", t).empty());
}

TEST(IncarnationWatch, ASampleWithoutIncarnationIsIgnored) {
  IncarnationWatch w(kLease, kOverlap);
  TimePoint t{};
  for (int i = 0; i < 10; ++i, t += kPeriod) {
    w.heard("agent-uav", "aaaa", t);
    w.heard("agent-uav", "", t);  // a ready beacon names no incarnation
  }
  EXPECT_TRUE(w.clashing("agent-uav", t).empty());
  EXPECT_TRUE(w.clashing("agent-nobody", t).empty());
}

}  // namespace
}  // namespace beliefguard::services
