// Every service of the distributed mission in one process, each on its own thread and endpoint of
// the in-memory transport: the mission must be run_mission's, step for step, and bad inputs are
// dropped, counted once, and answered by the fallback.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "agent_node.hpp"
#include "arbiter_service.hpp"
#include "belief_service.hpp"
#include "beliefguard/config/mission_loader.hpp"
#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/transport/memory_transport.hpp"
#include "json_field.hpp"
#include "mission_codec.hpp"
#include "mission_fixture.hpp"
#include "planner_service.hpp"
#include "world_node.hpp"

namespace beliefguard::services {
namespace {

using namespace std::chrono_literals;
using testing::json_field;

using testing::stay_command;

const std::filesystem::path kScenarios =
    std::filesystem::path(BELIEFGUARD_SOURCE_DIR) / "deploy" / "scenarios";

GridScenario scenario(const std::string& name) {
  return load_scenario((kScenarios / (name + ".yaml")).string());
}

struct MissionRun {
  std::string outcome;
  std::uint32_t steps = 0;
  std::vector<std::uint32_t> commanded;
  std::vector<std::int32_t> proposed;
  std::vector<std::size_t> executed;  // what the world applied
  ArbiterSummary summary;
  std::vector<ObservationCounters> belief_counters;
  std::vector<std::uint64_t> belief_updates;
  std::string decision_log;
  std::vector<int> exit_codes;
};

struct MissionSetup {
  std::uint64_t seed = 1;
  std::uint32_t replicas = 1;
  Algorithm algorithm = Algorithm::kFilter;
  std::chrono::milliseconds step_timeout{5000};
  std::map<std::string, std::set<std::uint32_t>> skip_observations;  // agent → steps
};

// Runs the whole mission: one thread per process, as the launcher runs one OS process per service.
MissionRun run_distributed(const GridScenario& sc, const MissionSetup& setup) {
  const auto mission = testing::grid_mission(sc, setup.algorithm);
  auto bus = transport::MemoryBus::create();
  std::vector<std::unique_ptr<transport::MemoryTransport>> endpoints;
  std::vector<std::unique_ptr<Node>> nodes;
  std::ostringstream log;

  agents::WorldOptions world_options;
  world_options.seed = setup.seed;
  for (const grid::RobotSpec& r : sc.params.robots) world_options.expect.insert("agent-" + r.name);
  for (std::uint32_t k = 0; k < setup.replicas; ++k)
    world_options.expect.insert("belief-" + std::to_string(k));
  world_options.expect.insert("planner");
  world_options.expect.insert("arbiter");
  world_options.idle_timeout = 20s;
  std::vector<std::size_t> executed;  // the world's on_executed stream, in step order
  world_options.on_executed = [&](std::uint32_t step, std::size_t joint_action) {
    EXPECT_EQ(step, executed.size()) << "executed out of step order";
    executed.push_back(joint_action);
  };

  endpoints.push_back(bus->endpoint("world"));
  auto* world = new agents::WorldNode(*mission, world_options, *endpoints.back());
  nodes.emplace_back(world);
  for (const grid::RobotSpec& r : sc.params.robots) {
    endpoints.push_back(bus->endpoint("agent-" + r.name));
    agents::AgentOptions o;
    o.name = r.name;
    if (auto it = setup.skip_observations.find(r.name); it != setup.skip_observations.end())
      o.skip_observation_steps = it->second;
    nodes.push_back(std::make_unique<agents::AgentNode>(*mission, o, *endpoints.back()));
  }
  std::vector<BeliefService*> beliefs;
  for (std::uint32_t k = 0; k < setup.replicas; ++k) {
    endpoints.push_back(bus->endpoint("belief-" + std::to_string(k)));
    // A window of 64 steps, not the default 8: on a loaded machine one replica's thread can be
    // starved while the other carries the mission on; 8 steps behind it would (rightly) drop what
    // is too far ahead and catch up from a snapshot, and the counters below expect every step
    // consumed.
    auto* b =
        new BeliefService(*mission, BeliefOptions{k, 64, setup.step_timeout}, *endpoints.back());
    beliefs.push_back(b);
    nodes.emplace_back(b);
  }
  endpoints.push_back(bus->endpoint("planner"));
  nodes.push_back(std::make_unique<PlannerService>(*mission, PlannerOptions{}, *endpoints.back()));
  endpoints.push_back(bus->endpoint("arbiter"));
  ArbiterOptions arbiter_options;
  arbiter_options.keep_history = true;  // commanded() is compared with the reference mission
  arbiter_options.step_timeout = setup.step_timeout;
  arbiter_options.seed = setup.seed;
  arbiter_options.scenario = sc.name;
  auto* arbiter = new ArbiterService(*mission, arbiter_options, *endpoints.back(), &log);
  nodes.emplace_back(arbiter);

  std::atomic<bool> stop{false};
  std::vector<int> codes(nodes.size(), -1);
  std::vector<std::thread> threads;
  RunLoopOptions loop;
  loop.idle_timeout = 30s;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    threads.emplace_back(
        [&, i] { codes[i] = run_node(*nodes[i], *endpoints[i], loop, nullptr, stop); });
  for (std::thread& t : threads) t.join();

  MissionRun run;
  run.outcome = world->outcome();
  run.steps = world->steps();
  run.executed = executed;
  run.commanded = arbiter->commanded();
  run.proposed = arbiter->proposed();
  run.summary = arbiter->summary();
  for (const BeliefService* b : beliefs) {
    run.belief_counters.push_back(b->counters());
    run.belief_updates.push_back(b->updates());
  }
  run.decision_log = log.str();
  run.exit_codes = codes;
  return run;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

void expect_same_as_run_mission(const GridScenario& sc,
                                const MissionSetup& setup,
                                sim::Policy policy) {
  const grid::GridModel model(sc.params);
  const sim::MissionResult ref = sim::run_mission(model, sc.mission, policy, setup.seed);
  const MissionRun run = run_distributed(sc, setup);
  SCOPED_TRACE(sc.name + " seed " + std::to_string(setup.seed));
  for (int code : run.exit_codes) EXPECT_EQ(code, 0);
  EXPECT_EQ(run.outcome, sim::to_string(ref.outcome));
  EXPECT_EQ(run.steps, ref.steps);
  ASSERT_EQ(run.commanded.size(), ref.steps_taken.size());
  for (std::size_t t = 0; t < ref.steps_taken.size(); ++t) {
    EXPECT_EQ(run.commanded[t], ref.steps_taken[t].taken) << "step " << t;
    EXPECT_EQ(run.proposed[t], static_cast<std::int32_t>(ref.steps_taken[t].proposed))
        << "step " << t;
    EXPECT_EQ(run.executed[t], ref.steps_taken[t].taken) << "step " << t;
  }
  EXPECT_EQ(run.summary.interventions, ref.interventions);
  EXPECT_EQ(run.summary.constraint_violations, ref.constraint_violations);
  EXPECT_EQ(run.summary.belief_safety_violations, ref.belief_safety_violations);
  EXPECT_EQ(run.summary.fallbacks, 0u);
  for (std::size_t k = 0; k < run.belief_counters.size(); ++k) {
    // b^0 … b^steps: one update per step plus the final positions' belief, nothing dropped.
    EXPECT_EQ(run.belief_updates[k], ref.steps + 1);
    EXPECT_EQ(run.belief_counters[k].accepted, (ref.steps + 1) * model.num_robots());
    EXPECT_EQ(run.belief_counters[k].malformed + run.belief_counters[k].duplicate +
                  run.belief_counters[k].out_of_order,
              0u);
  }
  const std::vector<std::string> lines = lines_of(run.decision_log);
  ASSERT_EQ(lines.size(), ref.steps + 2);  // header, one per step, end
  EXPECT_EQ(json_field(lines.front(), "event"), "start");
  EXPECT_EQ(json_field(lines.back(), "outcome"), sim::to_string(ref.outcome));
  EXPECT_EQ(json_field(lines.back(), "steps"), std::to_string(ref.steps));
  for (std::size_t t = 0; t < ref.steps; ++t)
    EXPECT_EQ(json_field(lines[t + 1], "command"), std::to_string(ref.steps_taken[t].taken));
}

TEST(ServicesMemory, FilteredMissionIsRunMissionsForSeveralSeeds) {
  const GridScenario sc = scenario("subt-12x12");
  for (std::uint64_t seed : {1u, 2u, 3u, 7u}) {
    MissionSetup setup;
    setup.seed = seed;
    expect_same_as_run_mission(sc, setup, sim::Policy::kFilter);
  }
}

TEST(ServicesMemory, TwoReplicasAgreeAndTheMissionIsUnchanged) {
  MissionSetup setup;
  setup.seed = 4;
  setup.replicas = 2;
  expect_same_as_run_mission(scenario("subt-12x12"), setup, sim::Policy::kFilter);
}

TEST(ServicesMemory, SeveralCarriersFilterAndPerAgentSynthesis) {
  const GridScenario sc = scenario("subt-two-segways");
  MissionSetup setup;
  setup.seed = 5;
  expect_same_as_run_mission(sc, setup, sim::Policy::kFilter);
  setup.algorithm = Algorithm::kPerAgent;
  expect_same_as_run_mission(sc, setup, sim::Policy::kSynthesize);
}

TEST(ServicesMemory, GreedySynthesisWithOneCarrier) {
  MissionSetup setup;
  setup.seed = 2;
  setup.algorithm = Algorithm::kGreedy;
  expect_same_as_run_mission(scenario("subt-12x12"), setup, sim::Policy::kSynthesize);
}

TEST(ServicesMemory, GreedyWithSeveralCarriersIsRefused) {
  const GridScenario sc = scenario("subt-two-segways");
  EXPECT_THROW((void)testing::grid_mission(sc, Algorithm::kGreedy), std::invalid_argument);
}

// Drives one replica directly: what it publishes, what it counts.
class BeliefReplica : public ::testing::Test {
 protected:
  BeliefReplica()
      : sc_(scenario("subt-12x12")),
        mission_(testing::grid_mission(sc_)),
        model_(mission_->grid()),
        bus_(transport::MemoryBus::create()),
        feed_(bus_->endpoint("feed")),
        replica_endpoint_(bus_->endpoint("belief-0")),
        replica_(*mission_, BeliefOptions{0, 8, 5000ms}, *replica_endpoint_) {
    feed_->subscribe(transport::Topic::kBelief);
    sim::GridTruth truth(model_, 3);
    world_ = truth.world();
    positions_ = truth.positions();
    z0_ = truth.sense();
    z1_ = truth.sense();
  }
  transport::ObservationMsg observation(std::uint32_t step,
                                        std::uint32_t agent,
                                        const grid::GridObservation& z) {
    return to_observation(to_sensing(*mission_, step, agent, z.robots[agent]));
  }
  void publish_all(std::uint32_t step, const grid::GridObservation& z) {
    for (std::uint32_t i = 0; i < model_.num_robots(); ++i) feed_->publish(observation(step, i, z));
  }
  void poll() { replica_.poll(Clock::now()); }

  GridScenario sc_;
  std::unique_ptr<sim::GridMissionModel> mission_;
  const grid::GridModel& model_;
  std::shared_ptr<transport::MemoryBus> bus_;
  std::unique_ptr<transport::MemoryTransport> feed_;
  std::unique_ptr<transport::MemoryTransport> replica_endpoint_;
  BeliefService replica_;
  grid::GridWorld world_;
  std::vector<grid::Cell> positions_;
  grid::GridObservation z0_, z1_;
};

TEST_F(BeliefReplica, NeverConsumesHalfAStep) {
  feed_->publish(observation(0, 0, z0_));
  feed_->publish(observation(0, 1, z0_));
  poll();
  EXPECT_EQ(replica_.updates(), 0u);
  EXPECT_TRUE(feed_->take<transport::BeliefMsg>().empty());
  feed_->publish(observation(0, 2, z0_));
  poll();
  ASSERT_EQ(replica_.updates(), 1u);
  const auto beliefs = feed_->take<transport::BeliefMsg>();
  ASSERT_EQ(beliefs.size(), 1u);
  EXPECT_EQ(beliefs[0].step, 0u);
  EXPECT_EQ(beliefs[0].last_command, -1);
  // b^0 is run_mission's: the initial belief updated with z^0 under "all stay".
  const auto expected = model_.update(model_.initial_belief(), 0, z0_);
  ASSERT_TRUE(expected);
  EXPECT_EQ(beliefs[0].values, testing::values_of(*expected));
  // Step 1 needs the command of step 0 as well as every observation.
  publish_all(1, z1_);
  poll();
  EXPECT_EQ(replica_.updates(), 1u);
  feed_->publish(stay_command(0));
  poll();
  EXPECT_EQ(replica_.updates(), 2u);
  const auto next = feed_->take<transport::BeliefMsg>();
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].step, 1u);
  EXPECT_EQ(next[0].last_command, 0);
}

TEST_F(BeliefReplica, BadObservationsAreDroppedAndCountedOnce) {
  transport::ObservationMsg wrong_agent = observation(0, 0, z0_);
  wrong_agent.agent = 7;  // valid for the transport (< 16 robots), not for this scenario
  transport::ObservationMsg off_grid = observation(0, 1, z0_);
  off_grid.position_reading =
      100000 % 65536;  // the transport allows < 65536; the 12×12 grid does not
  feed_->publish(wrong_agent);
  feed_->publish(off_grid);
  feed_->publish(observation(0, 0, z0_));
  feed_->publish(observation(0, 0, z0_));   // duplicate of a held observation
  feed_->publish(observation(40, 1, z0_));  // far beyond the window: out of order
  poll();
  EXPECT_EQ(replica_.counters().malformed, 2u);
  EXPECT_EQ(replica_.counters().duplicate, 1u);
  EXPECT_EQ(replica_.counters().out_of_order, 1u);
  EXPECT_EQ(replica_.counters().accepted, 1u);
  EXPECT_EQ(replica_.updates(), 0u);
  feed_->publish(observation(0, 1, z0_));
  feed_->publish(observation(0, 2, z0_));
  poll();
  EXPECT_EQ(replica_.updates(), 1u);
  // A repeat of a consumed step is a duplicate, counted once, and changes nothing.
  const std::vector<double> before = replica_.belief()->values();
  publish_all(0, z0_);
  poll();
  EXPECT_EQ(replica_.counters().duplicate, 1u + model_.num_robots());
  EXPECT_EQ(replica_.counters().accepted, model_.num_robots());
  EXPECT_EQ(replica_.updates(), 1u);
  EXPECT_EQ(replica_.belief()->values(), before);
  EXPECT_EQ(feed_->take<transport::BeliefMsg>().size(), 1u);
}

TEST(ServicesMemory, LateObservationGetsTheFallbackWithItsReason) {
  GridScenario sc = scenario("subt-12x12");
  sc.mission.step_limit = 5;
  MissionSetup setup;
  setup.seed = 1;
  setup.step_timeout = 300ms;
  setup.skip_observations["flipper"] = {2};
  const MissionRun run = run_distributed(sc, setup);
  const auto mission = testing::grid_mission(sc);
  const grid::GridModel& model = mission->grid();
  const sim::MissionResult ref =
      sim::run_mission(model, sc.mission, sim::Policy::kFilter, setup.seed);
  ASSERT_GE(ref.steps, 3u) << "the reference mission must last past the skipped step";
  const std::size_t fallback = sc.mission.fallback.value_or(0);
  ASSERT_GE(run.commanded.size(), 3u);
  // Steps before the skip are run_mission's; from the skip on the belief cannot be formed (never
  // half a step), so every step is the fallback, and the mission ends on the step limit.
  EXPECT_EQ(run.commanded[0], ref.steps_taken[0].taken);
  EXPECT_EQ(run.commanded[1], ref.steps_taken[1].taken);
  for (std::size_t t = 2; t < run.commanded.size(); ++t)
    EXPECT_EQ(run.commanded[t], fallback) << "step " << t;
  EXPECT_EQ(run.summary.fallbacks, run.commanded.size() - 2);
  const std::vector<std::string> lines = lines_of(run.decision_log);
  ASSERT_GE(lines.size(), 4u);
  EXPECT_EQ(json_field(lines[3], "step"), "2");
  EXPECT_EQ(json_field(lines[3], "fallback"), "true");
  const std::string reason = json_field(lines[3], "reason").value_or("");
  EXPECT_NE(reason.find("late: the belief"), std::string::npos) << reason;
  EXPECT_EQ(json_field(lines[2], "fallback"), "false");
  if (run.outcome == "timeout") {
    EXPECT_EQ(run.steps, 5u);
  }
  // Node order: world, agents, replica, planner, arbiter. The replica could never form the step
  // and says so in its exit code; everybody else finished their job.
  const std::size_t replica = 1 + model.num_robots();
  for (std::size_t i = 0; i < run.exit_codes.size(); ++i)
    EXPECT_EQ(run.exit_codes[i], i == replica ? 1 : 0) << i;
}

TEST(ServicesMemory, ReplicasThatDisagreeGetTheFallback) {
  const GridScenario sc = scenario("subt-12x12");
  const grid::GridModel model(sc.params);
  auto bus = transport::MemoryBus::create();
  auto feed = bus->endpoint("feed");
  feed->subscribe(transport::Topic::kCommand);
  auto endpoint = bus->endpoint("arbiter");
  std::ostringstream log;
  const auto mission = testing::grid_mission(sc);
  ArbiterService arbiter(*mission, ArbiterOptions{}, *endpoint, &log);
  const grid::GridBelief b0 = model.initial_belief();
  grid::GridBelief other = b0;
  other.habitable[0] = 0.25;  // one value differs: a replica that diverged
  feed->publish(testing::clock_step(mission->identity(), 0));
  feed->publish(make_belief_msg(*mission, *sim::GridMissionModel::wrap(b0), 0, -1, 0));
  feed->publish(make_belief_msg(*mission, *sim::GridMissionModel::wrap(other), 0, -1, 1));
  feed->publish(transport::ProposalMsg{.step = 0, .joint_action = 7, .source = "test"});
  arbiter.poll(Clock::now());
  const auto commands = feed->take<transport::CommandMsg>();
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_TRUE(commands[0].fallback);
  EXPECT_EQ(commands[0].joint_action, sc.mission.fallback.value_or(0));
  EXPECT_NE(commands[0].reason.find("replicas disagree"), std::string::npos) << commands[0].reason;
  EXPECT_EQ(commands[0].proposed, 7);
  // Latched: the next step gets the fallback too, even with agreeing inputs (fail closed).
  feed->publish(testing::clock_step(mission->identity(), 1));
  feed->publish(make_belief_msg(*mission, *sim::GridMissionModel::wrap(b0), 1, 0, 0));
  feed->publish(transport::ProposalMsg{.step = 1, .joint_action = 7, .source = "test"});
  arbiter.poll(Clock::now());
  const auto next = feed->take<transport::CommandMsg>();
  ASSERT_EQ(next.size(), 1u);
  EXPECT_TRUE(next[0].fallback);
  const std::vector<std::string> lines = lines_of(log.str());
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(json_field(lines[1], "fallback"), "true");
  EXPECT_NE(json_field(lines[1], "reason").value_or("").find("inconsistent"), std::string::npos);
}

TEST(ServicesMemory, NoDecisionBeforeTheDeadlineWithoutAProposal) {
  const GridScenario sc = scenario("subt-12x12");
  const grid::GridModel model(sc.params);
  auto bus = transport::MemoryBus::create();
  auto feed = bus->endpoint("feed");
  feed->subscribe(transport::Topic::kCommand);
  auto endpoint = bus->endpoint("arbiter");
  ArbiterOptions o;
  o.step_timeout = 1000ms;
  const auto mission = testing::grid_mission(sc);
  ArbiterService arbiter(*mission, o, *endpoint, nullptr);
  const Clock::time_point t0 = Clock::now();
  feed->publish(testing::clock_step(mission->identity(), 0));
  feed->publish(make_belief_msg(*mission, *mission->prior(), 0, -1, 0));
  arbiter.poll(t0);
  arbiter.poll(t0 + 500ms);
  EXPECT_TRUE(feed->take<transport::CommandMsg>().empty());
  arbiter.poll(t0 + 1500ms);
  const auto commands = feed->take<transport::CommandMsg>();
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_TRUE(commands[0].fallback);
  EXPECT_EQ(commands[0].proposed, -1);
  EXPECT_NE(commands[0].reason.find("late: the proposal"), std::string::npos) << commands[0].reason;
}

}  // namespace
}  // namespace beliefguard::services

