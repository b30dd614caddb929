// Belief replication in one process over the in-memory transport: re-publishing while waiting, a
// late replica catching up from another replica's snapshot (and retrying when it missed the next
// step), what it refuses to adopt, and a whole mission with a replica that joins mid-way and agrees
// bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "agent_node.hpp"
#include "arbiter_service.hpp"
#include "belief_service.hpp"
#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/transport/memory_transport.hpp"
#include "mission_codec.hpp"
#include "mission_fixture.hpp"
#include "planner_service.hpp"
#include "status.hpp"
#include "world_node.hpp"

namespace beliefguard::services {
namespace {

using namespace std::chrono_literals;

using testing::clock_end;
using testing::clock_step;
using testing::stay_command;

const std::filesystem::path kScenarios =
    std::filesystem::path(BELIEFGUARD_SOURCE_DIR) / "deploy" / "scenarios";

GridScenario scenario(const std::string& name) {
  return load_scenario((kScenarios / (name + ".yaml")).string());
}

/// The status lines of one kind of event, with the process that said each.
template <class Event>
std::vector<std::pair<std::string, Event>> status_events(
    const std::vector<transport::StatusMsg>& msgs) {
  std::vector<std::pair<std::string, Event>> out;
  for (const auto& s : msgs)
    if (const auto line = transport::read_status(s))
      if (const auto* e = std::get_if<Event>(&line->event)) out.emplace_back(line->process, *e);
  return out;
}

// Two replicas driven by hand with a scripted mission (every robot stays: joint action 0), on an
// injected clock so re-publishing and the catch-up grace are exact.
class Replication : public ::testing::Test {
 protected:
  Replication()
      : sc_(scenario("subt-12x12")),
        mission_(testing::grid_mission(sc_)),
        model_(mission_->grid()),
        bus_(transport::MemoryBus::create()),
        feed_(bus_->endpoint("feed")),
        a_endpoint_(bus_->endpoint("belief-0")),
        a_(*mission_, BeliefOptions{0, 8, 5000ms}, *a_endpoint_),
        t_(Clock::now()) {
    feed_->subscribe(transport::Topic::kBelief);
    feed_->subscribe(transport::Topic::kStatus);
    sim::GridTruth truth(model_, 3);  // the robots stay on their start cells
    for (int k = 0; k < 8; ++k) z_.push_back(truth.sense());
  }

  void start_b() {
    b_endpoint_ = bus_->endpoint("belief-1");
    b_ = std::make_unique<BeliefService>(*mission_, BeliefOptions{1, 8, 5000ms}, *b_endpoint_);
  }
  void observe(std::uint32_t step, std::uint32_t agent) {
    feed_->publish(to_observation(to_sensing(*mission_, step, agent, z_[step].robots[agent])));
  }
  // The world opens step t: a^{t−1} (all stay), then every robot's z^t.
  void open_step(std::uint32_t t, bool observations = true) {
    if (t > 0) feed_->publish(stay_command(t - 1));
    feed_->publish(clock_step(mission_->identity(), t));
    if (observations)
      for (std::uint32_t i = 0; i < model_.num_robots(); ++i) observe(t, i);
  }
  void poll(Clock::duration advance = 0ms) {
    t_ += advance;
    a_.poll(t_);
    if (b_) b_->poll(t_);
  }
  std::vector<transport::BeliefMsg> beliefs_of(std::uint32_t replica) {
    std::vector<transport::BeliefMsg> out;
    for (auto& m : feed_->take<transport::BeliefMsg>())
      if (m.replica == replica) out.push_back(std::move(m));
    return out;
  }

