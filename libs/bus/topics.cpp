#include "bus/topics.hpp"

namespace qvsim::bus {
namespace {

constexpr std::array<std::string_view, kTopicCount> kNames = {"qvsim/state",
                                                              "qvsim/measurement/vector",
                                                              "qvsim/measurement/gyro",
                                                              "qvsim/command",
                                                              "qvsim/estimate",
                                                              "qvsim/status",
                                                              "qvsim/event",
                                                              "qvsim/fault"};

}  // namespace

std::string_view topic_name(TopicId id) { return kNames[index_of(id)]; }

std::optional<TopicId> topic_from_name(std::string_view name) {
  for (const TopicId id : kAllTopics) {
    if (kNames[index_of(id)] == name) {
      return id;
    }
  }
  return std::nullopt;
}

}  // namespace qvsim::bus
