#include "messages/topology.hpp"

#include <algorithm>

namespace qvsim::messages {
namespace {

constexpr std::array<std::string_view, kTopicCount> kTopicNames = {
    "qvsim/state",    "qvsim/measurement/vector", "qvsim/measurement/gyro", "qvsim/command",
    "qvsim/estimate", "qvsim/status",             "qvsim/event",            "qvsim/fault"};

constexpr std::array<TopicId, 3> kDynamicsOut = {TopicId::state, TopicId::status, TopicId::event};
constexpr std::array<TopicId, 2> kSensorsOut = {TopicId::vector_measurement, TopicId::gyro_measurement};
constexpr std::array<TopicId, 2> kEstimatorOut = {TopicId::estimate, TopicId::event};
constexpr std::array<TopicId, 3> kControllerOut = {TopicId::command, TopicId::status, TopicId::event};

constexpr std::array<TopicId, 1> kDynamicsIn = {TopicId::command};
constexpr std::array<TopicId, 1> kSensorsIn = {TopicId::state};
constexpr std::array<TopicId, 3> kEstimatorIn = {TopicId::vector_measurement, TopicId::gyro_measurement,
                                                 TopicId::command};
constexpr std::array<TopicId, 2> kControllerIn = {TopicId::state, TopicId::estimate};

template <std::size_t N>
constexpr std::array<std::string_view, N> names_of(const std::array<TopicId, N>& topics) {
  std::array<std::string_view, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    out[i] = kTopicNames[index_of(topics[i])];
  }
  return out;
}

constexpr auto kDynamicsOutNames = names_of(kDynamicsOut);
constexpr auto kSensorsOutNames = names_of(kSensorsOut);
constexpr auto kEstimatorOutNames = names_of(kEstimatorOut);
constexpr auto kControllerOutNames = names_of(kControllerOut);

}  // namespace

std::optional<ServiceId> service_from_name(std::string_view name) {
  for (const ServiceId id : kServiceIds) {
    if (service_name(id) == name) {
      return id;
    }
  }
  return std::nullopt;
}

std::span<const std::string_view> service_names() { return kServiceNames; }

std::string_view topic_name(TopicId id) { return kTopicNames[index_of(id)]; }

std::span<const std::string_view> topic_names() { return kTopicNames; }

std::optional<TopicId> topic_from_name(std::string_view name) {
  for (const TopicId id : kAllTopics) {
    if (topic_name(id) == name) {
      return id;
    }
  }
  return std::nullopt;
}

std::span<const TopicId> published_topics(ServiceId service) {
  switch (service) {
    case ServiceId::dynamics: return kDynamicsOut;
    case ServiceId::sensors: return kSensorsOut;
    case ServiceId::estimator: return kEstimatorOut;
    case ServiceId::controller: break;
  }
  return kControllerOut;
}

std::span<const std::string_view> published_topic_names(ServiceId service) {
  switch (service) {
    case ServiceId::dynamics: return kDynamicsOutNames;
    case ServiceId::sensors: return kSensorsOutNames;
    case ServiceId::estimator: return kEstimatorOutNames;
    case ServiceId::controller: break;
  }
  return kControllerOutNames;
}

std::span<const TopicId> subscribed_topics(ServiceId service) {
  switch (service) {
    case ServiceId::dynamics: return kDynamicsIn;
    case ServiceId::sensors: return kSensorsIn;
    case ServiceId::estimator: return kEstimatorIn;
    case ServiceId::controller: break;
  }
  return kControllerIn;
}

bool subscribes(ServiceId service, TopicId topic) {
  const auto in = subscribed_topics(service);
  return std::find(in.begin(), in.end(), topic) != in.end();
}

}  // namespace qvsim::messages