  GridScenario sc_;
  std::unique_ptr<sim::GridMissionModel> mission_;
  const grid::GridModel& model_;
  std::shared_ptr<transport::MemoryBus> bus_;
  std::unique_ptr<transport::MemoryTransport> feed_;
  std::unique_ptr<transport::MemoryTransport> a_endpoint_;
  BeliefService a_;
  std::unique_ptr<transport::MemoryTransport> b_endpoint_;
  std::unique_ptr<BeliefService> b_;
  Clock::time_point t_;
  std::vector<grid::GridObservation> z_;
};

TEST_F(Replication, RepublishesTheNewestBeliefWhileWaiting) {
  open_step(0);
  poll();
  const auto first = beliefs_of(0);
  ASSERT_EQ(first.size(), 1u);
  poll(100ms);
  EXPECT_TRUE(beliefs_of(0).empty()) << "not before the period";
  poll(150ms);
  const auto again = beliefs_of(0);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].step, 0u);
  EXPECT_EQ(again[0].digest, first[0].digest);
  EXPECT_EQ(again[0].values, first[0].values);
  EXPECT_EQ(a_.republished(), 1u);
  // The digest on the status topic is not repeated: one per formed belief.
  EXPECT_EQ(status_events<transport::BeliefDigest>(feed_->take<transport::StatusMsg>()).size(), 1u);
  // A new step resets the period.
  open_step(1);
  poll(10ms);
  const auto next = beliefs_of(0);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].step, 1u);
  EXPECT_EQ(a_.updates(), 2u);
}

TEST_F(Replication, ALateReplicaCatchesUpFromTheNewestSnapshotAndAgreesBitForBit) {
  for (std::uint32_t t = 0; t <= 3; ++t) {
    open_step(t);
    poll(5ms);
  }
  ASSERT_EQ(a_.next_step(), 4u);
  start_b();    // missed z^0 … z^3 and b^0 … b^3
  poll(250ms);  // a re-publishes b^3: b's first snapshot
  EXPECT_FALSE(b_->caught_up());
  EXPECT_EQ(b_->next_step(), 0u) << "no input known to be missed: nothing adopted within the grace";
  poll(1000ms);
  EXPECT_EQ(b_->next_step(), 4u) << "b^3 adopted after the grace";
  EXPECT_EQ(b_->catch_up().snapshots_adopted, 1u);
  EXPECT_EQ(b_->catch_up().from_replica, 0u);
  EXPECT_EQ(b_->catch_up().snapshot_step, 3u);
  EXPECT_FALSE(b_->caught_up());
  EXPECT_TRUE(beliefs_of(1).empty()) << "a replica catching up publishes nothing";
  feed_->take<transport::StatusMsg>();
  open_step(4);
  poll(5ms);
  ASSERT_TRUE(b_->caught_up());
  EXPECT_EQ(b_->catch_up().first_own_step, 4u);
  const auto mine = beliefs_of(1);
  ASSERT_EQ(mine.size(), 1u);
  EXPECT_EQ(mine[0].step, 4u);
  ASSERT_TRUE(a_.belief());
  EXPECT_EQ(mine[0].values, a_.belief()->values());
  EXPECT_EQ(mine[0].digest, transport::belief_digest(a_.belief()->values()));
  const auto statuses = feed_->take<transport::StatusMsg>();
  const auto caught = status_events<transport::ReplicaCaughtUp>(statuses);
  ASSERT_EQ(caught.size(), 1u);
  EXPECT_EQ(caught[0].first, "belief-1");
  EXPECT_EQ(caught[0].second.from, 0u);
  EXPECT_EQ(caught[0].second.snapshot, 3u);
  EXPECT_EQ(caught[0].second.step, 4u);
  const auto digests = status_events<transport::BeliefDigest>(statuses);
  ASSERT_EQ(digests.size(), 2u);  // both replicas' b^4, equal
  EXPECT_EQ(digests[0].second.digest, digests[1].second.digest);
  // From now on it computes on its own and ignores snapshots.
  open_step(5);
  poll(5ms);
  EXPECT_EQ(b_->updates(), 2u);
  EXPECT_EQ(b_->catch_up().snapshots_adopted, 1u);
  EXPECT_EQ(b_->belief()->values(), a_.belief()->values());
  EXPECT_EQ(b_->counters().malformed + b_->counters().duplicate + b_->counters().out_of_order, 0u);
}