namespace beliefguard::services {
namespace {

// The world's end must reach everyone: it sends its end status (and the final sensing) again until
// the arbiter says it is done, and gives up waiting after end_handshake, saying so.
struct EndingWorld {
  GridScenario sc = scenario("subt-12x12");
  std::unique_ptr<sim::GridMissionModel> mission;
  std::shared_ptr<transport::MemoryBus> bus = transport::MemoryBus::create();
  std::unique_ptr<transport::Transport> world_end = bus->endpoint("world");
  std::unique_ptr<transport::Transport> peer = bus->endpoint("peer");
  std::unique_ptr<agents::WorldNode> world;
  std::vector<std::string> warnings;

  EndingWorld() {
    sc.mission.step_limit = 1;  // one step, then the end (timeout)
    agents::WorldOptions o;
    o.resend_period = 100ms;
    o.end_handshake = 1000ms;
    peer->subscribe(transport::Topic::kClock);
    mission = testing::grid_mission(sc);
    world = std::make_unique<agents::WorldNode>(*mission, o, *world_end);
    poll();  // nobody to wait for: step 0 opens
    for (std::uint32_t r = 0; r < mission->num_agents(); ++r)
      peer->publish(transport::ActuationMsg{
          .step = 0, .agent = r, .action = static_cast<std::uint32_t>(grid::Move::kStay)});
    poll();
  }
  void poll() {
    world->poll(Clock::now());
    for (const NodeEvent& e : world->events().take())
      if (e.level == EventLevel::kWarn) warnings.push_back(e.text);
  }
  std::size_t ends_heard() {
    std::size_t n = 0;
    for (const transport::ClockMsg& c : peer->take<transport::ClockMsg>())
      if (c.event == transport::ClockEvent::kEnd) ++n;
    return n;
  }
};

TEST(WorldEnd, TheEndIsSentAgainUntilTheArbiterIsDone) {
  EndingWorld w;
  ASSERT_EQ(w.world->outcome(), "timeout");
  std::size_t ends = w.ends_heard();
  EXPECT_EQ(ends, 1u);
  const auto until = Clock::now() + 350ms;
  while (Clock::now() < until) {
    w.poll();
    EXPECT_FALSE(w.world->done());
    std::this_thread::sleep_for(5ms);
  }
  ends += w.ends_heard();
  EXPECT_GE(ends, 2u) << "the end status goes out again every resend period";
  w.peer->publish(transport::write_status({"arbiter", std::nullopt, transport::ArbiterDone{}}));
  w.poll();
  EXPECT_TRUE(w.world->done());
  EXPECT_TRUE(w.warnings.empty());
}

TEST(WorldEnd, WithoutWordFromTheArbiterTheWorldStopsAfterTheHandshakeAndSaysSo) {
  EndingWorld w;
  const auto start = Clock::now();
  while (!w.world->done() && Clock::now() - start < 5s) {
    w.poll();
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(w.world->done());
  EXPECT_GE(Clock::now() - start, 900ms);
  ASSERT_EQ(w.warnings.size(), 1u);
  EXPECT_NE(w.warnings[0].find("did not announce it was done"), std::string::npos) << w.warnings[0];
}

// The transport leaves an actuation's action to the receiver: the world drops one that is not a
// grid move.
TEST(WorldActuations, AnActionThatIsNotAMoveIsDroppedAsMalformed) {
  const GridScenario sc = scenario("subt-12x12");
  const auto mission = testing::grid_mission(sc);
  const grid::GridModel& model = mission->grid();
  auto bus = transport::MemoryBus::create();
  auto world_end = bus->endpoint("world");
  auto peer = bus->endpoint("peer");
  agents::WorldNode world(*mission, agents::WorldOptions{}, *world_end);
  world.poll(Clock::now());  // nobody to wait for: step 0 opens
  peer->publish(transport::ActuationMsg{.step = 0, .agent = 0, .action = grid::kNumMoves});
  world.poll(Clock::now());
  EXPECT_EQ(world.counters().malformed, 1u);
  EXPECT_EQ(world.counters().accepted, 0u);
  std::vector<std::string> warnings;
  for (const NodeEvent& e : world.events().take())
    if (e.level == EventLevel::kWarn) warnings.push_back(e.text);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("local action 5: no such agent or action"), std::string::npos)
      << warnings[0];
  for (std::uint32_t r = 0; r < model.num_robots(); ++r)
    peer->publish(transport::ActuationMsg{
        .step = 0, .agent = r, .action = static_cast<std::uint32_t>(grid::Move::kStay)});
  world.poll(Clock::now());
  EXPECT_EQ(world.counters().accepted, model.num_robots());
  EXPECT_EQ(world.steps(), 1u) << "the valid actuations complete the step";
}

// A restarted robot's old process may still have an actuation under way: the world opens the step
// again to the new incarnation and takes the step's actuation from it alone; a late heartbeat of
// the old process changes nothing.
TEST(WorldActuations, TheOpenStepIsOpenedAgainToARestartedAgentAndTakenFromItAlone) {
  const GridScenario sc = scenario("subt-12x12");
  const auto mission = testing::grid_mission(sc);
  const std::uint32_t robots = static_cast<std::uint32_t>(mission->grid().num_robots());
  auto bus = transport::MemoryBus::create();
  auto world_end = bus->endpoint("world");
  auto peer = bus->endpoint("peer");
  peer->subscribe(transport::Topic::kClock);
  auto heartbeat = [&](std::uint32_t robot, std::uint64_t incarnation,
                       transport::HeartbeatState state = transport::HeartbeatState::kAlive) {
    peer->publish(transport::HeartbeatMsg{
        mission->identity(), "agent-" + sc.params.robots[robot].name, state, incarnation});
  };
  auto actuation = [&](std::uint32_t step, std::uint32_t robot, std::uint64_t incarnation) {
    peer->publish(transport::ActuationMsg{.step = step,
                                          .agent = robot,
                                          .action = static_cast<std::uint32_t>(grid::Move::kStay),
                                          .incarnation = incarnation});
  };
  auto opened = [&] {
    std::vector<std::pair<std::uint32_t, std::vector<std::uint64_t>>> out;
    for (const auto& c : peer->take<transport::ClockMsg>())
      if (c.event == transport::ClockEvent::kStep) out.emplace_back(c.step, c.agent_incarnations);
    return out;
  };
  agents::WorldNode world(*mission, agents::WorldOptions{}, *world_end);
  std::vector<std::uint64_t> incarnations;
  for (std::uint32_t r = 0; r < robots; ++r) {
    incarnations.push_back(0x10 + r);
    heartbeat(r, incarnations.back());
  }
  world.poll(Clock::now());  // nobody to wait for: step 0 opens, to the incarnations heard
  using Opened = std::vector<std::pair<std::uint32_t, std::vector<std::uint64_t>>>;
  EXPECT_EQ(opened(), (Opened{{0, incarnations}}));
  // Robot 0 restarts: step 0 is opened again, to the new process, once it says it is alive (the
  // arbiter takes that heartbeat to bring a lost agent back).
  heartbeat(0, 0x20, transport::HeartbeatState::kReady);
  world.poll(Clock::now());
  EXPECT_TRUE(opened().empty());
  heartbeat(0, 0x20);
  world.poll(Clock::now());
  incarnations[0] = 0x20;
  EXPECT_EQ(opened(), (Opened{{0, incarnations}}));
  actuation(0, 0, 0x10);  // the old process's, still under way
  world.poll(Clock::now());
  EXPECT_EQ(world.counters().superseded, 1u);
  EXPECT_EQ(world.counters().accepted, 0u);
  heartbeat(0, 0x10);  // its last heartbeat, late
  world.poll(Clock::now());
  EXPECT_TRUE(opened().empty()) << "a replaced incarnation is never taken again";
  for (std::uint32_t r = 0; r < robots; ++r) actuation(0, r, incarnations[r]);
  world.poll(Clock::now());
  EXPECT_EQ(world.counters().accepted, robots);
  EXPECT_EQ(world.counters().out_of_order, 0u);
  EXPECT_EQ(world.steps(), 1u);
  EXPECT_EQ(opened(), (Opened{{1, incarnations}}));
}

}  // namespace
}  // namespace beliefguard::services

