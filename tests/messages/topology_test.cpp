// The bus's topology: the service and topic names round-trip, and the publisher table is the one
// the header documents (every topic but qvsim/fault has a publishing service; no service
// publishes qvsim/fault).
#include "messages/topology.hpp"

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace qvsim::messages {
namespace {

TEST(Topology, ServiceAndTopicNamesRoundTrip) {
  ASSERT_EQ(service_names().size(), kServiceIds.size());
  for (std::size_t i = 0; i < kServiceIds.size(); ++i) {
    EXPECT_EQ(service_names()[i], service_name(kServiceIds[i]));
    EXPECT_EQ(service_from_name(service_name(kServiceIds[i])), kServiceIds[i]);
  }
  EXPECT_FALSE(service_from_name("recorder").has_value());
  EXPECT_FALSE(service_from_name("Dynamics").has_value());
  std::set<std::string_view> names;
  for (const TopicId t : kAllTopics) {
    EXPECT_EQ(topic_from_name(topic_name(t)), t);
    EXPECT_TRUE(topic_name(t).starts_with("qvsim/"));
    names.insert(topic_name(t));
  }
  EXPECT_EQ(names.size(), kTopicCount);
  EXPECT_FALSE(topic_from_name("qvsim/State").has_value());
}

TEST(Topology, EachServicePublishesTheTopicsOfTheTable) {
  const auto names = [](ServiceId s) {
    const auto n = published_topic_names(s);
    return std::vector<std::string>(n.begin(), n.end());
  };
  using V = std::vector<std::string>;
  EXPECT_EQ(names(ServiceId::dynamics), (V{"qvsim/state", "qvsim/status", "qvsim/event"}));
  EXPECT_EQ(names(ServiceId::sensors), (V{"qvsim/measurement/vector", "qvsim/measurement/gyro"}));
  EXPECT_EQ(names(ServiceId::estimator), (V{"qvsim/estimate", "qvsim/event"}));
  EXPECT_EQ(names(ServiceId::controller), (V{"qvsim/command", "qvsim/status", "qvsim/event"}));
  std::set<TopicId> published;
  for (const ServiceId s : kServiceIds) {
    const auto topics = published_topics(s);
    ASSERT_EQ(topics.size(), published_topic_names(s).size());
    for (std::size_t i = 0; i < topics.size(); ++i) {
      EXPECT_EQ(topic_name(topics[i]), published_topic_names(s)[i]);
      published.insert(topics[i]);
    }
  }
  EXPECT_FALSE(published.contains(TopicId::fault));
  EXPECT_EQ(published.size(), kTopicCount - 1);
}

TEST(Topology, EachServiceSubscribesToTheInputsOfTheTable) {
  using V = std::vector<TopicId>;
  const auto in = [](ServiceId s) {
    const auto t = subscribed_topics(s);
    return V(t.begin(), t.end());
  };
  EXPECT_EQ(in(ServiceId::dynamics), (V{TopicId::command}));
  EXPECT_EQ(in(ServiceId::sensors), (V{TopicId::state}));
  EXPECT_EQ(in(ServiceId::estimator), (V{TopicId::vector_measurement, TopicId::gyro_measurement, TopicId::command}));
  EXPECT_EQ(in(ServiceId::controller), (V{TopicId::state, TopicId::estimate}));
  // Every input is some other service's output: no service consumes what it publishes, nor faults.
  for (const ServiceId s : kServiceIds) {
    for (const TopicId t : subscribed_topics(s)) {
      EXPECT_TRUE(subscribes(s, t));
      const auto own = published_topics(s);
      EXPECT_EQ(std::find(own.begin(), own.end(), t), own.end()) << service_name(s) << " " << topic_name(t);
      EXPECT_TRUE(std::any_of(kServiceIds.begin(), kServiceIds.end(), [t](ServiceId p) {
        const auto out = published_topics(p);
        return std::find(out.begin(), out.end(), t) != out.end();
      })) << topic_name(t);
    }
    EXPECT_FALSE(subscribes(s, TopicId::fault));
    EXPECT_FALSE(subscribes(s, TopicId::event));
  }
}

TEST(Topology, TopicNamesAreInTheOrderOfTheTopics) {
  ASSERT_EQ(topic_names().size(), kTopicCount);
  for (std::size_t i = 0; i < kTopicCount; ++i) {
    EXPECT_EQ(topic_names()[i], topic_name(kAllTopics[i]));
  }
}

TEST(Topology, ServiceNamesAreCStrings) {
  for (const ServiceId s : kServiceIds) {
    EXPECT_EQ(service_name(s).data()[service_name(s).size()], '\0');
  }
}

}  // namespace
}  // namespace qvsim::messages