TEST_F(Replication, AReplicaThatKnowsItMissedAnInputAdoptsAtOnce) {
  for (std::uint32_t t = 0; t <= 3; ++t) {
    open_step(t);
    poll(5ms);
  }
  start_b();
  // z^4 of every agent and a^3 arrive, so z^0 is known to be missed (each writer's order is kept);
  // a's b^4 is the snapshot, adopted without waiting for the grace.
  open_step(4);
  poll(5ms);
  EXPECT_EQ(b_->next_step(), 5u);
  EXPECT_EQ(b_->catch_up().snapshot_step, 4u);
  EXPECT_FALSE(b_->caught_up());
  open_step(5);
  poll(5ms);
  ASSERT_TRUE(b_->caught_up());
  EXPECT_EQ(b_->catch_up().first_own_step, 5u);
  EXPECT_EQ(b_->belief()->values(), a_.belief()->values());
  const auto mine = beliefs_of(1);
  ASSERT_EQ(mine.size(), 1u);
  EXPECT_EQ(mine[0].step, 5u);
}

TEST_F(Replication, MissingTheStepAfterTheSnapshotRetriesWithTheNextOne) {
  for (std::uint32_t t = 0; t <= 3; ++t) {
    open_step(t);
    poll(5ms);
  }
  open_step(4, false);
  observe(4, 0);  // before b is there: b will never have all of z^4
  start_b();
  poll(250ms);
  poll(1000ms);
  ASSERT_EQ(b_->next_step(), 4u) << "b^3 adopted after the grace";
  for (std::uint32_t i = 1; i < model_.num_robots(); ++i) observe(4, i);
  poll(5ms);
  EXPECT_EQ(a_.next_step(), 5u);
  EXPECT_EQ(b_->next_step(), 4u) << "z^4 is incomplete at b: never half a step";
  // z^5 of agent 0 shows its z^4 was missed: b adopts the newest snapshot (a's b^5) and goes on.
  open_step(5);
  poll(5ms);
  EXPECT_EQ(b_->next_step(), 6u);
  EXPECT_EQ(b_->catch_up().snapshots_adopted, 2u);
  EXPECT_EQ(b_->catch_up().snapshot_step, 5u);
  EXPECT_FALSE(b_->caught_up());
  open_step(6);
  poll(5ms);
  ASSERT_TRUE(b_->caught_up());
  EXPECT_EQ(b_->catch_up().first_own_step, 6u);
  EXPECT_EQ(b_->belief()->values(), a_.belief()->values());
  // Observations of adopted steps are counted once, as superseded.
  EXPECT_EQ(b_->counters().malformed + b_->counters().duplicate + b_->counters().out_of_order, 0u);
  EXPECT_EQ(b_->counters().superseded, 2u * model_.num_robots() - 1);
  EXPECT_EQ(b_->counters().accepted, model_.num_robots());
}

// Joining a fast mission, old snapshots (the belief history) arrive after newer observations: a
// snapshot whose next step is already lost is not adopted — the replica waits for one it can go on
// from.
TEST_F(Replication, ASnapshotWhoseNextStepIsLostIsNotAdopted) {
  std::vector<transport::BeliefMsg> history;
  for (std::uint32_t t = 0; t <= 3; ++t) {
    open_step(t);
    poll(5ms);
    for (auto& m : beliefs_of(0)) history.push_back(std::move(m));
  }
  ASSERT_EQ(history.size(), 4u);
  start_b();
  feed_->publish(history[1]);  // b^1 from the history; z^2 … z^3 went by before b was there
  open_step(4);                // live: a^3 and z^4, so z^2 is known to be lost
  b_->poll(t_ += 5ms);         // before a forms b^4
  EXPECT_EQ(b_->catch_up().snapshots_adopted, 0u) << "b^1 is no use: z^2 will never come";
  EXPECT_EQ(b_->next_step(), 0u);
  poll(5ms);  // a forms and publishes b^4; z^5 can still come
  EXPECT_EQ(b_->catch_up().snapshots_adopted, 1u);
  EXPECT_EQ(b_->catch_up().snapshot_step, 4u);
  open_step(5);
  poll(5ms);
  ASSERT_TRUE(b_->caught_up());
  EXPECT_EQ(b_->catch_up().first_own_step, 5u);
  EXPECT_EQ(b_->belief()->values(), a_.belief()->values());
}

