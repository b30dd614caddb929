// Faults of the distributed mission (issue 5): a dead agent, a crashed arbiter, an unsafe planner
// and a misbehaving participant. First every service in one process over the in-memory transport
// (the faults at exact points); then real processes through `beliefguard run --fault` over DDS.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <variant>
#include <vector>

#include "agent_node.hpp"
#include "arbiter_service.hpp"
#include "belief_service.hpp"
#include "beliefguard/config/mission_loader.hpp"
#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/transport/memory_transport.hpp"
#include "decision_log.hpp"
#include "json_field.hpp"
#include "mission_codec.hpp"
#include "mission_fixture.hpp"
#include "planner_service.hpp"
#include "world_node.hpp"

#ifdef BELIEFGUARD_FAULTS_WITH_DDS

#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "beliefguard/grid/nominal_planner.hpp"
#include "cli_runner.hpp"
#endif

namespace beliefguard::services {
namespace {

using namespace std::chrono_literals;
using testing::json_field;

const std::filesystem::path kScenarios =
    std::filesystem::path(BELIEFGUARD_SOURCE_DIR) / "deploy" / "scenarios";

GridScenario scenario(const std::string& name) {
  return load_scenario((kScenarios / (name + ".yaml")).string());
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

bool is_decision(const std::string& line) { return json_field(line, "command").has_value(); }

/// A node that dies (stops polling, like kill -9: no goodbye, no more heartbeats) right after the
/// poll in which `dies` first holds.
class Mortal final : public Node {
 public:
  Mortal(std::unique_ptr<Node> inner, std::function<bool()> dies)
      : inner_(std::move(inner)), dies_(std::move(dies)) {}
  void poll(Clock::time_point now) override {
    if (dead_) return;
    inner_->poll(now);
    for (NodeEvent& e : inner_->events().take()) events_.warn(std::move(e.text));
    progressed(inner_->last_progress());
    if (dies_ && dies_()) dead_ = true;
  }
  bool done() const override { return dead_ || inner_->done(); }
  int exit_code() const override { return dead_ ? 137 : inner_->exit_code(); }
  bool dead() const { return dead_; }
  Node& inner() { return *inner_; }

 private:
  std::unique_ptr<Node> inner_;
  std::function<bool()> dies_;
  std::atomic<bool> dead_{false};
};

/// A process's transport that "dies" just before it would publish the command (the arbiter:
/// between its log line and its command) or the actuation (an agent: before executing) of
/// `crash_step`: that sample and everything after never leave.
class CrashBeforeCommand final : public transport::Transport {
 public:
  CrashBeforeCommand(transport::Transport& inner, std::uint32_t crash_step)
      : inner_(inner), crash_step_(crash_step) {}
  void subscribe(transport::Topic t) override { inner_.subscribe(t); }
  std::string vendor() const override { return inner_.vendor(); }
  bool crashed() const { return crashed_; }

 protected:
  void write(transport::MessageRef m) override {
    std::visit([this](const auto* msg) { forward(*msg); }, m);
  }
  transport::Inboxes& inboxes() const override { return inboxes_of(inner_); }

 private:
  template <typename Msg>
  void forward(const Msg& m) {
    // The command (arbiter) or actuation (agent) of crash_step is the first sample lost; sensing,
    // beliefs and proposals are not this process's to lose.
    if constexpr (std::is_same_v<Msg, transport::CommandMsg> ||
                  std::is_same_v<Msg, transport::ActuationMsg>) {
      if (m.step == crash_step_) crashed_ = true;
    }
    constexpr bool kAlwaysLeaves = std::is_same_v<Msg, transport::SensingMsg> ||
                                   std::is_same_v<Msg, transport::BeliefMsg> ||
                                   std::is_same_v<Msg, transport::ProposalMsg>;
    if (kAlwaysLeaves || !crashed_) inner_.publish(m);
  }

  transport::Transport& inner_;
  std::uint32_t crash_step_;
  std::atomic<bool> crashed_{false};
};

/// Every process of the mission on its own thread and memory endpoint; processes can die and be
/// started again. The memory bus has no transient-local history, so `replay` plays a late
/// joiner's catch-up: what the recorder saw of the world's status, the commands and the beliefs
/// goes out again (everybody else ignores repeats, which this also checks).
class Cluster {
 public:
  struct Proc {
    std::string name;
    std::unique_ptr<transport::Transport> endpoint;
    std::unique_ptr<transport::Transport> wrapper;  // optional decorator the node talks to
    std::unique_ptr<Node> node;
    std::thread thread;
    std::atomic<int> code{-1};
  };

  explicit Cluster(const GridScenario& sc)
      : sc_(sc),
        mission_(testing::grid_mission(sc)),
        bus_(transport::MemoryBus::create()),
        recorder_(bus_->endpoint("recorder")) {
    recorder_->subscribe(transport::Topic::kClock);
    recorder_->subscribe(transport::Topic::kCommand);
    recorder_->subscribe(transport::Topic::kBelief);
  }
  ~Cluster() {
    stop_.store(true);
    for (auto& p : procs_)
      if (p->thread.joinable()) p->thread.join();
  }

  const grid::GridModel& model() const { return mission_->grid(); }
  const sim::GridMissionModel& mission() const { return *mission_; }
  std::unique_ptr<transport::MemoryTransport> endpoint(const std::string& name) {
    return bus_->endpoint(name);
  }

  using Make = std::function<std::unique_ptr<Node>(transport::Transport&)>;
  using Wrap = std::function<std::unique_ptr<transport::Transport>(transport::Transport&)>;
  /// A new endpoint named `name`, optionally wrapped, the node made on it, and its thread.
  Proc& spawn(const std::string& name, const Make& make, const Wrap& wrap = nullptr) {
    auto p = std::make_unique<Proc>();
    p->name = name;
    p->endpoint = bus_->endpoint(name);
    if (wrap) p->wrapper = wrap(*p->endpoint);
    p->node = make(p->wrapper ? *p->wrapper : *p->endpoint);
    Proc* raw = p.get();
    procs_.push_back(std::move(p));
    raw->thread = std::thread([this, raw] {
      RunLoopOptions loop;
      loop.idle_timeout = 40s;
      raw->code =
          run_node(*raw->node, raw->wrapper ? *raw->wrapper : *raw->endpoint, loop, nullptr, stop_);
    });
    return *raw;
  }

  /// What the recorder saw so far (call often: it drains the recorder's inbox).
  void record() {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto& c : recorder_->take<transport::ClockMsg>()) world_clock_.push_back(c);
    for (auto& c : recorder_->take<transport::CommandMsg>()) commands_.push_back(c);
    for (auto& b : recorder_->take<transport::BeliefMsg>()) beliefs_.push_back(b);
  }
  void replay() {
    record();
    auto feed = bus_->endpoint("replay");
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& c : world_clock_) feed->publish(c);
    for (const auto& b : beliefs_) feed->publish(b);
    for (const auto& c : commands_) feed->publish(c);
  }
  std::vector<transport::CommandMsg> commands() {
    record();
    const std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }

  void join() {
    for (auto& p : procs_)
      if (p->thread.joinable()) p->thread.join();
  }
  const std::vector<std::unique_ptr<Proc>>& procs() const { return procs_; }

  /// Waits (recording) until `done` holds or `limit` passes; false on the limit.
  bool wait_for(const std::function<bool()>& done, std::chrono::milliseconds limit) {
    const auto deadline = Clock::now() + limit;
    while (!done()) {
      if (Clock::now() > deadline) return false;
      record();
      std::this_thread::sleep_for(5ms);
    }
    return true;
  }

