// The typed control plane every node shares: the heartbeat's READY → ALIVE life, the clock reader,
// and the mission gate's judgement of clock and heartbeat samples (real in-memory transport).
#include <gtest/gtest.h>

#include "beliefguard/transport/memory_transport.hpp"
#include "status.hpp"

namespace beliefguard::services {
namespace {

using namespace std::chrono_literals;
using transport::ClockEvent;
using transport::ClockMsg;
using transport::ClockOutcome;
using transport::HeartbeatMsg;
using transport::HeartbeatState;
using TimePoint = std::chrono::steady_clock::time_point;

constexpr std::uint64_t kMine = 0x1111222233334444ULL;
constexpr std::uint64_t kTheirs = 0x5555666677778888ULL;

struct Bus {
  std::shared_ptr<transport::MemoryBus> bus = transport::MemoryBus::create();
  std::unique_ptr<transport::MemoryTransport> node = bus->endpoint("node");
  std::unique_ptr<transport::MemoryTransport> peer = bus->endpoint("peer");
  Bus() {
    node->subscribe(transport::Topic::kClock);
    peer->subscribe(transport::Topic::kHeartbeat);
  }
};

ClockMsg clock(std::uint64_t mission, ClockEvent event, std::uint32_t step) {
  return ClockMsg{mission, event, step, ClockOutcome::kCompleted, "", 0, {}};
}

TEST(Heartbeat, ReadyUntilStartThenAliveForAWatchedProcess) {
  Bus b;
  Heartbeat h("agent-uav", kMine, Heartbeat::Liveness::kWatched);
  EXPECT_NE(h.incarnation(), 0U);
  TimePoint t{};
  for (int i = 0; i < 10; ++i, t += 50ms) h.tick(*b.node, t);  // 0 … 450 ms: at 0, 200, 400
  std::vector<HeartbeatMsg> got = b.peer->take<transport::HeartbeatMsg>();
  ASSERT_EQ(got.size(), 3U);
  for (const HeartbeatMsg& m : got) {
    EXPECT_EQ(m.state, HeartbeatState::kReady);
    EXPECT_EQ(m.process, "agent-uav");
    EXPECT_EQ(m.mission, kMine);
    EXPECT_EQ(m.incarnation, h.incarnation());
  }
  h.start();
  for (int i = 0; i < 14; ++i, t += 50ms) h.tick(*b.node, t);  // 500 … 1150: 650, 900, 1150
  got = b.peer->take<transport::HeartbeatMsg>();
  ASSERT_EQ(got.size(), 3U);
  for (const HeartbeatMsg& m : got) EXPECT_EQ(m.state, HeartbeatState::kAlive);
}

TEST(Heartbeat, AProcessNobodyWatchesFallsSilentOnceStarted) {
  Bus b;
  Heartbeat h("belief-0", kMine, Heartbeat::Liveness::kUntilStart);
  h.tick(*b.node, TimePoint{});
  EXPECT_EQ(b.peer->take<transport::HeartbeatMsg>().size(), 1U);
  h.start();
  for (TimePoint t = TimePoint{} + 1s; t < TimePoint{} + 5s; t += 100ms) h.tick(*b.node, t);
  EXPECT_TRUE(b.peer->take<transport::HeartbeatMsg>().empty());
}

TEST(ReadClock, StepsOfThisMissionOpenInOrderAndTheEndIsKeptOnce) {
  Bus b;
  MissionGate gate("planner", kMine);
  ClockState state;
  b.peer->publish(clock(kMine, ClockEvent::kStep, 0));
  b.peer->publish(clock(kTheirs, ClockEvent::kStep, 7));  // another mission's world
  b.peer->publish(clock(kMine, ClockEvent::kStep, 1));
  b.peer->publish(clock(kMine, ClockEvent::kStep, 1));  // sent again
  EXPECT_EQ(read_clock(*b.node, gate, state), (std::vector<std::uint32_t>{0, 1, 1}));
  EXPECT_TRUE(state.started);
  EXPECT_EQ(state.open_step, 1U);
  EXPECT_FALSE(state.end_steps);
  ClockMsg end = clock(kMine, ClockEvent::kEnd, 2);
  end.outcome = ClockOutcome::kFailure;
  b.peer->publish(end);
  end.outcome = ClockOutcome::kSuccess;  // a second end changes nothing
  b.peer->publish(end);
  EXPECT_TRUE(read_clock(*b.node, gate, state).empty());
  EXPECT_EQ(state.end_steps, 2U);
  EXPECT_EQ(state.outcome, ClockOutcome::kFailure);
  EXPECT_TRUE(gate.refused().empty());
}

TEST(ReadClock, ARefusalOfThisProcessLatchesTheGateWithBothIdentities) {
  Bus b;
  MissionGate gate("agent-uav", kTheirs);  // started with other files than the world's
  ClockState state;
  ClockMsg refusal{kMine, ClockEvent::kRefused, 0, ClockOutcome::kCompleted, "agent-ugv", kTheirs,
                   {}};
  b.peer->publish(refusal);  // another process
  refusal.process = "agent-uav";
  refusal.theirs = kTheirs ^ 1;  // this name, another mission
  b.peer->publish(refusal);
  read_clock(*b.node, gate, state);
  EXPECT_TRUE(gate.refused().empty());
  refusal.theirs = kTheirs;
  b.peer->publish(refusal);
  b.peer->publish(clock(kMine, ClockEvent::kStep, 0));  // the world's mission: not this one's
  read_clock(*b.node, gate, state);
  EXPECT_FALSE(state.started);
  EXPECT_EQ(gate.refused(),
            "the world of mission 1111222233334444 refused this process: it was started for "
            "mission 5555666677778888 (other model or spec files)");
  EXPECT_EQ(gate.news(), gate.refused());
  EXPECT_FALSE(gate.news()) << "told once";
}

TEST(MissionGate, AdmitsHeartbeatsOfItsOwnMissionOnly) {
  const MissionGate gate("arbiter", kMine);
  EXPECT_TRUE(gate.admit(HeartbeatMsg{kMine, "agent-uav", HeartbeatState::kAlive, 1}));
  EXPECT_FALSE(gate.admit(HeartbeatMsg{kTheirs, "agent-uav", HeartbeatState::kAlive, 1}));
}

}  // namespace
}  // namespace beliefguard::services