TEST_F(Replication, OwnSamplesAndBadSnapshotsAreNeverAdopted) {
  start_b();
  const grid::GridBelief b0 = *model_.update(model_.initial_belief(), 0, z_[0]);
  const auto b0_state = sim::GridMissionModel::wrap(b0);
  transport::BeliefMsg own = make_belief_msg(*mission_, *b0_state, 2, 0, 1);  // b's own id
  transport::BeliefMsg forged = make_belief_msg(*mission_, *b0_state, 2, 0, 0);
  forged.values[0] += 1e-9;  // the digest no longer matches
  transport::BeliefMsg short_msg = make_belief_msg(*mission_, *b0_state, 2, 0, 0);
  short_msg.values.resize(short_msg.values.size() / 2);
  short_msg.digest = transport::belief_digest(short_msg.values);
  feed_->publish(own);
  feed_->publish(forged);
  feed_->publish(short_msg);
  poll();
  poll(1000ms);
  EXPECT_EQ(b_->next_step(), 0u);
  EXPECT_EQ(b_->catch_up().snapshots_adopted, 0u);
  // The transport's receipt checks refuse the forged and the short one already; the replica checks
  // again.
  EXPECT_EQ(b_endpoint_->counters(transport::Topic::kBelief).malformed, 2u);
  EXPECT_EQ(b_->catch_up().snapshots_rejected, 0u);
  EXPECT_FALSE(b_->catch_up().from_replica);
}

TEST_F(Replication, ItCannotCatchUpOnceTheMissionEnded) {
  for (std::uint32_t t = 0; t <= 2; ++t) {
    open_step(t);
    poll(5ms);
  }
  feed_->publish(stay_command(2));
  feed_->publish(clock_end(mission_->identity(), 2, transport::ClockOutcome::kTimeout));
  poll(5ms);
  ASSERT_TRUE(a_.done());
  start_b();
  feed_->publish(clock_end(mission_->identity(), 2,
                           transport::ClockOutcome::kTimeout));  // (history, in DDS)
  feed_->publish(
      make_belief_msg(*mission_, *a_.belief(), 2, 0, 0));  // (a's transient-local snapshot, in DDS)
  poll(5ms);
  poll(1000ms);
  EXPECT_TRUE(b_->done());
  EXPECT_EQ(b_->exit_code(), 1);
  EXPECT_FALSE(b_->caught_up());
}

