// The least-privilege table (bus/security.hpp) without a vendor: the services' grants, derived
// from messages/topology.hpp, are exactly the endpoints written out here (the same list
// dds_security_test.cpp makes under the vendors' permissions), in the order of kAllTopics.
#include "bus/security.hpp"

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace qvsim::bus {
namespace {

using V = std::vector<TopicId>;

TEST(SecurityGrants, EachRoleMayUseExactlyItsTopics) {
  using enum TopicId;
  struct Expected final {
    const char* role;
    V publish;
    V subscribe;
  };
  const std::vector<Expected> expected = {
      {"dynamics", {state, status, event}, {command, event, fault}},
      {"sensors", {vector_measurement, gyro_measurement, event}, {state, event, fault}},
      {"estimator", {estimate, event}, {vector_measurement, gyro_measurement, command, event, fault}},
      {"controller", {command, status, event}, {state, estimate, event, fault}},
      {"recorder", {}, {kAllTopics.begin(), kAllTopics.end()}},
      {"monitor", {event, fault}, {state, estimate, status, event, fault}},
      {"operator", {fault}, {status, event}},
  };
  const auto grants = security_grants();
  ASSERT_EQ(grants.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(expected[i].role);
    EXPECT_EQ(grants[i].role, expected[i].role);
    EXPECT_EQ(grants[i].publish, expected[i].publish);
    EXPECT_EQ(grants[i].subscribe, expected[i].subscribe);
    const std::optional<Grant> g = grant_of(expected[i].role);
    ASSERT_TRUE(g.has_value());
    EXPECT_EQ(g->publish, expected[i].publish);
  }
  EXPECT_FALSE(grant_of("intruder").has_value());
}

TEST(SecurityGrants, OnlyTheLauncherAndTheOperatorMayPublishFaults) {
  for (const Grant& g : security_grants()) {
    const bool publishes_fault = std::find(g.publish.begin(), g.publish.end(), TopicId::fault) != g.publish.end();
    EXPECT_EQ(publishes_fault, g.role == "monitor" || g.role == "operator") << g.role;
  }
}

}  // namespace
}  // namespace qvsim::bus
