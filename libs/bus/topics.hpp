#pragma once
// The closed set of qvsim topics (docs/design/architecture.md, "Topics"; the names in
// messages/topology.hpp), their domain types, and a compile-time map from type to topic, so
// Writer<T>/Reader<T> exist only for topic types.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <type_traits>

#include "messages/actuator_command.hpp"
#include "messages/attitude_estimate.hpp"
#include "messages/event.hpp"
#include "messages/fault_command.hpp"
#include "messages/gyro_measurement.hpp"
#include "messages/service_status.hpp"
#include "messages/topology.hpp"
#include "messages/truth_state.hpp"
#include "messages/vector_measurement.hpp"

namespace qvsim::bus {

// The topics and their names are messages/topology.hpp's; the bus names them in its own namespace.
using messages::index_of;
using messages::kAllTopics;
using messages::kTopicCount;
using messages::topic_from_name;
using messages::topic_name;
using messages::TopicId;

template <class T>
struct TopicOf;  // defined only for topic types
template <>
struct TopicOf<messages::TruthState> {
  static constexpr TopicId id = TopicId::state;
};
template <>
struct TopicOf<messages::VectorMeasurement> {
  static constexpr TopicId id = TopicId::vector_measurement;
};
template <>
struct TopicOf<messages::GyroMeasurement> {
  static constexpr TopicId id = TopicId::gyro_measurement;
};
template <>
struct TopicOf<messages::ActuatorCommand> {
  static constexpr TopicId id = TopicId::command;
};
template <>
struct TopicOf<messages::AttitudeEstimate> {
  static constexpr TopicId id = TopicId::estimate;
};
template <>
struct TopicOf<messages::ServiceStatus> {
  static constexpr TopicId id = TopicId::status;
};
template <>
struct TopicOf<messages::Event> {
  static constexpr TopicId id = TopicId::event;
};
template <>
struct TopicOf<messages::FaultCommand> {
  static constexpr TopicId id = TopicId::fault;
};

template <class T>
concept TopicType = requires {
  TopicOf<T>::id;
};

/// Calls fn(std::type_identity<T>{}) with the domain type T of the topic; backends use it to
/// turn a run-time TopicId into their typed endpoint templates.
template <class Fn>
decltype(auto) visit_topic(TopicId id, Fn&& fn) {
  switch (id) {
    case TopicId::state:
      return fn(std::type_identity<messages::TruthState>{});
    case TopicId::vector_measurement:
      return fn(std::type_identity<messages::VectorMeasurement>{});
    case TopicId::gyro_measurement:
      return fn(std::type_identity<messages::GyroMeasurement>{});
    case TopicId::command:
      return fn(std::type_identity<messages::ActuatorCommand>{});
    case TopicId::estimate:
      return fn(std::type_identity<messages::AttitudeEstimate>{});
    case TopicId::status:
      return fn(std::type_identity<messages::ServiceStatus>{});
    case TopicId::event:
      return fn(std::type_identity<messages::Event>{});
    case TopicId::fault:
      break;
  }
  return fn(std::type_identity<messages::FaultCommand>{});
}

}  // namespace qvsim::bus