// A replica with beliefs of its own that stops getting an input, with nothing later to show it is
// lost (here: one agent's z^3 never reaches it and the mission pauses), while another replica
// announces b^3: after the grace it gives up its own beliefs and the topic (withdraw), publishes
// nothing, and catches up from the other's snapshot. Replica 0 is the one behind, as on Cyclone DDS
// where a silent owner keeps the readers for as long as it lives. Replica 1 runs on a bus of its
// own, so inputs reach one and not the other; its beliefs and status are relayed to replica 0's
// bus.
class ReplicaBehind : public Replication {
 protected:
  ReplicaBehind()
      : other_bus_(transport::MemoryBus::create()),
        other_feed_(other_bus_->endpoint("feed")),
        relay_(other_bus_->endpoint("relay")),
        other_endpoint_(other_bus_->endpoint("belief-1")),
        other_(*mission_, BeliefOptions{1, 8, 5000ms}, *other_endpoint_) {
    relay_->subscribe(transport::Topic::kBelief);
    relay_->subscribe(transport::Topic::kStatus);
  }
  void step_for_other(std::uint32_t t) {
    if (t > 0) other_feed_->publish(stay_command(t - 1));
    other_feed_->publish(clock_step(mission_->identity(), t));
    for (std::uint32_t i = 0; i < model_.num_robots(); ++i)
      other_feed_->publish(to_observation(to_sensing(*mission_, t, i, z_[t].robots[i])));
  }
  void poll_both(Clock::duration advance) {
    t_ += advance;
    other_.poll(t_);
    for (const auto& m : relay_->take<transport::BeliefMsg>()) feed_->publish(m);
    for (const auto& m : relay_->take<transport::StatusMsg>()) feed_->publish(m);
    a_.poll(t_);
  }
  // Steps 0–2 reach both; of step 3, replica 0 gets a^2 and every z^3 but the last agent's.
  void lose_an_input_of_step_3() {
    for (std::uint32_t t = 0; t <= 2; ++t) {
      open_step(t);
      step_for_other(t);
      poll_both(5ms);
    }
    ASSERT_TRUE(a_.caught_up());
    ASSERT_EQ(a_.next_step(), 3u);
    open_step(3, false);
    for (std::uint32_t i = 0; i + 1 < model_.num_robots(); ++i) observe(3, i);
    step_for_other(3);
    poll_both(5ms);
    ASSERT_EQ(other_.next_step(), 4u);
  }

  std::shared_ptr<transport::MemoryBus> other_bus_;
  std::unique_ptr<transport::MemoryTransport> other_feed_;
  std::unique_ptr<transport::MemoryTransport> relay_;
  std::unique_ptr<transport::MemoryTransport> other_endpoint_;
  BeliefService other_;
};

TEST_F(ReplicaBehind, GivesUpItsBeliefsAndCatchesUp) {
  lose_an_input_of_step_3();
  poll_both(600ms);
  EXPECT_TRUE(a_.caught_up()) << "not behind before the grace";
  EXPECT_EQ(a_.catch_up().fell_behind, 0u);
  feed_->take<transport::BeliefMsg>();
  feed_->take<transport::StatusMsg>();
  poll_both(500ms);
  EXPECT_FALSE(a_.caught_up()) << "replica 1 announced b^3 1.1 s ago: replica 0 is behind";
  EXPECT_EQ(a_.catch_up().fell_behind, 1u);
  const auto behind = status_events<transport::ReplicaBehind>(feed_->take<transport::StatusMsg>());
  ASSERT_EQ(behind.size(), 1u);
  EXPECT_EQ(behind[0].first, "belief-0");
  EXPECT_EQ(behind[0].second.step, 3u);
  // It adopts replica 1's b^3 (held since it arrived, so the catch-up grace has run) and publishes
  // nothing.
  EXPECT_EQ(a_.next_step(), 4u);
  EXPECT_EQ(a_.catch_up().snapshot_step, 3u);
  EXPECT_EQ(a_.catch_up().from_replica, 1u);
  const std::uint64_t republished = a_.republished();
  poll_both(1000ms);
  EXPECT_TRUE(beliefs_of(0).empty())
      << "a replica catching up publishes nothing, not even its stale b^2";
  EXPECT_EQ(a_.republished(), republished);
  // The mission goes on: both get step 4, and replica 0's own b^4 is replica 1's, bit for bit.
  open_step(4);
  step_for_other(4);
  poll_both(5ms);
  ASSERT_TRUE(a_.caught_up());
  EXPECT_EQ(a_.catch_up().first_own_step, 4u);
  ASSERT_TRUE(other_.belief());
  EXPECT_EQ(a_.belief()->values(), other_.belief()->values());
  const auto mine = beliefs_of(0);
  ASSERT_FALSE(mine.empty());
  EXPECT_EQ(mine.back().step, 4u);
}