namespace beliefguard::services {
namespace {

// The uav of subt-12x12 as an agent node on a memory bus of its own, and the world's end of the
// bus, which hears `heard`.
struct LoneAgent {
  explicit LoneAgent(transport::Topic heard, std::chrono::milliseconds observation_resend = 1000ms)
      : sc(scenario("subt-12x12")),
        mission(testing::grid_mission(sc)),
        model(mission->grid()),
        bus(transport::MemoryBus::create()),
        agent_end(bus->endpoint("agent-uav")),
        world(bus->endpoint("world")) {
    world->subscribe(heard);
    agents::AgentOptions o;
    o.name = "uav";
    o.observation_resend = observation_resend;
    agent = std::make_unique<agents::AgentNode>(*mission, o, *agent_end);
  }
  GridScenario sc;
  std::unique_ptr<sim::GridMissionModel> mission;
  const grid::GridModel& model;
  std::shared_ptr<transport::MemoryBus> bus;
  std::unique_ptr<transport::MemoryTransport> agent_end;
  std::unique_ptr<transport::MemoryTransport> world;
  std::unique_ptr<agents::AgentNode> agent;
};

// An agent sends an observation again until some replica announces the belief of its step: a step
// can close without its belief (a fallback needs none), and the first copy may have gone out before
// the replicas matched a restarted agent's writer.
TEST(AgentObservations, AreSentAgainUntilAReplicaFormedTheirStep) {
  LoneAgent a(transport::Topic::kObservation, 100ms);
  const auto& [sc, mission, model, bus, agent_end, world, agent_ptr] = a;
  agents::AgentNode& agent = *agent_ptr;
  const auto start = Clock::now();
  std::vector<grid::Cell> starts;
  for (const grid::RobotSpec& r : sc.params.robots) starts.push_back(r.start);
  std::mt19937_64 sensing(1);
  const grid::GridObservation z = model.sense(starts, grid::generate_world(sc.params, 1), sensing);
  for (std::uint32_t step = 0; step < 2; ++step)
    world->publish(to_sensing(*mission, step, 0, z.robots[0]));
  agent.poll(start);
  std::map<std::uint32_t, int> sent;
  for (const auto& m : world->take<transport::ObservationMsg>()) ++sent[m.step];
  EXPECT_EQ(sent, (std::map<std::uint32_t, int>{{0, 1}, {1, 1}}));
  agent.poll(start + 50ms);  // within the period: nothing again
  EXPECT_TRUE(world->take<transport::ObservationMsg>().empty());
  agent.poll(start + 150ms);  // no belief yet: both again
  sent.clear();
  for (const auto& m : world->take<transport::ObservationMsg>()) ++sent[m.step];
  EXPECT_EQ(sent, (std::map<std::uint32_t, int>{{0, 1}, {1, 1}}));
  // A replica formed b^0: only step 1's goes out again; once b^1 is there, nothing.
  world->publish(make_belief_msg(*mission, *mission->prior(), 0, -1, 1));
  agent.poll(start + 300ms);
  sent.clear();
  for (const auto& m : world->take<transport::ObservationMsg>()) ++sent[m.step];
  EXPECT_EQ(sent, (std::map<std::uint32_t, int>{{1, 1}}));
  world->publish(make_belief_msg(*mission, *mission->prior(), 1, 0, 0));
  agent.poll(start + 450ms);
  agent.poll(start + 600ms);
  EXPECT_TRUE(world->take<transport::ObservationMsg>().empty());
  EXPECT_EQ(agent.observations_resent(), 3u);
}

}  // namespace
}  // namespace beliefguard::services