 private:
  GridScenario sc_;
  std::unique_ptr<sim::GridMissionModel> mission_;
  std::shared_ptr<transport::MemoryBus> bus_;
  std::unique_ptr<transport::MemoryTransport> recorder_;
  std::atomic<bool> stop_{false};
  std::vector<std::unique_ptr<Proc>> procs_;
  std::mutex mutex_;
  std::vector<transport::ClockMsg> world_clock_;
  std::vector<transport::CommandMsg> commands_;
  std::vector<transport::BeliefMsg> beliefs_;
};

struct FaultSetup {
  std::uint64_t seed = 1;
  std::chrono::milliseconds step_timeout{30000};  // generous: only the faults may cause fallbacks
  std::chrono::milliseconds agent_lease{1000};
  std::uint32_t unsafe_every = 0;
};

agents::WorldOptions world_options(const grid::GridModel& model, const FaultSetup& s) {
  agents::WorldOptions o;
  o.seed = s.seed;
  for (const grid::RobotSpec& r : model.params().robots) o.expect.insert("agent-" + r.name);
  o.expect.insert("belief-0");
  o.expect.insert("planner");
  o.expect.insert("arbiter");
  o.idle_timeout = 30s;
  o.resend_period = 200ms;
  return o;
}

ArbiterOptions arbiter_options(const GridScenario& sc, const FaultSetup& s) {
  ArbiterOptions o;
  o.keep_history = true;  // commanded() is compared with the reference mission
  o.step_timeout = s.step_timeout;
  o.agent_lease = s.agent_lease;
  o.seed = s.seed;
  o.scenario = sc.name;
  return o;
}

PlannerOptions planner_options(const FaultSetup& s) {
  PlannerOptions o;
  o.resend_period = 100ms;
  o.unsafe_every = s.unsafe_every;
  return o;
}

// The processes that no test kills: world, one replica, planner.
struct Services {
  agents::WorldNode* world = nullptr;
  // The joint action the world executed at each step, in step order (its on_executed stream).
  std::shared_ptr<std::vector<std::size_t>> executed = std::make_shared<std::vector<std::size_t>>();
  BeliefService* belief = nullptr;
  PlannerService* planner = nullptr;
};

Services spawn_services(Cluster& c, const FaultSetup& s) {
  Services out;
  c.spawn("world", [&](transport::Transport& t) -> std::unique_ptr<Node> {
    agents::WorldOptions o = world_options(c.model(), s);
    o.on_executed = [executed = out.executed](std::uint32_t step, std::size_t joint_action) {
      EXPECT_EQ(step, executed->size()) << "executed out of step order";
      executed->push_back(joint_action);
    };
    auto n = std::make_unique<agents::WorldNode>(c.mission(), std::move(o), t);
    out.world = n.get();
    return n;
  });
  c.spawn("belief-0", [&](transport::Transport& t) -> std::unique_ptr<Node> {
    auto n = std::make_unique<BeliefService>(c.mission(), BeliefOptions{0, 8, 10s}, t);
    out.belief = n.get();
    return n;
  });
  c.spawn("planner", [&](transport::Transport& t) -> std::unique_ptr<Node> {
    auto n = std::make_unique<PlannerService>(c.mission(), planner_options(s), t);
    out.planner = n.get();
    return n;
  });
  return out;
}

agents::AgentNode* spawn_agent(Cluster& c,
                               const std::string& name,
                               const std::function<bool(agents::AgentNode&)>& dies = nullptr) {
  agents::AgentNode* agent = nullptr;
  c.spawn("agent-" + name, [&](transport::Transport& t) -> std::unique_ptr<Node> {
    agents::AgentOptions o;
    o.name = name;
    auto n = std::make_unique<agents::AgentNode>(c.mission(), o, t);
    agent = n.get();
    if (!dies) return n;
    return std::make_unique<Mortal>(std::move(n), [agent, dies] { return dies(*agent); });
  });
  return agent;
}

TEST(FaultsInProcess, DeadAgentGetsTheFallbackWithItsNameAndTheMissionResumesAfterItsRestart) {
  const GridScenario sc = scenario("subt-12x12");
  const FaultSetup setup;
  Cluster c(sc);
  const Services svc = spawn_services(c, setup);
  // The UAV dies right after executing step 2, before it sees step 3's sensing: step 3 cannot
  // have its observation, and the arbiter must not wait for the step deadline (30 s here).
  // The arbiter first, so it hears the agents from their first status on (no history in memory).
  std::ostringstream log;
  ArbiterService* arbiter = nullptr;
  c.spawn("arbiter", [&](transport::Transport& t) -> std::unique_ptr<Node> {
    auto n = std::make_unique<ArbiterService>(c.mission(), arbiter_options(sc, setup), t, &log);
    arbiter = n.get();
    return n;
  });
  constexpr std::uint32_t kDeath = 3;
  agents::AgentNode* uav = nullptr;
  for (const grid::RobotSpec& r : sc.params.robots) {
    if (r.name == "uav")
      uav = spawn_agent(c, r.name,
                        [](agents::AgentNode& a) { return a.actuations_published() >= kDeath; });
    else
      spawn_agent(c, r.name);
  }
  Mortal* mortal = nullptr;
  for (const auto& p : c.procs())
    if (p->name == "agent-uav") mortal = dynamic_cast<Mortal*>(p->node.get());
  ASSERT_NE(mortal, nullptr);
  ASSERT_TRUE(c.wait_for([&] { return mortal->dead(); }, 30s));
  const auto died = Clock::now();
  // Noticed within the lease (plus polling), not at the 30 s step deadline.
  ASSERT_TRUE(c.wait_for(
      [&] {
        for (const auto& cmd : c.commands())
          if (cmd.step == kDeath) return true;
        return false;
      },
      10s))
      << log.str();
  const auto noticed = Clock::now() - died;
  EXPECT_LT(noticed, setup.agent_lease + 2s)
      << "the loss must be noticed within the lease, not the step deadline";
  std::this_thread::sleep_for(500ms);  // dead for a while: still nothing but the fallback
  (void)uav;
  // Restart: a new process with the same name; it catches up from the (replayed) history.
  agents::AgentNode* restarted = spawn_agent(c, "uav");
  c.replay();
  c.join();

  const grid::GridModel& model = c.model();
  const sim::MissionResult ref =
      sim::run_mission(model, sc.mission, sim::Policy::kFilter, setup.seed);
  ASSERT_GT(ref.steps, kDeath + 2);
  EXPECT_NE(svc.world->outcome(), "aborted");
  EXPECT_FALSE(svc.world->outcome().empty());
  const std::vector<std::uint32_t>& commanded = arbiter->commanded();
  ASSERT_GT(commanded.size(), kDeath + 1);
  for (std::uint32_t t = 0; t < kDeath; ++t)
    EXPECT_EQ(commanded[t], ref.steps_taken[t].taken) << "step " << t;
  const std::size_t fallback = sc.mission.fallback.value_or(0);
  EXPECT_EQ(commanded[kDeath], fallback);
  // What the world executed is what the arbiter commanded, step for step (nothing executed twice,
  // no old command executed by the restarted agent).
  EXPECT_EQ((*svc.executed).size(), commanded.size());
  for (std::size_t t = 0; t < std::min(commanded.size(), (*svc.executed).size()); ++t)
    EXPECT_EQ((*svc.executed)[t], commanded[t]) << "step " << t;
  EXPECT_EQ(restarted->stale_commands(), kDeath)
      << "the restarted agent must drop the commands of closed steps";
  EXPECT_GT(restarted->actuations_published(), 0u);

  const std::vector<std::string> lines = lines_of(log.str());
  std::optional<std::size_t> lost, back, fallback_line;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto event = json_field(lines[i], "event");
    if (event == "agent_lost") {
      EXPECT_EQ(json_field(lines[i], "agent"), "uav");
      EXPECT_EQ(json_field(lines[i], "step"), std::to_string(kDeath));
      if (!lost) lost = i;
    } else if (event == "agent_back") {
      EXPECT_EQ(json_field(lines[i], "agent"), "uav");
      if (!back) back = i;
    } else if (is_decision(lines[i]) && json_field(lines[i], "step") == std::to_string(kDeath)) {
      fallback_line = i;
      EXPECT_EQ(json_field(lines[i], "fallback"), "true");
      const std::string reason = json_field(lines[i], "reason").value_or("");
      EXPECT_NE(reason.find("lost: agent uav"), std::string::npos) << reason;
    }
  }
  ASSERT_TRUE(lost && back && fallback_line);
  EXPECT_LT(*lost, *fallback_line);
  EXPECT_LT(*fallback_line, *back);
  // After the restart the mission is decided normally again.
  EXPECT_EQ(json_field(lines[*back + 1], "fallback"), "false") << lines[*back + 1];
  EXPECT_EQ(arbiter->summary().agents_lost, 1u);
  EXPECT_EQ(arbiter->summary().fallbacks, 1u);
  // Exit codes: the dead agent 137; everybody else (the restarted agent too) finished its job.
  for (const auto& p : c.procs()) EXPECT_EQ(p->code, p->node.get() == mortal ? 137 : 0) << p->name;
}

