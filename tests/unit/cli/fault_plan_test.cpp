// `--fault` specs: parsing, the checks against a run's processes, and when each fault is due.
#include "fault_plan.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace beliefguard::cli {
namespace {

using Clock = FaultSchedule::Clock;
using namespace std::chrono_literals;

const std::vector<std::string> kProcesses{"world",    "agent-uav", "belief-0",
                                          "belief-1", "planner",   "arbiter"};

std::string parse_error(const std::string& text) {
  try {
    parse_fault(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(FaultPlan, ParsesEachActionAndTrigger) {
  const FaultSpec k = parse_fault("kill:belief-0@step=20");
  EXPECT_EQ(k.action, FaultSpec::Action::kKill);
  EXPECT_EQ(k.process, "belief-0");
  EXPECT_EQ(k.trigger, FaultSpec::Trigger::kStep);
  EXPECT_EQ(k.value, 20u);
  const FaultSpec r = parse_fault("restart:belief-0@after=1500");
  EXPECT_EQ(r.action, FaultSpec::Action::kRestart);
  EXPECT_EQ(r.trigger, FaultSpec::Trigger::kAfterMs);
  EXPECT_EQ(r.value, 1500u);
  EXPECT_EQ(parse_fault("start:belief-2@step=0").action, FaultSpec::Action::kStart);
}

TEST(FaultPlan, MalformedSpecsNameTheSpecAndThePart) {
  EXPECT_NE(parse_error("belief-0@step=2").find("not a fault spec"), std::string::npos);
  EXPECT_NE(parse_error("stop:belief-0@step=2").find("unknown action 'stop'"), std::string::npos);
  EXPECT_NE(parse_error("kill:@step=2").find("no process"), std::string::npos);
  EXPECT_NE(parse_error("kill:belief-0@when=2").find("unknown trigger 'when=2'"),
            std::string::npos);
  EXPECT_NE(parse_error("kill:belief-0@step=-1").find("'-1' is not a non-negative integer"),
            std::string::npos);
  EXPECT_NE(parse_error("kill:belief-0@step=").find("kill:belief-0@step="), std::string::npos);
}

TEST(FaultPlan, ChecksNamesAndOrder) {
  auto check = [](const std::vector<std::string>& specs) {
    std::vector<FaultSpec> plan;
    for (const std::string& s : specs) plan.push_back(parse_fault(s));
    return check_fault_plan(plan, kProcesses);
  };
  EXPECT_EQ(check({"kill:belief-0@step=3", "restart:belief-0@after=100", "kill:belief-0@step=9"}),
            "");
  EXPECT_NE(check({"kill:belief-7@step=3"}).find("no process 'belief-7'"), std::string::npos);
  EXPECT_NE(check({"restart:arbiter@step=3"}).find("restart without an earlier kill"),
            std::string::npos);
  EXPECT_NE(check({"kill:arbiter@step=3", "kill:arbiter@step=4"}).find("already killed"),
            std::string::npos);
  EXPECT_NE(
      check({"kill:belief-1@step=3", "start:belief-1@step=4"}).find("start must be the first"),
      std::string::npos);
  EXPECT_EQ(check({"start:belief-1@step=4", "kill:belief-1@step=8"}), "");
}

TEST(FaultPlan, FaultsFireInOrderWhenTheirTriggerHolds) {
  const Clock::time_point t0 = Clock::now();
  FaultSchedule s({parse_fault("kill:belief-0@step=5"), parse_fault("restart:belief-0@after=1000")},
                  t0);
  EXPECT_FALSE(s.due(t0 + 10s, std::nullopt));  // nothing decided yet
  EXPECT_FALSE(s.due(t0 + 10s, 4u));
  ASSERT_TRUE(s.due(t0 + 10s, 5u));
  EXPECT_EQ(s.due(t0 + 10s, 7u)->process, "belief-0");
  s.fired(t0 + 10s);
  EXPECT_FALSE(s.due(t0 + 10s + 999ms, 7u));  // counted from the previous fault
  ASSERT_TRUE(s.due(t0 + 11s, 7u));
  EXPECT_EQ(s.due(t0 + 11s, 7u)->action, FaultSpec::Action::kRestart);
  s.fired(t0 + 11s);
  EXPECT_TRUE(s.finished());
  EXPECT_FALSE(s.due(t0 + 20s, 100u));
  EXPECT_EQ(s.fired_count(), 2u);
}

TEST(FaultPlan, AReplicaKillWaitsWhileAnotherReplicaCatchesUp) {
  const Clock::time_point t0 = Clock::now();
  FaultSchedule s({parse_fault("kill:belief-1@step=5"), parse_fault("kill:planner@step=6"),
                   parse_fault("kill:belief-0@step=7")},
                  t0);
  const std::vector<std::string> catching_up{"belief-0"};
  EXPECT_EQ(s.held_for(catching_up), "belief-0");
  EXPECT_FALSE(s.due(t0 + 1s, 9u, catching_up))
      << "belief-0 has no current belief yet: belief-1 is the last one";
  ASSERT_TRUE(s.due(t0 + 1s, 9u, {}));
  s.fired(t0 + 1s);
  EXPECT_EQ(s.held_for(catching_up), "") << "other processes than replicas are not held";
  ASSERT_TRUE(s.due(t0 + 1s, 9u, catching_up));
  s.fired(t0 + 1s);
  EXPECT_EQ(s.held_for(catching_up), "")
      << "killing the replica that catches up itself costs nothing";
  EXPECT_TRUE(s.due(t0 + 1s, 9u, catching_up));
  EXPECT_FALSE(s.due(t0 + 1s, 9u, {"belief-0", "belief-2"})) << "held for belief-2";
}

}  // namespace
}  // namespace beliefguard::cli