namespace beliefguard::services {
namespace {

// A command's local_actions are what a robot node executes: one that disagrees with its joint
// action (in any robot's entry, or in length) is not executed, and the agent says which step and
// both.
TEST(AgentCommands, LocalActionsThatDisagreeWithTheJointActionAreNotExecuted) {
  LoneAgent a(transport::Topic::kActuation);
  const auto& [sc, mission, model, bus, agent_end, world, agent_ptr] = a;
  agents::AgentNode& agent = *agent_ptr;
  ASSERT_GE(model.num_robots(), 2u);
  std::vector<std::size_t> moves;
  for (std::size_t r = 0; r < model.num_robots(); ++r) moves.push_back((r + 1) % grid::kNumMoves);
  const std::size_t joint = mission->joint_action(moves);
  const std::vector<std::uint32_t> decoded = local_actions(*mission, joint);
  ASSERT_EQ(decoded[0], static_cast<std::uint32_t>(grid::Move::kNorth));
  world->publish(to_sensing(*mission, 0, 0, grid::RobotObservation{}));
  transport::ClockMsg open = testing::clock_step(mission->identity(), 0);
  open.agent_incarnations.assign(model.num_robots(), 0);
  open.agent_incarnations[agent.robot()] = agent.incarnation();
  world->publish(open);
  const auto now = Clock::now();
  agent.poll(now);

  auto command = [&](std::vector<std::uint32_t> local) {
    transport::CommandMsg c;
    c.step = 0;
    c.joint_action = static_cast<std::uint32_t>(joint);
    c.local_actions = std::move(local);
    return c;
  };
  std::vector<std::uint32_t> other_robot_wrong = decoded;
  // This robot's own entry still agrees.
  other_robot_wrong[1] = static_cast<std::uint32_t>((other_robot_wrong[1] + 1) % grid::kNumMoves);
  std::vector<std::uint32_t> too_short = decoded;
  too_short.pop_back();
  for (const auto& local : {other_robot_wrong, too_short}) {
    world->publish(command(local));
    agent.poll(now);
    EXPECT_TRUE(world->take<transport::ActuationMsg>().empty());
    std::vector<std::string> errors;
    for (const NodeEvent& e : agent.events().take())
      if (e.level == EventLevel::kError) errors.push_back(e.text);
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_NE(errors[0].find("step 0"), std::string::npos) << errors[0];
    EXPECT_NE(errors[0].find("joint action " + std::to_string(joint)), std::string::npos)
        << errors[0];
    EXPECT_NE(errors[0].find("not executed"), std::string::npos) << errors[0];
  }
  world->publish(command(decoded));
  agent.poll(now);
  const auto actuations = world->take<transport::ActuationMsg>();
  ASSERT_EQ(actuations.size(), 1u);
  EXPECT_EQ(actuations[0].action, decoded[0]);
  EXPECT_EQ(agent.actuations_published(), 1u);
}

// A restarted agent gets the closed steps' clock, sensing and commands from the history, the open
// step's sensing more than once among them (the world re-sent it while waiting): none of it names
// this incarnation, so it executes nothing until the world opens the step to it, then that step
// only, and a later step once that one is opened to it too and its observation went out.
TEST(AgentCommands, NoCommandOfAClosedStepIsExecutedWhateverTheHistoryReplays) {
  LoneAgent a(transport::Topic::kActuation);
  const auto& [sc, mission, model, bus, agent_end, world, agent_ptr] = a;
  agents::AgentNode& agent = *agent_ptr;
  auto clock = [&](std::uint32_t t, std::uint64_t uav) {
    transport::ClockMsg c = testing::clock_step(mission->identity(), t);
    c.agent_incarnations.assign(model.num_robots(), 7);
    c.agent_incarnations[agent.robot()] = uav;
    return c;
  };
  const std::uint64_t old = agent.incarnation() ^ 1;
  constexpr std::uint32_t kOpen = 5;
  for (std::uint32_t t = 0; t <= kOpen; ++t) {
    world->publish(clock(t, old));
    world->publish(to_sensing(*mission, t, 0, grid::RobotObservation{}));
    world->publish(testing::stay_command(t));
  }
  world->publish(to_sensing(*mission, kOpen, 0, grid::RobotObservation{}));
  const auto now = Clock::now();
  agent.poll(now);
  agent.poll(now + 2s);
  EXPECT_TRUE(world->take<transport::ActuationMsg>().empty());
  world->publish(clock(kOpen, agent.incarnation()));
  agent.poll(now + 2s);
  auto actuations = world->take<transport::ActuationMsg>();
  ASSERT_EQ(actuations.size(), 1u);
  EXPECT_EQ(actuations[0].step, kOpen);
  EXPECT_EQ(actuations[0].incarnation, agent.incarnation());
  EXPECT_EQ(agent.stale_commands(), kOpen);
  world->publish(testing::stay_command(kOpen + 1));
  agent.poll(now + 2s);
  EXPECT_TRUE(world->take<transport::ActuationMsg>().empty()) << "step 6 is not open yet";
  world->publish(clock(kOpen + 1, agent.incarnation()));
  agent.poll(now + 2s);
  EXPECT_TRUE(world->take<transport::ActuationMsg>().empty())
      << "step 6 is executed only once its observation went out";
  world->publish(to_sensing(*mission, kOpen + 1, 0, grid::RobotObservation{}));
  agent.poll(now + 2s);
  actuations = world->take<transport::ActuationMsg>();
  ASSERT_EQ(actuations.size(), 1u);
  EXPECT_EQ(actuations[0].step, kOpen + 1);
}

}  // namespace
}  // namespace beliefguard::services