// The mission ends while it catches up: it served the mission and holds the verified final belief,
// so it ends without an error (a replica that never formed a belief still does, above).
TEST_F(ReplicaBehind, EndingOnTheVerifiedFinalBeliefIsNoFailure) {
  lose_an_input_of_step_3();
  feed_->publish(clock_end(mission_->identity(), 3, transport::ClockOutcome::kTimeout));
  poll_both(1100ms);
  poll_both(5ms);
  EXPECT_FALSE(a_.caught_up());
  EXPECT_EQ(a_.catch_up().snapshot_step, 3u);
  ASSERT_TRUE(a_.done());
  EXPECT_EQ(a_.exit_code(), 0);
  ASSERT_TRUE(a_.belief());
  EXPECT_EQ(a_.belief()->values(), other_.belief()->values());
  std::string said;
  for (const NodeEvent& e : a_.events().take()) said += e.text + "\n";
  EXPECT_NE(said.find("ends on replica 1's verified b^3"), std::string::npos) << said;
}

// The whole mission with two replicas at launch and a third that joins once step `join` opened.
TEST(ReplicationMission, AReplicaJoiningMidMissionAgreesWithTheOthersAndChangesNothing) {
  const GridScenario sc = scenario("subt-12x12");
  const auto mission = testing::grid_mission(sc);
  const grid::GridModel& model = mission->grid();
  const std::uint64_t seed = 4;
  const std::uint32_t join = 5;
  const sim::MissionResult ref = sim::run_mission(model, sc.mission, sim::Policy::kFilter, seed);
  ASSERT_GT(ref.steps, join + 3) << "the mission must outlast the join";
  auto bus = transport::MemoryBus::create();
  std::vector<std::unique_ptr<transport::MemoryTransport>> endpoints;
  std::vector<std::unique_ptr<Node>> nodes;
  std::ostringstream log;
  agents::WorldOptions world_options;
  world_options.seed = seed;
  for (const grid::RobotSpec& r : sc.params.robots) world_options.expect.insert("agent-" + r.name);
  for (const char* p : {"belief-0", "belief-1", "planner", "arbiter"})
    world_options.expect.insert(p);
  world_options.idle_timeout = 20s;
  // The world opens step t only once every replica that publishes has published b^{t-1}: a replica
  // that falls behind under load and catches up (tested in ReplicaBehind) would make the counts and
  // digests below depend on the machine's load.
  auto pacer = bus->endpoint("pacer");
  pacer->subscribe(transport::Topic::kBelief);
  std::map<std::uint32_t, std::uint32_t> published;  // replica → newest step (the world's thread)
  world_options.may_open = [&](std::uint32_t step) {
    for (const transport::BeliefMsg& b : pacer->take<transport::BeliefMsg>())
      published[b.replica] = std::max(published[b.replica], b.step);
    return std::all_of(published.begin(), published.end(),
                       [&](const auto& r) { return r.second + 1 >= step; }) &&
           published.count(0) && published.count(1);
  };
  endpoints.push_back(bus->endpoint("world"));
  auto* world = new agents::WorldNode(*mission, world_options, *endpoints.back());
  nodes.emplace_back(world);
  for (const grid::RobotSpec& r : sc.params.robots) {
    endpoints.push_back(bus->endpoint("agent-" + r.name));
    agents::AgentOptions o;
    o.name = r.name;
    nodes.push_back(std::make_unique<agents::AgentNode>(*mission, o, *endpoints.back()));
  }
  std::vector<BeliefService*> replicas;
  for (std::uint32_t k = 0; k < 2; ++k) {
    endpoints.push_back(bus->endpoint("belief-" + std::to_string(k)));
    replicas.push_back(new BeliefService(*mission, BeliefOptions{k, 8, 5000ms}, *endpoints.back()));
    nodes.emplace_back(replicas.back());
  }
  endpoints.push_back(bus->endpoint("planner"));
  nodes.push_back(std::make_unique<PlannerService>(*mission, PlannerOptions{}, *endpoints.back()));
  endpoints.push_back(bus->endpoint("arbiter"));
  ArbiterOptions arbiter_options;
  arbiter_options.keep_history = true;  // commanded() is compared with the reference mission
  arbiter_options.seed = seed;
  arbiter_options.scenario = sc.name;
  auto* arbiter = new ArbiterService(*mission, arbiter_options, *endpoints.back(), &log);
  nodes.emplace_back(arbiter);
  auto watch = bus->endpoint("watch");
  watch->subscribe(transport::Topic::kStatus);
  watch->subscribe(transport::Topic::kClock);

  std::atomic<bool> stop{false};
  std::vector<int> codes(nodes.size() + 1, -1);
  std::vector<std::string> said(nodes.size() + 1);  // each node's events, shown when it fails
  auto sink_for = [&](std::size_t i) {
    return [&said, i](const NodeEvent& e) { said[i] += e.text + "\n"; };
  };
  std::vector<std::thread> threads;
  RunLoopOptions loop;
  loop.idle_timeout = 30s;
  RunLoopOptions world_loop = loop;
  world_loop.poll_period = 1ms;  // a held world looks again this soon (beliefs do not wake it)
  for (std::size_t i = 0; i < nodes.size(); ++i)
    threads.emplace_back([&, i] {
      codes[i] = run_node(*nodes[i], *endpoints[i], i == 0 ? world_loop : loop, sink_for(i), stop);
    });
  // Join once the world opened step `join` (the memory bus keeps no history: the late replica has
  // only what is published from now on, which is what a DDS late joiner has for observations).
  std::vector<transport::StatusMsg> seen;
  for (auto until = Clock::now() + 30s; Clock::now() < until;) {
    watch->wait(50ms);
    for (auto& s : watch->take<transport::StatusMsg>()) seen.push_back(std::move(s));
    const auto clock = watch->take<transport::ClockMsg>();
    const bool opened = std::any_of(clock.begin(), clock.end(), [&](const transport::ClockMsg& c) {
      return c.event == transport::ClockEvent::kStep && c.step >= join;
    });
    if (opened) break;
  }
  auto late_endpoint = bus->endpoint("belief-2");
  BeliefService late(*mission, BeliefOptions{2, 8, 5000ms}, *late_endpoint);
  threads.emplace_back([&] {
    codes.back() = run_node(late, *late_endpoint, loop, sink_for(codes.size() - 1), stop);
  });
  for (std::thread& t : threads) t.join();
  for (auto& s : watch->take<transport::StatusMsg>()) seen.push_back(std::move(s));

  for (std::size_t i = 0; i < codes.size(); ++i)
    EXPECT_EQ(codes[i], 0) << "node " << i << " said:\n" << said[i];
  EXPECT_EQ(world->outcome(), sim::to_string(ref.outcome));
  ASSERT_EQ(arbiter->commanded().size(), ref.steps_taken.size());
  for (std::size_t t = 0; t < ref.steps_taken.size(); ++t)
    EXPECT_EQ(arbiter->commanded()[t], ref.steps_taken[t].taken) << "step " << t;
  EXPECT_EQ(arbiter->summary().fallbacks, 0u);
  ASSERT_TRUE(late.caught_up());
  const std::uint32_t first_own = *late.catch_up().first_own_step;
  EXPECT_GT(first_own, join);
  EXPECT_EQ(late.updates(), ref.steps + 1 - first_own);
  EXPECT_EQ(late.belief()->values(), replicas[0]->belief()->values());
  // Every digest the late replica announced equals the others' for that step.
  std::map<std::uint32_t, std::uint64_t> digest0;
  std::vector<std::pair<std::uint32_t, std::uint64_t>> digest2;
  for (const auto& [process, d] : status_events<transport::BeliefDigest>(seen)) {
    // Replica 0's, or 1's where 0 skipped the step (a replica that fell behind its window under
    // load catches up again and skips steps).
    if (d.replica == 0 || d.replica == 1) digest0[d.step] = d.digest;
    if (d.replica == 2) digest2.emplace_back(d.step, d.digest);
  }
  ASSERT_EQ(digest2.size(), late.updates());
  for (const auto& [step, d] : digest2) EXPECT_EQ(d, digest0[step]) << "step " << step;
}

}  // namespace
}  // namespace beliefguard::services