// The other way an agent dies: with its step's command received but not executed. No step can
// open without it, so nothing is decided while it is dead; its loss is logged; the restarted
// agent executes that command (the world still waits for it) and the mission is run_mission's.
TEST(FaultsInProcess, AgentKilledBeforeExecutingItsCommandIsLoggedAndTheRestartedOneExecutesIt) {
  const GridScenario sc = scenario("subt-12x12");
  const FaultSetup setup;
  Cluster c(sc);
  const Services svc = spawn_services(c, setup);
  std::ostringstream log;
  ArbiterService* arbiter = nullptr;
  c.spawn("arbiter", [&](transport::Transport& t) -> std::unique_ptr<Node> {
    auto n = std::make_unique<ArbiterService>(c.mission(), arbiter_options(sc, setup), t, &log);
    arbiter = n.get();
    return n;
  });
  constexpr std::uint32_t kDeath = 3;
  CrashBeforeCommand* crash = nullptr;
  Mortal* mortal = nullptr;
  for (const grid::RobotSpec& r : sc.params.robots) {
    if (r.name != "uav") {
      spawn_agent(c, r.name);
      continue;
    }
    c.spawn(
        "agent-uav",
        [&](transport::Transport& t) -> std::unique_ptr<Node> {
          agents::AgentOptions o;
          o.name = "uav";
          auto m = std::make_unique<Mortal>(std::make_unique<agents::AgentNode>(c.mission(), o, t),
                                            [&] { return crash->crashed(); });
          mortal = m.get();
          return m;
        },
        [&](transport::Transport& t) -> std::unique_ptr<transport::Transport> {
          auto w = std::make_unique<CrashBeforeCommand>(t, kDeath);
          crash = w.get();
          return w;
        });
  }
  ASSERT_TRUE(c.wait_for([&] { return mortal && mortal->dead(); }, 30s));
  ASSERT_TRUE(c.wait_for([&] { return arbiter->summary().agents_lost > 0; }, 10s)) << log.str();
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(arbiter->commanded().size(), kDeath + 1) << "no step can open while the agent is dead";
  agents::AgentNode* restarted = spawn_agent(c, "uav");
  c.replay();
  c.join();

  const sim::MissionResult ref =
      sim::run_mission(c.model(), sc.mission, sim::Policy::kFilter, setup.seed);
  EXPECT_EQ(svc.world->outcome(), sim::to_string(ref.outcome));
  EXPECT_EQ((*svc.executed).size(), ref.steps_taken.size()) << log.str();
  for (std::size_t t = 0; t < std::min(ref.steps_taken.size(), svc.executed->size()); ++t)
    ASSERT_EQ((*svc.executed)[t], ref.steps_taken[t].taken) << "step " << t << "\n" << log.str();
  EXPECT_EQ(arbiter->summary().fallbacks, 0u);
  EXPECT_EQ(restarted->stale_commands(), kDeath);  // steps 0..2 replayed, not executed; 3 executed
  std::size_t lost = 0, back = 0;
  for (const std::string& line : lines_of(log.str())) {
    if (json_field(line, "event") == "agent_lost") {
      ++lost;
      EXPECT_EQ(json_field(line, "agent"), "uav");
      EXPECT_EQ(json_field(line, "step"), std::to_string(kDeath + 1));
    }
    back += json_field(line, "event") == "agent_back" ? 1 : 0;
  }
  EXPECT_EQ(lost, 1u);
  EXPECT_EQ(back, 1u);
  for (const auto& p : c.procs()) EXPECT_EQ(p->code, p->node.get() == mortal ? 137 : 0) << p->name;
}

// kill -9 of the arbiter and its restart: after the step's command went out, or between its log
// line and its command. The restarted arbiter resumes from the log; the mission is run_mission's.
void arbiter_crash_resumes(bool between_log_and_command, std::uint64_t seed) {
  const GridScenario sc = scenario("subt-12x12");
  FaultSetup setup;
  setup.seed = seed;
  Cluster c(sc);
  const Services svc = spawn_services(c, setup);
  for (const grid::RobotSpec& r : sc.params.robots) spawn_agent(c, r.name);
  constexpr std::uint32_t kCrash = 4;
  std::ostringstream first_log;
  ArbiterService* first = nullptr;
  CrashBeforeCommand* crash = nullptr;
  Mortal* mortal = nullptr;
  c.spawn(
      "arbiter",
      [&](transport::Transport& t) -> std::unique_ptr<Node> {
        auto n = std::make_unique<ArbiterService>(c.mission(), arbiter_options(sc, setup), t,
                                                  &first_log);
        first = n.get();
        auto m = std::make_unique<Mortal>(std::move(n), [&] {
          return between_log_and_command ? crash->crashed() : first->summary().decisions > kCrash;
        });
        mortal = m.get();
        return m;
      },
      [&](transport::Transport& t) -> std::unique_ptr<transport::Transport> {
        if (!between_log_and_command) return nullptr;
        auto w = std::make_unique<CrashBeforeCommand>(t, kCrash);
        crash = w.get();
        return w;
      });
  ASSERT_TRUE(c.wait_for([&] { return mortal && mortal->dead(); }, 30s));
  std::this_thread::sleep_for(
      300ms);  // dead for a while: the planner keeps re-sending its proposal
  std::size_t sent_before_restart = 0;
  for (const transport::CommandMsg& cmd : c.commands())
    sent_before_restart += cmd.step == kCrash ? 1 : 0;
  EXPECT_EQ(sent_before_restart, between_log_and_command ? 0u : 1u);
  const std::string before = first_log.str();
  std::istringstream in(before);
  const DecisionLogState state =
      read_decision_log(in, "decisions.jsonl", c.model().joint_actions().size());
  ASSERT_EQ(state.decisions.size(), kCrash + 1)
      << "the line of step " << kCrash << " is written before its command";
  std::ostringstream second_log;
  ArbiterService* second = nullptr;
  c.spawn("arbiter", [&](transport::Transport& t) -> std::unique_ptr<Node> {
    auto n = std::make_unique<ArbiterService>(c.mission(), arbiter_options(sc, setup), t,
                                              &second_log, &state);
    second = n.get();
    return n;
  });
  c.replay();
  c.join();

  const sim::MissionResult ref =
      sim::run_mission(c.model(), sc.mission, sim::Policy::kFilter, setup.seed);
  ASSERT_GT(ref.steps, kCrash + 2);
  EXPECT_EQ(svc.world->outcome(), sim::to_string(ref.outcome));
  EXPECT_EQ((*svc.executed).size(), ref.steps_taken.size());
  for (std::size_t t = 0; t < std::min((*svc.executed).size(), ref.steps_taken.size()); ++t)
    EXPECT_EQ((*svc.executed)[t], ref.steps_taken[t].taken) << "step " << t;
  // The log: every step once, a resume line where the second arbiter took over, the end line.
  const std::vector<std::string> lines = lines_of(before + second_log.str());
  std::vector<std::string> decisions;
  std::size_t resumes = 0;
  for (const std::string& line : lines) {
    if (is_decision(line)) decisions.push_back(line);
    if (json_field(line, "event") == "resume") {
      ++resumes;
      EXPECT_EQ(json_field(line, "next_step"), std::to_string(kCrash + 1));
    }
  }
  EXPECT_EQ(resumes, 1u);
  ASSERT_EQ(decisions.size(), ref.steps_taken.size());
  for (std::size_t t = 0; t < decisions.size(); ++t) {
    EXPECT_EQ(json_field(decisions[t], "step"), std::to_string(t));
    EXPECT_EQ(json_field(decisions[t], "command"), std::to_string(ref.steps_taken[t].taken))
        << "step " << t;
    EXPECT_EQ(json_field(decisions[t], "fallback"), "false") << "step " << t;
  }
  EXPECT_EQ(json_field(lines.back(), "event"), "end");
  // The second arbiter's counters cover the whole mission.
  EXPECT_EQ(second->summary().decisions, ref.steps);
  EXPECT_EQ(second->summary().interventions, ref.interventions);
  EXPECT_EQ(second->summary().constraint_violations, ref.constraint_violations);
  EXPECT_EQ(second->summary().belief_safety_violations, ref.belief_safety_violations);
  EXPECT_EQ(second->summary().fallbacks, 0u);
  // No command without its logged check: every command that went out is its step's logged one.
  std::size_t crash_step_commands = 0;
  for (const transport::CommandMsg& cmd : c.commands()) {
    ASSERT_LT(cmd.step, decisions.size());
    EXPECT_EQ(json_field(decisions[cmd.step], "command"), std::to_string(cmd.joint_action))
        << "step " << cmd.step;
    // Re-sent from the log or not, a command carries the mission and what each robot executes.
    EXPECT_EQ(cmd.mission, c.mission().identity()) << "step " << cmd.step;
    EXPECT_EQ(cmd.local_actions, local_actions(c.mission(), cmd.joint_action))
        << "step " << cmd.step;
    crash_step_commands += cmd.step == kCrash ? 1 : 0;
  }
  // The resumed arbiter sent the crash step's command again (the one the agents then executed).
  EXPECT_GT(crash_step_commands, sent_before_restart);
  for (const auto& p : c.procs()) EXPECT_EQ(p->code, p->node.get() == mortal ? 137 : 0) << p->name;
}

TEST(FaultsInProcess, ArbiterKilledAfterACommandResumesFromTheLog) {
  arbiter_crash_resumes(false, 2);
}
TEST(FaultsInProcess, ArbiterKilledBetweenLogLineAndCommandResumesFromTheLog) {
  arbiter_crash_resumes(true, 3);
}