namespace beliefguard::services {
namespace {

// A flat model's replica (a .pomdp here): b^0 is the prior, formed without observations; an
// observation index outside the agent's range is malformed, dropped and counted once; one the model
// says is impossible stops the replica, naming the step and every agent's observation.
class FlatReplica : public ::testing::Test {
 protected:
  FlatReplica()
      : mission_(load_mission(MissionFiles{"",
                                           testing::repo_path("tests/data/cli/det.pomdp"),
                                           testing::repo_path("tests/data/cli/det-safety.yaml"),
                                           5,
                                           {},
                                           {},
                                           {}})),
        bus_(transport::MemoryBus::create()),
        feed_(bus_->endpoint("feed")),
        replica_endpoint_(bus_->endpoint("belief-0")),
        replica_(*mission_, BeliefOptions{0, 8, 5000ms}, *replica_endpoint_) {
    feed_->subscribe(transport::Topic::kBelief);
    feed_->subscribe(transport::Topic::kStatus);
  }
  transport::ObservationMsg observation(std::uint32_t step, std::uint32_t index) {
    return to_observation(to_sensing(*mission_, step, 0, sim::LocalObservation{index}));
  }
  transport::CommandMsg command(std::uint32_t step, std::uint32_t joint) {
    transport::CommandMsg c = stay_command(step);
    c.joint_action = joint;
    return c;
  }
  std::vector<std::string> errors() {
    std::vector<std::string> out;
    for (const NodeEvent& e : replica_.events().take())
      if (e.level == EventLevel::kError) out.push_back(e.text);
    return out;
  }
  void poll() { replica_.poll(Clock::now()); }

