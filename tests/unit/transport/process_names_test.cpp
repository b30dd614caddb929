// The process names of a mission, built and read in one place.
#include "beliefguard/transport/process_names.hpp"

#include <gtest/gtest.h>

namespace beliefguard::transport {
namespace {

TEST(ProcessNames, AgentsAndReplicasRoundTrip) {
  EXPECT_EQ(agent_process("uav"), "agent-uav");
  EXPECT_EQ(agent_of(agent_process("uav")), std::optional<std::string_view>("uav"));
  EXPECT_EQ(agent_of("agent-"), std::optional<std::string_view>(""));
  EXPECT_EQ(agent_of("arbiter"), std::nullopt);
  EXPECT_EQ(agent_of("agent"), std::nullopt);
  EXPECT_EQ(agent_of("belief-0"), std::nullopt);
  EXPECT_EQ(replica_process(2), "belief-2");
  EXPECT_TRUE(is_replica_process(replica_process(0)));
  EXPECT_FALSE(is_replica_process("agent-belief-0"));
  EXPECT_FALSE(is_replica_process("belief"));
}

}  // namespace
}  // namespace beliefguard::transport