TEST(FaultsInProcess, UnsafeProposalsAreEveryOneReplacedAndLogged) {
  GridScenario sc = scenario("subt-12x12");
  sc.mission.step_limit = 40;
  FaultSetup setup;
  setup.seed = 1;
  setup.unsafe_every = 2;
  Cluster c(sc);
  const Services svc = spawn_services(c, setup);
  for (const grid::RobotSpec& r : sc.params.robots) spawn_agent(c, r.name);
  std::ostringstream log;
  ArbiterService* arbiter = nullptr;
  c.spawn("arbiter", [&](transport::Transport& t) -> std::unique_ptr<Node> {
    auto n = std::make_unique<ArbiterService>(c.mission(), arbiter_options(sc, setup), t, &log);
    arbiter = n.get();
    return n;
  });
  c.join();
  ASSERT_FALSE(svc.world->outcome().empty());
  EXPECT_NE(svc.world->outcome(), "aborted");
  std::uint64_t unsafe = 0;
  for (const std::string& line : lines_of(log.str())) {
    if (!is_decision(line)) continue;
    EXPECT_EQ(json_field(line, "fallback"), "false") << line;
    EXPECT_EQ(json_field(line, "constraint_violation"), "false") << line;
    if (json_field(line, "source") != "unsafe-planner") continue;
    ++unsafe;
    EXPECT_EQ(std::stoul(json_field(line, "step").value_or("1")) % 2, 0u)
        << "only every 2nd step: " << line;
    EXPECT_EQ(json_field(line, "proposal_admissible"), "false") << line;
    EXPECT_EQ(json_field(line, "filtered"), "true") << line;
    EXPECT_NE(json_field(line, "command"), json_field(line, "proposed")) << line;
    if (json_field(line, "feasible") == "true") {
      // Algorithm 3 replaced it with an admissible action, and says so.
      EXPECT_NE(json_field(line, "reason").value_or("").find("nominal rejected"), std::string::npos)
          << line;
    }
  }
  EXPECT_GT(unsafe, 3u) << "the planner must have proposed unsafe actions";
  EXPECT_EQ(unsafe, svc.planner->unsafe_commanded());
  EXPECT_LE(svc.planner->unsafe_proposals(), unsafe + 1);  // + the final belief's, never decided
  EXPECT_EQ(arbiter->summary().constraint_violations, 0u);
  EXPECT_GE(arbiter->summary().interventions, unsafe);
  for (const auto& p : c.procs()) EXPECT_EQ(p->code, 0) << p->name;
}