  std::unique_ptr<sim::MissionModel> mission_;
  std::shared_ptr<transport::MemoryBus> bus_;
  std::unique_ptr<transport::MemoryTransport> feed_;
  std::unique_ptr<transport::MemoryTransport> replica_endpoint_;
  BeliefService replica_;
};

TEST_F(FlatReplica, TheFirstBeliefIsThePriorAndAnIndexOutOfRangeIsMalformed) {
  feed_->publish(testing::clock_step(mission_->identity(), 0));
  poll();
  const auto b0 = feed_->take<transport::BeliefMsg>();
  ASSERT_EQ(b0.size(), 1u);
  EXPECT_EQ(b0[0].step, 0u);
  EXPECT_EQ(b0[0].values, (std::vector<double>{1.0, 0.0}));  // start: red
  EXPECT_EQ(b0[0].cells, 0u);
  EXPECT_EQ(b0[0].mission, mission_->identity());
  feed_->publish(observation(1, 2));  // det has two observations: see-red (0), see-blue (1)
  feed_->publish(command(0, 0));      // look
  poll();
  EXPECT_EQ(replica_.counters().malformed, 1u);
  EXPECT_EQ(replica_.updates(), 1u);
  feed_->publish(observation(1, 0));  // see-red: the lamp is red
  poll();
  EXPECT_EQ(replica_.updates(), 2u);
  EXPECT_EQ(replica_.counters().malformed, 1u);  // counted once
  EXPECT_EQ(replica_.belief()->values(), (std::vector<double>{1.0, 0.0}));
}

TEST_F(FlatReplica, AnImpossibleObservationStopsTheReplicaNamingTheStepAndTheAgents) {
  feed_->publish(testing::clock_step(mission_->identity(), 0));
  poll();
  (void)feed_->take<transport::BeliefMsg>();
  feed_->publish(command(0, 0));      // look at a red lamp …
  feed_->publish(observation(1, 1));  // … and see blue: impossible
  poll();
  EXPECT_TRUE(feed_->take<transport::BeliefMsg>().empty())
      << "no belief is formed from an impossible observation";
  const std::vector<std::string> e = errors();
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NE(e[0].find("step 1"), std::string::npos) << e[0];
  EXPECT_NE(e[0].find("agents 0 1"), std::string::npos) << e[0];
  EXPECT_NE(e[0].find("fail closed"), std::string::npos) << e[0];
  EXPECT_EQ(replica_.exit_code(), 1);
  // Fail closed: later inputs form nothing.
  feed_->publish(command(1, 0));
  feed_->publish(observation(2, 0));
  poll();
  EXPECT_TRUE(feed_->take<transport::BeliefMsg>().empty());
  EXPECT_EQ(replica_.updates(), 1u);
}

}  // namespace
}  // namespace beliefguard::services
