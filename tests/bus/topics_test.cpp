#include "bus/topics.hpp"

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace qvsim::bus {
namespace {

TEST(Topics, NamesAreTheArchitectureTable) {
  EXPECT_EQ(topic_name(TopicId::state), "qvsim/state");
  EXPECT_EQ(topic_name(TopicId::vector_measurement), "qvsim/measurement/vector");
  EXPECT_EQ(topic_name(TopicId::gyro_measurement), "qvsim/measurement/gyro");
  EXPECT_EQ(topic_name(TopicId::command), "qvsim/command");
  EXPECT_EQ(topic_name(TopicId::estimate), "qvsim/estimate");
  EXPECT_EQ(topic_name(TopicId::status), "qvsim/status");
  EXPECT_EQ(topic_name(TopicId::event), "qvsim/event");
  EXPECT_EQ(topic_name(TopicId::fault), "qvsim/fault");
}

TEST(Topics, NameLookupRoundTripsAndTypesMapBack) {
  std::set<std::string> names;
  for (const TopicId id : kAllTopics) {
    names.insert(std::string(topic_name(id)));
    EXPECT_EQ(topic_from_name(topic_name(id)), id);
    // visit_topic hands back the type whose TopicOf is this id.
    const TopicId back = visit_topic(id, [](auto tag) { return TopicOf<typename decltype(tag)::type>::id; });
    EXPECT_EQ(back, id);
  }
  EXPECT_EQ(names.size(), kTopicCount);
  EXPECT_FALSE(topic_from_name("qvsim/other").has_value());
}

}  // namespace
}  // namespace qvsim::bus