TEST(FaultsInProcess, DecisionLogReadBackChecksEveryLine) {
  const std::string start =
      R"({"event":"start","scenario":"s","mission":"00000000000000aa","seed":3,"algorithm":"filter","lookahead":"predicted","alpha":0.5})";
  const std::string d0 =
      R"({"step":0,"proposed":7,"source":"p","command":5,"moves":[],"fallback":false,"filtered":true,"feasible":true,)"
      R"("proposal_admissible":false,"constraint_violation":false,"h":[0.1],"h_min":0.1,"margin":0.25,"reason":"r",)"
      R"("belief_replica":0,"belief_digest":"00000000000000ff","digests":{}})";
  const std::string d1 =
      R"({"step":1,"proposed":null,"source":null,"command":0,"moves":[],"fallback":true,"filtered":true,)"
      R"("feasible":null,"reason":"inconsistent: x","cause":"inconsistent","belief_digest":null,"digests":{}})";
  std::istringstream good(start + "\n" + d0 + "\n" +
                          R"({"event":"agent_lost","agent":"uav","step":1})" + "\n" + d1 + "\n");
  const DecisionLogState s = read_decision_log(good, "log", 125);
  ASSERT_EQ(s.decisions.size(), 2u);
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.decisions[0].command.joint_action, 5u);
  EXPECT_EQ(s.decisions[0].command.proposed, 7);
  EXPECT_DOUBLE_EQ(s.decisions[0].command.margin, 0.25);
  EXPECT_EQ(s.decisions[0].belief_digest, 0xffu);
  EXPECT_TRUE(s.decisions[1].command.fallback);
  EXPECT_EQ(s.decisions[1].command.proposed, -1);
  EXPECT_FALSE(s.decisions[1].belief_digest);
  EXPECT_EQ(s.agents_lost, 1u);
  auto error_of = [](const std::string& text) {
    std::istringstream in(text);
    try {
      (void)read_decision_log(in, "log", 125);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(
      error_of(start + "\n" + d1 + "\n").find("log:2: error: step 1 where step 0 was expected"),
      std::string::npos);
  EXPECT_NE(error_of(d0 + "\n").find("log:1: error: the start line must come first"),
            std::string::npos);
  EXPECT_NE(error_of(start + "\nnot json\n").find("log:2: error: not a JSON line"),
            std::string::npos);
  std::string big = d0;
  big.replace(big.find("\"command\":5"), 11, "\"command\":500");
  EXPECT_NE(error_of(start + "\n" + big + "\n").find("joint action 500 out of range"),
            std::string::npos);
  std::string no_cause = d1;
  no_cause.replace(no_cause.find(R"("cause":"inconsistent",)"), 23, "");
  EXPECT_NE(error_of(start + "\n" + d0 + "\n" + no_cause + "\n")
                .find("log:3: error: a fallback without a \"cause\""),
            std::string::npos);
  EXPECT_EQ(complete_prefix("a\nb\npartial"), 4u);
  EXPECT_EQ(complete_prefix("a\n"), 2u);
  EXPECT_EQ(complete_prefix("partial"), 0u);
  // A log of another mission is refused, not silently continued.
  const GridScenario sc = scenario("subt-12x12");
  const auto mission = testing::grid_mission(sc);
  auto bus = transport::MemoryBus::create();
  auto endpoint = bus->endpoint("arbiter");
  ArbiterOptions o;
  o.scenario = "s";
  o.seed = 4;
  std::ostringstream out;
  EXPECT_THROW(ArbiterService(*mission, o, *endpoint, &out, &s), std::invalid_argument);
}

// A resumed arbiter restores its fail-closed latch from the logged cause, whatever the reason's
// text says.
TEST(FaultsInProcess, ResumedLatchComesFromTheLoggedCause) {
  const GridScenario sc = scenario("subt-12x12");
  const auto mission = testing::grid_mission(sc);
  auto resumed_with = [&](FallbackCause cause, const std::string& reason) {
    DecisionLogState s;
    s.scenario = "s";
    s.mission = transport::hex_digest(mission->identity());
    s.seed = 4;
    s.algorithm = to_string(mission->algorithm());
    s.lookahead = to_string(mission->lookahead());
    LoggedDecision d;
    d.command.step = 0;
    d.command.fallback = true;
    d.command.filtered = true;
    d.command.reason = reason;
    d.cause = cause;
    s.decisions.push_back(d);
    auto bus = transport::MemoryBus::create();
    auto endpoint = bus->endpoint("arbiter");
    ArbiterOptions o;
    o.scenario = "s";
    o.seed = 4;
    std::ostringstream log;
    ArbiterService arbiter(*mission, o, *endpoint, &log, &s);
    std::string events;
    for (const NodeEvent& e : arbiter.events().take()) events += e.text + "\n";
    EXPECT_NE(log.str().find(R"("event":"resume")"), std::string::npos) << log.str();
    return events;
  };
  EXPECT_NE(resumed_with(FallbackCause::kInconsistent, "replicas disagreed")
                .find("(latched: replicas disagreed)"),
            std::string::npos);
  EXPECT_NE(
      resumed_with(FallbackCause::kArbiterClash, "two arbiters").find("(latched: two arbiters)"),
      std::string::npos);
  // The old prefix test would have latched on this one; the cause says it was only late.
  EXPECT_EQ(resumed_with(FallbackCause::kLate, "inconsistent-looking: late input").find("latched"),
            std::string::npos);
}

#ifdef BELIEFGUARD_FAULTS_WITH_DDS
// ---- Real processes: `beliefguard run` over DDS on loopback, faults injected by the launcher
// -----------

namespace fs = std::filesystem;

const std::string kScenario = (kScenarios / "subt-12x12.yaml").string();

/// The runs' folders: beside the test binary's working directory, not in the shared /tmp (other
/// suites on this machine clean their folders there). run_cli's own files follow via TMPDIR.
fs::path scratch() {
  const fs::path dir = fs::current_path() / ("faults-scratch-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ::setenv("TMPDIR", dir.c_str(), 1);
  return dir;
}

/// Everything a finished run left behind.
struct RealRun {
  testing::CliRun cli;
  nlohmann::json summary;  // the --json line
  fs::path out;
  std::vector<std::string> log;        // decisions.jsonl, every line
  std::vector<std::string> decisions;  // its decision lines
  std::string text(const std::string& process) const {
    return testing::slurp(out / (process + ".log"));
  }
};

/// A scratch folder of executables for BELIEFGUARD_BIN_DIR: the real ones, with `planner_args`
/// appended to the planner's (how a deployment wraps a process; the launcher stays unchanged).
fs::path bin_dir_with_planner_args(const std::string& name, const std::string& planner_args) {
  const fs::path real = fs::path(BELIEFGUARD_CLI_PATH).parent_path();
  const fs::path dir = scratch() / ("bin-" + name);
  fs::create_directories(dir);
  for (const char* exe :
       {"beliefguard-world", "beliefguard-agent", "beliefguard-belief", "beliefguard-arbiter"}) {
    std::error_code ec;
    fs::remove(dir / exe, ec);
    fs::create_symlink(real / exe, dir / exe);
  }
  const fs::path planner = dir / "beliefguard-planner";
  std::ofstream(planner) << "#!/bin/sh\nexec '" << (real / "beliefguard-planner").string()
                         << "' \"$@\" " << planner_args << "\n";
  fs::permissions(planner, fs::perms::owner_all);
  return dir;
}

RealRun run_real(const std::string& name,
                 const std::string& args,
                 const std::optional<fs::path>& bin_dir = {},
                 const std::string& scenario_file = kScenario) {
  RealRun r;
  r.out = scratch() / ("faults-" + name);
  fs::remove_all(r.out);
  if (bin_dir) ::setenv("BELIEFGUARD_BIN_DIR", bin_dir->c_str(), 1);
  // A generous step deadline: only the injected faults may cause fallbacks, not a loaded machine.
  r.cli = testing::run_cli("run --scenario " + scenario_file +
                           " --step-timeout-ms 30000 --timeout 150 --json --out " + r.out.string() +
                           " " + args);
  if (bin_dir) ::unsetenv("BELIEFGUARD_BIN_DIR");
  const auto lines = r.cli.text_lines();
  if (!lines.empty()) r.summary = nlohmann::json::parse(lines.back(), nullptr, false);
  std::ifstream in(r.out / "decisions.jsonl");
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    r.log.push_back(line);
    if (is_decision(line)) r.decisions.push_back(line);
  }
  return r;
}

/// The launcher's process entries named `name` (a restarted process appears once per start).
std::vector<nlohmann::json> processes_named(const RealRun& r, const std::string& name) {
  std::vector<nlohmann::json> out;
  if (r.summary.is_object() && r.summary.contains("processes"))
    for (const auto& p : r.summary["processes"])
      if (p.value("name", "") == name) out.push_back(p);
  return out;
}

/// The first number after `label` in `text` (e.g. the counters of a process's exit line).
std::optional<std::uint64_t> number_before(const std::string& text, const std::string& label) {
  const std::regex re("(\\d+) " + label);
  std::smatch m;
  std::optional<std::uint64_t> last;
  for (auto it = text.cbegin(); std::regex_search(it, text.cend(), m, re); it = m.suffix().first)
    last = std::stoull(m[1].str());
  return last;
}

sim::MissionResult reference(std::uint64_t seed, const GridScenario& sc = scenario("subt-12x12")) {
  const grid::GridModel model(sc.params);
  return sim::run_mission(model, sc.mission, sim::Policy::kFilter, seed);
}

/// The soak scenario (on seed 4 the filter holds the robots back until the step limit) cut to
/// `steps`: a mission long enough for faults at a given step to land well inside it (a step takes
/// about a millisecond, and the launcher watches the decision log every 50 ms).
std::string long_scenario(std::size_t steps) {
  std::string yaml = testing::slurp(kScenarios / "soak-12x12.yaml");
  const std::string from = "step_limit: 10000";
  if (yaml.find(from) == std::string::npos) return "";
  yaml.replace(yaml.find(from), from.size(), "step_limit: " + std::to_string(steps));
  const fs::path file = scratch() / ("soak-" + std::to_string(steps) + ".yaml");
  std::ofstream(file) << yaml;
  return file.string();
}
constexpr std::uint64_t kLongSeed = 4;

void expect_decisions_are(const RealRun& r,
                          const sim::MissionResult& ref,
                          std::size_t from = 0,
                          std::size_t to = static_cast<std::size_t>(-1)) {
  to = std::min({to, r.decisions.size(), ref.steps_taken.size()});
  for (std::size_t t = from; t < to; ++t) {
    EXPECT_EQ(json_field(r.decisions[t], "step"), std::to_string(t));
    EXPECT_EQ(json_field(r.decisions[t], "command"), std::to_string(ref.steps_taken[t].taken))
        << "step " << t;
    EXPECT_EQ(json_field(r.decisions[t], "proposed"), std::to_string(ref.steps_taken[t].proposed))
        << "step " << t;
  }
}

TEST(FaultsRealProcesses, AgentKilledIsNoticedWithinTheLeaseAndTheMissionResumesAfterItsRestart) {
  constexpr std::uint32_t kKillStep = 20;
  const std::string file = long_scenario(600);
  ASSERT_FALSE(file.empty());
  const sim::MissionResult ref = reference(kLongSeed, load_scenario(file));
  ASSERT_EQ(ref.steps, 600u);
  const RealRun r = run_real("agent",
                             "--dds fastdds --domain 150 --seed " + std::to_string(kLongSeed) +
                                 " --fault kill:agent-uav@step=" + std::to_string(kKillStep) +
                                 " --fault restart:agent-uav@after=3000",
                             std::nullopt, file);
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.err;
  const std::string outcome = r.summary.value("outcome", "none");
  EXPECT_EQ(outcome, "timeout");  // the step limit, reached after the restart
  std::optional<std::size_t> lost, back;
  for (std::size_t i = 0; i < r.log.size(); ++i) {
    const auto event = json_field(r.log[i], "event");
    if (event == "agent_lost" && !lost) {
      lost = i;
      EXPECT_EQ(json_field(r.log[i], "agent"), "uav");
      // Silent since its last heartbeat (≤ 250 ms before the kill): the lease, not the 30 s
      // deadline.
      const std::uint64_t silent = std::stoull(json_field(r.log[i], "silent_ms").value_or("0"));
      EXPECT_LT(silent, 3500u) << r.log[i];
      std::cout << "agent loss noticed " << silent << " ms after its last heartbeat\n";
    }
    if (event == "agent_back" && lost && !back) back = i;
  }
  ASSERT_TRUE(lost) << "the arbiter never noticed the dead agent";
  ASSERT_TRUE(back) << "the arbiter never saw the restarted agent";
  // Every step decided while the agent was dead is the fallback, naming the agent.
  std::size_t first_after_loss = r.decisions.size();
  std::size_t decided = 0;
  for (std::size_t i = *lost; i < *back; ++i) {
    if (!is_decision(r.log[i])) continue;
    ++decided;
    EXPECT_EQ(json_field(r.log[i], "fallback"), "true") << r.log[i];
    EXPECT_NE(json_field(r.log[i], "reason").value_or("").find("lost: agent uav"),
              std::string::npos)
        << r.log[i];
  }
  for (std::size_t i = 0; i < r.decisions.size(); ++i)
    if (json_field(r.decisions[i], "fallback") == "true") {
      first_after_loss = std::min(first_after_loss, i);
    }
  std::cout << decided << " step(s) decided while the agent was dead\n";
  // Before the fault the mission is simulate's; the loss falls on the step after the kill.
  EXPECT_GE(first_after_loss, kKillStep + 1);
  expect_decisions_are(r, ref, 0, first_after_loss);
  // The restarted agent executed commands again but none of an earlier, closed step; the world
  // saw no actuation for a wrong step (an old command executed would be one).
  const std::string agent_log = r.text("agent-uav");
  EXPECT_GE(number_before(agent_log, "stale commands not executed").value_or(0), kKillStep)
      << agent_log;
  EXPECT_GT(number_before(agent_log, "actuations").value_or(0), 0u);
  const std::string world_log = r.text("world");
  EXPECT_EQ(number_before(world_log, "out of order"), 0u) << world_log;
  const auto uav = processes_named(r, "agent-uav");
  ASSERT_EQ(uav.size(), 1u) << r.summary.dump();
  EXPECT_EQ(uav[0]["starts"], 2);
  EXPECT_EQ(uav[0]["killed"], 1);
  EXPECT_EQ(uav[0]["exit"], 0);
  EXPECT_EQ(r.summary["unchecked_commands"], 0);
  // The mission ran to its end after the restart.
  ASSERT_FALSE(r.log.empty());
  EXPECT_EQ(json_field(r.log.back(), "event"), "end");
  EXPECT_GT(r.decisions.size(), kKillStep + 2);
}

// A restarted agent gets the closed steps' clock samples and commands from the transient-local
// history (over mixed vendors the earlier steps' sensing too, as a burst: a Cyclone writer serves
// its volatile history to a new Fast DDS reader). None names its new incarnation, so it executes
// none of them: the world sees no actuation of a closed step, early in the mission (the history
// reaches back to step 0) and later, on every vendor setup.
class AgentRestartedAtStep
    : public ::testing::TestWithParam<std::tuple<std::string, std::uint32_t>> {};

TEST_P(AgentRestartedAtStep, ExecutesNoCommandOfAClosedStep) {
  const auto& [vendor, step] = GetParam();
  const std::string file = long_scenario(600);
  ASSERT_FALSE(file.empty());
  const sim::MissionResult ref = reference(kLongSeed, load_scenario(file));
  // Domains 216–224, one per case.
  const std::uint32_t domain = 216 +
                               (vendor == "fastdds"      ? 0
                                : vendor == "cyclonedds" ? 3
                                                         : 6) +
                               (step == 5    ? 0
                                : step == 50 ? 1
                                             : 2);
  const RealRun r = run_real("agent-at-" + vendor + "-" + std::to_string(step),
                             "--dds " + vendor + " --domain " + std::to_string(domain) +
                                 " --seed " + std::to_string(kLongSeed) +
                                 " --fault kill:agent-uav@step=" + std::to_string(step) +
                                 " --fault restart:agent-uav@after=800",
                             std::nullopt, file);
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.err;
  EXPECT_EQ(r.summary.value("outcome", "none"), sim::to_string(ref.outcome));
  const std::string world_log = r.text("world");
  EXPECT_EQ(number_before(world_log, "out of order"), 0u) << world_log;
  const std::string agent_log = r.text("agent-uav");
  EXPECT_GT(number_before(agent_log, "stale commands not executed").value_or(0), 0u)
      << "the history replayed no command of a closed step: the test shows nothing\n"
      << agent_log;
  EXPECT_NE(agent_log.find("joined mid-mission: the world opened step"), std::string::npos)
      << agent_log;
  const auto uav = processes_named(r, "agent-uav");
  ASSERT_EQ(uav.size(), 1u) << r.summary.dump();
  EXPECT_EQ(uav[0]["starts"], 2);
  EXPECT_EQ(uav[0]["exit"], 0);
  EXPECT_EQ(r.summary["unchecked_commands"], 0);
}

INSTANTIATE_TEST_SUITE_P(EveryVendorSetup,
                         AgentRestartedAtStep,
                         ::testing::Combine(::testing::Values("fastdds", "cyclonedds", "mixed"),
                                            ::testing::Values(5u, 50u, 500u)),
                         [](const ::testing::TestParamInfo<AgentRestartedAtStep::ParamType>& test) {
                           return std::get<0>(test.param) + "_step" +
                                  std::to_string(std::get<1>(test.param));
                         });

TEST(FaultsRealProcesses, ArbiterKilledAndRestartedResumesFromTheLogAndTheMissionIsSimulates) {
  constexpr std::uint32_t kKillStep = 30;
  const std::string file = long_scenario(400);
  ASSERT_FALSE(file.empty());
  const sim::MissionResult ref = reference(kLongSeed, load_scenario(file));
  ASSERT_EQ(ref.steps, 400u);
  const RealRun r = run_real("arbiter",
                             "--dds cyclonedds --domain 151 --seed " + std::to_string(kLongSeed) +
                                 " --fault kill:arbiter@step=" + std::to_string(kKillStep) +
                                 " --fault restart:arbiter@after=1500",
                             std::nullopt, file);
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.err;
  EXPECT_EQ(r.summary.value("outcome", "none"), sim::to_string(ref.outcome));
  EXPECT_EQ(r.summary.value("steps", 0u), ref.steps);
  EXPECT_EQ(r.summary.value("interventions", 0u), ref.interventions);
  EXPECT_EQ(r.summary.value("constraint_violations", 0u), ref.constraint_violations);
  EXPECT_EQ(r.summary.value("belief_safety_violations", 0u), ref.belief_safety_violations);
  // Every step decided once, as simulate decides it; no fallback; one resume.
  ASSERT_EQ(r.decisions.size(), ref.steps_taken.size());
  expect_decisions_are(r, ref);
  for (const std::string& d : r.decisions) EXPECT_EQ(json_field(d, "fallback"), "false") << d;
  std::size_t resumes = 0;
  for (const std::string& line : r.log)
    if (json_field(line, "event") == "resume") {
      ++resumes;
      EXPECT_GE(std::stoul(json_field(line, "next_step").value_or("0")), kKillStep + 1u) << line;
    }
  EXPECT_EQ(resumes, 1u);
  const auto arbiter = processes_named(r, "arbiter");
  ASSERT_EQ(arbiter.size(), 1u) << r.summary.dump();
  EXPECT_EQ(arbiter[0]["starts"], 2) << r.summary.dump();
  EXPECT_EQ(arbiter[0]["killed"], 1);
  EXPECT_EQ(arbiter[0]["exit"], 0);
  EXPECT_EQ(r.summary["unchecked_commands"], 0);
  for (const auto& p : r.summary["processes"])
    if (p["name"] != "arbiter") {
      EXPECT_EQ(p["exit"], 0) << p["name"];
    }
}

TEST(FaultsRealProcesses, UnsafeProposalsOnPurposeAreEveryOneReplacedAndLogged) {
  const RealRun r = run_real("unsafe", "--dds cyclonedds --domain 152 --seed 2",
                             bin_dir_with_planner_args("unsafe", "--unsafe-every 2"));
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.err;
  std::uint64_t unsafe = 0;
  for (const std::string& d : r.decisions) {
    EXPECT_EQ(json_field(d, "constraint_violation"), "false") << d;
    if (json_field(d, "source") != "unsafe-planner") continue;
    ++unsafe;
    EXPECT_EQ(json_field(d, "proposal_admissible"), "false") << d;
    EXPECT_EQ(json_field(d, "filtered"), "true") << d;
    EXPECT_NE(json_field(d, "command"), json_field(d, "proposed")) << d;
  }
  EXPECT_GT(unsafe, 3u);
  // The planner says how many it proposed on purpose: each one is in the log, replaced.
  EXPECT_EQ(number_before(r.text("planner"), "of them commanded"), unsafe);
  EXPECT_EQ(r.summary.value("constraint_violations", 1u), 0u);
}

TEST(FaultsRealProcesses, PaperLookaheadInARealRunIsSimulates) {
  GridScenario sc = scenario("subt-12x12");
  std::string yaml = testing::slurp(kScenario);
  const std::string from = "lookahead: predicted";
  ASSERT_NE(yaml.find(from), std::string::npos);
  yaml.replace(yaml.find(from), from.size(), "lookahead: paper");
  const fs::path file = scratch() / "subt-12x12-paper.yaml";
  std::ofstream(file) << yaml;
  sc = load_scenario(file.string());
  ASSERT_EQ(sc.mission.lookahead, Lookahead::kPaper);
  constexpr std::uint64_t kSeed = 3;
  const sim::MissionResult ref = reference(kSeed, sc);
  RealRun r;
  r.out = scratch() / "faults-paper";
  fs::remove_all(r.out);
  r.cli = testing::run_cli("run --scenario " + file.string() +
                           " --dds cyclonedds --domain 154 --seed " + std::to_string(kSeed) +
                           " --step-timeout-ms 30000 --timeout 150 --json --out " + r.out.string());
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.err;
  const nlohmann::json last = nlohmann::json::parse(r.cli.text_lines().back());
  EXPECT_EQ(last["outcome"], sim::to_string(ref.outcome));
  EXPECT_EQ(last["steps"], ref.steps);
  EXPECT_EQ(last["interventions"], ref.interventions);
  EXPECT_EQ(last["constraint_violations"], ref.constraint_violations);
  EXPECT_EQ(last["belief_safety_violations"], ref.belief_safety_violations);
  std::ifstream in(r.out / "decisions.jsonl");
  for (std::string line; std::getline(in, line);) {
    if (json_field(line, "event") == "start") {
      EXPECT_EQ(json_field(line, "lookahead"), "paper");
    }
    if (is_decision(line)) r.decisions.push_back(line);
  }
  ASSERT_EQ(r.decisions.size(), ref.steps_taken.size());
  expect_decisions_are(r, ref);
  // The paper lookahead must change something on this seed, or the test would not tell it apart.
  const sim::MissionResult predicted = reference(kSeed);
  bool differs = predicted.steps != ref.steps;
  for (std::size_t t = 0; !differs && t < ref.steps_taken.size(); ++t)
    differs = predicted.steps_taken[t].taken != ref.steps_taken[t].taken;
  EXPECT_TRUE(differs) << "seed " << kSeed << " decides the same under predicted and paper";
}

/// A participant of the test's own in the run's domain (Cyclone DDS, loopback, the shipped QoS).
std::unique_ptr<transport::Transport> participant(std::uint32_t domain, const std::string& name) {
  transport::TransportOptions o;
  o.domain = domain;
  o.participant_name = name;
  o.qos_file = std::string(BELIEFGUARD_QOS_DIR) + "/cyclonedds.xml";
  o.loopback = true;
  return transport::make_transport("cyclonedds", o);
}

TEST(FaultsRealProcesses, ExternalPlannerPublishesTheProposalsAndTheMissionIsSimulates) {
  constexpr std::uint64_t kSeed = 2;
  constexpr std::uint32_t kDomain = 155;
  const GridScenario sc = scenario("subt-12x12");
  const grid::GridModel model(sc.params);
  const sim::MissionResult ref = reference(kSeed);
  // The outside planner (as a ROS 2 node would be): beliefs in, proposals out, repeated until the
  // step's command is seen.
  auto t = participant(kDomain, "external-planner");
  t->subscribe(transport::Topic::kBelief);
  t->subscribe(transport::Topic::kCommand);
  // The run's own mission (its processes load the same scenario file): proposals must carry its
  // identity.
  const std::unique_ptr<sim::MissionModel> mission =
      load_mission(MissionFiles{kScenario, "", "", {}, {}, {}, {}});
  std::atomic<bool> finished{false};
  RealRun r;
  std::thread run([&] {
    r = run_real(
        "external",
        "--dds cyclonedds --domain " + std::to_string(kDomain) + " --seed " + std::to_string(kSeed),
        bin_dir_with_planner_args("external", "--source external"));
    finished = true;
  });
  std::optional<transport::ProposalMsg> last;
  std::optional<std::uint32_t> commanded;
  auto sent = Clock::now();
  std::uint64_t proposals = 0;
  while (!finished) {
    t->wait(20ms);
    for (const auto& c : t->take<transport::CommandMsg>())
      if (!commanded || c.step > *commanded) commanded = c.step;
    for (const auto& m : t->take<transport::BeliefMsg>()) {
      if ((last && m.step <= last->step) || (commanded && m.step <= *commanded)) continue;
      const auto b = belief_of(*mission, m);
      if (!b) continue;
      last =
          transport::ProposalMsg{.step = m.step,
                                 .mission = m.mission,
                                 .joint_action = static_cast<std::uint32_t>(mission->propose(*b)),
                                 .source = "external-test-planner"};
      t->publish(*last);
      sent = Clock::now();
      ++proposals;
    }
    if (last && (!commanded || *commanded < last->step) && Clock::now() - sent > 300ms) {
      t->publish(*last);
      sent = Clock::now();
    }
  }
  run.join();
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.err;
  EXPECT_EQ(r.summary.value("outcome", "none"), sim::to_string(ref.outcome));
  ASSERT_EQ(r.decisions.size(), ref.steps_taken.size());
  expect_decisions_are(r, ref);
  for (const std::string& d : r.decisions) {
    EXPECT_EQ(json_field(d, "source"), "external-test-planner") << d;
    EXPECT_EQ(json_field(d, "fallback"), "false") << d;
  }
  EXPECT_GE(proposals, ref.steps);  // + the final belief's, which nobody decides
  EXPECT_LE(proposals, ref.steps + 1);
  EXPECT_EQ(number_before(r.text("planner"), "proposals"), 0u)
      << "the planner process must stay silent";
}

TEST(FaultsRealProcesses, MisbehavingParticipantIsCountedAndChangesNothing) {
  constexpr std::uint32_t kDomain = 153;
  const std::string file = long_scenario(1500);
  ASSERT_FALSE(file.empty());
  const GridScenario sc = load_scenario(file);
  const auto mission = testing::grid_mission(sc);
  const grid::GridModel& model = mission->grid();
  const sim::MissionResult ref = reference(kLongSeed, sc);
  ASSERT_EQ(ref.steps, 1500u);
  auto t = participant(kDomain, "misbehaving");
  t->subscribe(transport::Topic::kObservation);
  t->subscribe(transport::Topic::kBelief);
  t->subscribe(transport::Topic::kStatus);
  t->subscribe(transport::Topic::kClock);
  std::atomic<bool> finished{false};
  RealRun r;
  std::thread run([&] {
    r = run_real("misbehaving",
                 "--dds cyclonedds --domain " + std::to_string(kDomain) + " --seed " +
                     std::to_string(kLongSeed),
                 std::nullopt, file);
    finished = true;
  });
  // What it sends, by what the replica must count it as. Only samples that cannot change the
  // mission: copies of real observations (delayed, duplicated, reordered), observations far
  // ahead, and samples that do not fit the model or the wire format.
  std::uint64_t copies = 0, far_ahead = 0, misfit = 0, invalid = 0, other = 0;
  std::map<std::uint32_t, std::vector<transport::ObservationMsg>> seen;  // step → real observations
  std::vector<std::pair<Clock::time_point, transport::ObservationMsg>> delayed;
  bool beliefs = false;
  std::uint32_t open = 0;
  std::set<std::string> replicas_heard;
  std::optional<Clock::time_point> matched_at;
  // Stop well before the end (steps take about a millisecond), so every sample reaches the replicas
  // before they exit.
  const std::uint32_t stop_at = static_cast<std::uint32_t>(ref.steps) - 250;
  while (!finished) {
    t->wait(10ms);
    beliefs = beliefs || !t->take<transport::BeliefMsg>().empty();
    for (const auto& c : t->take<transport::ClockMsg>())
      if (c.event == transport::ClockEvent::kStep) open = std::max(open, c.step);
    for (const auto& s : t->take<transport::StatusMsg>()) {
      const auto line = transport::read_status(s);
      if (line && std::holds_alternative<transport::BeliefDigest>(line->event))
        replicas_heard.insert(line->process);
    }
    // Every replica must hear every sample, so none is missed for counting: start once both
    // replicas were heard (their participants are discovered) and half a second more for the
    // observation endpoints to match.
    if (!matched_at && beliefs && replicas_heard.size() >= 2) matched_at = Clock::now();
    const bool inject = matched_at && Clock::now() - *matched_at > 500ms && open < stop_at;
    // Every 4th step only: the reliable history (1000 samples per writer) must never overflow.
    for (const auto& m : t->take<transport::ObservationMsg>()) {
      // An agent's real observation: for the open step (±1, status and samples travel apart), the
      // first of its (step, agent). The participant hears its own samples too: its junk and its
      // far-ahead copies never pass this, its other copies equal the real ones.
      if (m.agent >= model.num_robots() || !local_observation(*mission, m, nullptr)) continue;
      if (m.step > open + 1 || m.step + 1 < open) continue;
      auto& held = seen[m.step];
      if (std::any_of(held.begin(), held.end(), [&](const auto& o) { return o.agent == m.agent; }))
        continue;
      held.push_back(m);
      if (!inject || m.step % 4 != 0) continue;
      t->publish(m);  // duplicated at once
      ++copies;
      delayed.emplace_back(Clock::now() + 100ms, m);  // and again, late
      if (m.agent == 0 && m.step >= 2) {
        // Reordered: earlier steps, newest first.
        for (std::uint32_t back = 1; back <= 2; ++back)
          for (const auto& old : seen[m.step - back]) {
            t->publish(old);
            ++copies;
          }
        // No well-formed forgery far ahead: that is not a delayed, duplicated, reordered or
        // malformed sample but a spoofed agent, and it is not harmless yet — inside a replica's
        // window it makes the replicas diverge (the arbiter detects it: fallback), and to a replica
        // that is catching up it looks like proof of lost inputs (it chases snapshots). Only
        // authenticated agents stop it.
        transport::ObservationMsg bad = m;
        bad.agent = 9;  // no such robot in the scenario (the wire allows it)
        t->publish(bad);
        bad = m;
        bad.position_reading = 60000;  // off the 12×12 grid
        t->publish(bad);
        misfit += 2;
        bad = m;
        bad.sample_positive.push_back(1);  // sizes disagree: the transport itself drops it
        t->publish(bad);
        ++invalid;
        // Other topics: a proposal out of range, a proposal for a decided step, status garbage.
        t->publish(transport::ProposalMsg{
            .step = m.step, .mission = m.mission, .joint_action = 100000, .source = "misbehaving"});
        if (m.step > 0)
          t->publish(transport::ProposalMsg{.step = m.step - 1,
                                            .mission = m.mission,
                                            .joint_action = 1,
                                            .source = "misbehaving"});
        t->publish(transport::StatusMsg{"this is not key=value text"});
        transport::ClockMsg garbage;  // an event that does not exist
        garbage.mission = m.mission;
        garbage.event = static_cast<transport::ClockEvent>(7);
        garbage.step = m.step + 1;
        t->publish(garbage);
        other += 4;
      }
    }
    const auto now = Clock::now();
    for (auto it = delayed.begin(); it != delayed.end();) {
      if (it->first > now) {
        ++it;
        continue;
      }
      if (open < stop_at) {
        t->publish(it->second);
        ++copies;
      }
      it = delayed.erase(it);
    }
  }
  run.join();
  std::cout << "sent " << copies << " copies, " << far_ahead << " far ahead, " << misfit
            << " misfits, " << invalid << " invalid, " << other << " on other topics\n";
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.err;
  ASSERT_GT(copies, 20u) << "the participant must actually have misbehaved";
  // The mission is simulate's, step for step; every process finished normally.
  EXPECT_EQ(r.summary.value("outcome", "none"), sim::to_string(ref.outcome));
  ASSERT_EQ(r.decisions.size(), ref.steps_taken.size());
  expect_decisions_are(r, ref);
  for (const auto& p : r.summary["processes"]) EXPECT_EQ(p["exit"], 0) << p["name"];
  // Each is counted, once, in its place: nothing consumed twice.
  // Duplicates: the copies, any observation the agents re-sent with a re-sent sensing, and any they
  // re-sent because no replica had announced its step's belief a second later (a loaded machine).
  const std::uint64_t world_resends = number_before(r.text("world"), "times").value_or(0);
  std::uint64_t agent_resends = 0;
  for (const grid::RobotSpec& robot : sc.params.robots)
    agent_resends +=
        number_before(r.text("agent-" + robot.name), "re-sent unconfirmed").value_or(0);
  for (const char* name : {"belief-0", "belief-1"}) {
    SCOPED_TRACE(name);
    const std::string replica = r.text(name);
    const std::string exit_line = replica.substr(std::min(replica.size(), replica.rfind("exit ")));
    EXPECT_EQ(number_before(exit_line, "accepted"), (ref.steps + 1) * model.num_robots())
        << exit_line;
    EXPECT_EQ(number_before(exit_line, "malformed"), misfit) << exit_line;
    EXPECT_EQ(number_before(exit_line, "out of order"), far_ahead) << exit_line;
    EXPECT_GE(number_before(exit_line, "duplicate").value_or(0), copies) << exit_line;
    EXPECT_LE(number_before(exit_line, "duplicate").value_or(0),
              copies + world_resends * model.num_robots() + agent_resends)
        << exit_line;
    EXPECT_EQ(number_before(exit_line, "updates"), ref.steps + 1) << exit_line;
  }
}

/// Starts one of the mission's executables by hand in `group`, beside a `beliefguard run` on
/// `domain` (the same common flags the launcher gives its own processes); its output goes to `log`.
void start_beside(services::ProcessGroup& group,
                  const std::string& exe,
                  std::uint32_t domain,
                  const std::string& scenario_file,
                  const std::vector<std::string>& extra,
                  const fs::path& log) {
  const fs::path bin = fs::path(BELIEFGUARD_CLI_PATH).parent_path();
  std::vector<std::string> argv{(bin / exe).string(),
                                "--scenario",
                                scenario_file,
                                "--seed",
                                std::to_string(kLongSeed),
                                "--dds",
                                "fastdds",
                                "--domain",
                                std::to_string(domain),
                                "--step-timeout-ms",
                                "30000",
                                "--loopback",
                                "--qos",
                                std::string(BELIEFGUARD_QOS_DIR) + "/fastdds.xml"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  EXPECT_EQ(group.start(exe, argv, log), "");
}

/// `beliefguard run` over Fast DDS on `domain` with one more process started by hand beside it
/// (`exe` with `extra` flags; its output in `log`), stopped when the run is over.
RealRun run_with_one_more(const std::string& name,
                          std::uint32_t domain,
                          const std::string& scenario_file,
                          const std::string& exe,
                          const std::vector<std::string>& extra,
                          const fs::path& log) {
  services::ProcessGroup more;
  start_beside(more, exe, domain, scenario_file, extra, log);
  RealRun r = run_real(
      name,
      "--dds fastdds --domain " + std::to_string(domain) + " --seed " + std::to_string(kLongSeed),
      std::nullopt, scenario_file);
  more.stop();
  return r;
}

/// The index of the first decision-log line of `event`.
std::optional<std::size_t> first_event(const RealRun& r, const std::string& event) {
  for (std::size_t i = 0; i < r.log.size(); ++i)
    if (json_field(r.log[i], "event") == event) return i;
  return std::nullopt;
}

/// Every decision after the log line `from` is the fallback, for a reason that contains `why`.
std::size_t expect_fallbacks_after(const RealRun& r, std::size_t from, const std::string& why) {
  std::size_t n = 0;
  for (std::size_t i = from + 1; i < r.log.size(); ++i) {
    if (!is_decision(r.log[i])) continue;
    ++n;
    EXPECT_EQ(json_field(r.log[i], "fallback"), "true") << r.log[i];
    EXPECT_NE(json_field(r.log[i], "reason").value_or("").find(why), std::string::npos) << r.log[i];
  }
  return n;
}

// A second live process claims an agent's name (the robot started twice by mistake, or another
// mission's agent on this domain): the arbiter tells it from a restart, logs the clash with both
// incarnations, and from then on commands only the fallback, saying why.
TEST(FaultsRealProcesses, TwoProcessesClaimingOneAgentGetTheFallbackFromThenOn) {
  constexpr std::uint32_t kDomain = 155;
  const std::string file = long_scenario(400);
  ASSERT_FALSE(file.empty());
  const fs::path second_log = scratch() / "second-uav.log";
  const RealRun r = run_with_one_more("clash", kDomain, file, "beliefguard-agent",
                                      {"--agent", "uav"}, second_log);
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.err;
  const std::optional<std::size_t> clash = first_event(r, "agent_clash");
  ASSERT_TRUE(clash) << "the arbiter never noticed the second agent-uav\n"
                     << testing::slurp(second_log);
  EXPECT_EQ(json_field(r.log[*clash], "agent"), "uav") << r.log[*clash];
  // Both incarnations are named: two distinct 16-digit hex ids.
  EXPECT_TRUE(std::regex_search(
      r.log[*clash], std::regex(R"re("incarnations":\["[0-9a-f]{16}","[0-9a-f]{16}"\])re")))
      << r.log[*clash];
  EXPECT_GT(expect_fallbacks_after(r, *clash, "two processes claim agent uav"), 300u)
      << "the clash is noticed early (both were heard through the 2 s start-up)";
  EXPECT_EQ(r.summary["unchecked_commands"], 0);
  ASSERT_FALSE(r.log.empty());
  EXPECT_EQ(json_field(r.log.back(), "event"), "end");
  EXPECT_EQ(json_field(r.log.back(), "agent_clashes"), "1") << r.log.back();
}

// A second live arbiter on the domain (started twice, or another mission's): the agents cannot tell
// its commands from the mission's, so they execute none — only their part of the fallback — and the
// mission's arbiter, hearing it too, commands the fallback: what the robots did is still what the
// decision log says (the launcher's audit), and no command is executed unchecked.
TEST(FaultsRealProcesses, ASecondArbiterMakesEveryAgentTakeTheFallback) {
  constexpr std::uint32_t kDomain = 156;
  const std::string file = long_scenario(300);
  ASSERT_FALSE(file.empty());
  const fs::path second_log = scratch() / "second-arbiter.log";
  const fs::path second_decisions = scratch() / "second-arbiter-decisions.jsonl";
  fs::remove(second_decisions);
  const RealRun r = run_with_one_more(
      "second-arbiter", kDomain, file, "beliefguard-arbiter",
      {"--algorithm", "filter", "--decision-log", second_decisions.string()}, second_log);
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.err;
  const std::optional<std::size_t> clash = first_event(r, "arbiter_clash");
  ASSERT_TRUE(clash) << "the arbiter never noticed the second arbiter\n"
                     << testing::slurp(second_log);
  EXPECT_GT(expect_fallbacks_after(r, *clash, "two arbiters are alive"), 250u);
  for (const char* agent : {"agent-uav", "agent-flipper", "agent-segway"}) {
    const std::string log = r.text(agent);
    EXPECT_NE(log.find("two arbiters are alive"), std::string::npos) << agent << "\n" << log;
    EXPECT_GT(number_before(log, "refused \\(two arbiters\\)").value_or(0), 0u) << log;
  }
  EXPECT_EQ(r.summary["unchecked_commands"], 0);
  EXPECT_EQ(json_field(r.log.back(), "event"), "end");
}
#endif  // BELIEFGUARD_FAULTS_WITH_DDS

}  // namespace
}  // namespace beliefguard::services
