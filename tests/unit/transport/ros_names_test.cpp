// ROS 2 namespaces of the project's topics: the naming rules, and the DDS topic names they make.
#include "beliefguard/transport/ros_names.hpp"

#include <gtest/gtest.h>

#include <string>

namespace beliefguard::transport {
namespace {

TEST(RosNames, ValidNamespaces) {
  for (const std::string ns : {"", "team_a", "/team_a", "site2/team_a", "/Site_2/a1", "_x"})
    EXPECT_EQ(ros_namespace_error(ns), "") << ns;
}

TEST(RosNames, EveryRuleIsNamed) {
  EXPECT_EQ(ros_namespace_error("/"), "namespace '/' names no token (use '' for none)");
  EXPECT_EQ(ros_namespace_error("team/"), "namespace 'team/' ends with '/'");
  EXPECT_EQ(ros_namespace_error("a//b"), "namespace 'a//b' has an empty token ('//')");
  EXPECT_EQ(ros_namespace_error("//a"), "namespace '//a' has an empty token ('//')");
  EXPECT_EQ(ros_namespace_error("2team"),
            "namespace '2team' has a token starting with a digit ('2team')");
  EXPECT_EQ(ros_namespace_error("a/9b"),
            "namespace 'a/9b' has a token starting with a digit ('9b')");
  EXPECT_EQ(ros_namespace_error("team-a"),
            "namespace 'team-a' has '-': ROS 2 names take letters, digits, '_' and '/' only");
  EXPECT_EQ(ros_namespace_error("a b"),
            "namespace 'a b' has ' ': ROS 2 names take letters, digits, '_' and '/' only");
  EXPECT_EQ(ros_namespace_error("team__a"), "namespace 'team__a' has '__'");
  EXPECT_EQ(ros_namespace_error("~/a"),
            "namespace '~/a' has '~': ROS 2 names take letters, digits, '_' and '/' only");
}

TEST(RosNames, TopicsUnderANamespace) {
  EXPECT_EQ(dds_topic_name(Topic::kBelief, ""), "rt/beliefguard/belief");
  EXPECT_EQ(dds_topic_name(Topic::kBelief, normalized_namespace("/team_a")),
            "rt/team_a/beliefguard/belief");
  EXPECT_EQ(dds_topic_name(Topic::kProposal, normalized_namespace("site2/team_a")),
            "rt/site2/team_a/beliefguard/proposal");
  for (const Topic t : kAllTopics)
    EXPECT_EQ(dds_topic_name(t, ""), std::string(topic_name(t)));  // the default: as before
}

}  // namespace
}  // namespace beliefguard::transport
