// The sender rules of a secure mission: what each authenticated identity may say, and what
// receipt and the inboxes make of a sample from the wrong one.
#include "beliefguard/transport/security.hpp"

#include <gtest/gtest.h>

#include <map>

#include "beliefguard/transport/inboxes.hpp"
#include "beliefguard/transport/status_line.hpp"

namespace beliefguard::transport {
namespace {

const Identity kWorld{"world", Role::kWorld, 0};
const Identity kUav{"agent-uav", Role::kAgent, 0};
const Identity kSegway{"agent-segway", Role::kAgent, 1};
const Identity kReplica0{"belief-0", Role::kReplica, 0};
const Identity kReplica1{"belief-1", Role::kReplica, 1};
const Identity kPlanner{"planner", Role::kPlanner, 0};
const Identity kArbiter{"arbiter", Role::kArbiter, 0};
const Identity kWatch{"watch", Role::kObserver, 0};
const std::vector<Identity> kEveryone{kWorld,    kUav,     kSegway,  kReplica0,
                                      kReplica1, kPlanner, kArbiter, kWatch};

std::vector<std::string> who_may(const auto& m) {
  std::vector<std::string> out;
  for (const Identity& id : kEveryone)
    if (may_write(id, m)) out.push_back(id.name);
  return out;
}

using Names = std::vector<std::string>;

TEST(SenderRules, OnlyTheArbiterCommands) { EXPECT_EQ(who_may(CommandMsg{}), Names{"arbiter"}); }

TEST(SenderRules, OnlyTheWorldSensesAndKeepsTheClock) {
  EXPECT_EQ(who_may(SensingMsg{}), Names{"world"});
  EXPECT_EQ(who_may(ClockMsg{}), Names{"world"});
}

TEST(SenderRules, AnAgentObservesAndActsOnlyInItsOwnName) {
  ObservationMsg o;
  o.agent = 1;
  EXPECT_EQ(who_may(o), Names{"agent-segway"});
  ActuationMsg a;
  a.agent = 0;
  EXPECT_EQ(who_may(a), Names{"agent-uav"});
  a.agent = 7;
  EXPECT_EQ(who_may(a), Names{});
}

TEST(SenderRules, OnlyTheReplicaABeliefNamesPublishesIt) {
  BeliefMsg b;
  b.replica = 1;
  EXPECT_EQ(who_may(b), Names{"belief-1"});
  EXPECT_EQ(who_may(ProposalMsg{}), Names{"planner"});
}

TEST(SenderRules, AHeartbeatIsInItsWritersNameAndNotAnObservers) {
  HeartbeatMsg h;
  h.process = "arbiter";
  EXPECT_EQ(who_may(h), Names{"arbiter"});
  h.process = "watch";
  EXPECT_EQ(who_may(h), Names{}) << "an observer publishes nothing";
}

TEST(SenderRules, AStatusLineMustNameItsWriterAndFitItsRole) {
  const auto line = [](const std::string& process, StatusEvent e) {
    return write_status({process, 42, std::move(e)});
  };
  EXPECT_EQ(who_may(line("belief-1", BeliefDigest{1, 3, 9})), Names{"belief-1"});
  // A replica speaking for another replica, in its own name or in the other's.
  EXPECT_EQ(who_may(line("belief-1", BeliefDigest{0, 3, 9})), Names{});
  EXPECT_EQ(who_may(line("arbiter", ArbiterDone{10, 2})), Names{"arbiter"});
  EXPECT_EQ(who_may(line("belief-0", ArbiterDone{10, 2})), Names{}) << "only the arbiter ends";
  EXPECT_EQ(who_may(line("belief-0", ReplicaFailed{3})), Names{"belief-0"});
  EXPECT_EQ(who_may(StatusMsg{"process=world event=end outcome=success steps=0"}), Names{})
      << "not a status line at all";
}

TEST(SenderRules, EveryRoleReadsAndPublishesOnlyItsTopics) {
  EXPECT_TRUE(publishes(Role::kObserver).empty());
  for (const Role r : {Role::kWorld, Role::kAgent, Role::kReplica, Role::kPlanner, Role::kArbiter})
    EXPECT_FALSE(publishes(r).empty()) << to_string(r);
  const auto has = [](const std::vector<Topic>& ts, Topic t) {
    return std::find(ts.begin(), ts.end(), t) != ts.end();
  };
  for (const Role r : {Role::kWorld, Role::kAgent, Role::kReplica, Role::kPlanner, Role::kObserver})
    EXPECT_FALSE(has(publishes(r), Topic::kCommand)) << to_string(r);
  EXPECT_TRUE(has(reads(Role::kAgent), Topic::kCommand));
  EXPECT_FALSE(has(reads(Role::kObserver), Topic::kSensing));
  for (const Role r : {Role::kWorld, Role::kAgent, Role::kReplica, Role::kPlanner, Role::kArbiter,
                       Role::kObserver})
    EXPECT_EQ(role_from_string(to_string(r)), r);
  EXPECT_EQ(role_from_string("admin"), std::nullopt);
}

TEST(SecureReceipt, ASampleOfAnUnknownOrWrongWriterIsRefusedAndCounted) {
  const ParticipantKey arbiter_key{0x91, 1, 2, 3, 4, 5}, uav_key{0xd0, 1, 2, 3, 4, 5},
      stranger{0xee, 0, 0, 0, 0, 0};
  const std::map<ParticipantKey, Identity> writers{{arbiter_key, kArbiter}, {uav_key, kUav}};
  CommandMsg c;
  c.mission = 7;
  c.local_actions = {0};
  EXPECT_EQ(receipt(c, 7, &writers, &arbiter_key), Receipt::kAccepted);
  EXPECT_EQ(receipt(c, 7, &writers, &uav_key), Receipt::kRefused);
  EXPECT_EQ(receipt(c, 7, &writers, &stranger), Receipt::kRefused);
  EXPECT_EQ(receipt(c, 7, &writers, nullptr), Receipt::kRefused)
      << "a writer the vendor cannot name";
  EXPECT_EQ(receipt(c, 8, &writers, &arbiter_key), Receipt::kForeign) << "mission first";
  EXPECT_EQ(receipt(c, 7), Receipt::kAccepted) << "a plain participant takes any writer";

  Inboxes inboxes(7, 0, writers);
  inboxes.deliver(CommandMsg(c), &uav_key);
  inboxes.deliver(CommandMsg(c), &stranger);
  inboxes.deliver(CommandMsg(c), &arbiter_key);
  EXPECT_EQ(inboxes.take<CommandMsg>().size(), 1u);
  const ReceiveCounters n = inboxes.counters(Topic::kCommand);
  EXPECT_EQ(n.accepted, 1u);
  EXPECT_EQ(n.refused, 2u);
}

}  // namespace
}  // namespace beliefguard::transport
