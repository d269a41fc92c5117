#pragma once
// Who is who on the bus (docs/design/architecture.md, "Topics"): the four services, the topics, and which
// service publishes which topic. Defined once here; the scenario loader (which topic a fault may
// name), the services' fault listeners (which writers a fault can reach), the bus (topic names),
// the deployment files and the launcher all take them from this table.
//
//   service     publishes
//   dynamics    qvsim/state, qvsim/status, qvsim/event
//   sensors     qvsim/measurement/vector, qvsim/measurement/gyro
//   estimator   qvsim/estimate, qvsim/event
//   controller  qvsim/command, qvsim/status, qvsim/event
//
// qvsim/fault is published by the launcher and `qvsim fault`, never by a service.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace qvsim::messages {

enum class ServiceId : std::uint8_t { dynamics, sensors, estimator, controller };
inline constexpr std::array kServiceIds = {ServiceId::dynamics, ServiceId::sensors, ServiceId::estimator,
                                           ServiceId::controller};

/// "dynamics", "sensors", "estimator", "controller".
std::string_view service_name(ServiceId id);
std::optional<ServiceId> service_from_name(std::string_view name);
/// The four names in the order of kServiceIds, for messages and choices.
std::span<const std::string_view> service_names();

enum class TopicId : std::uint8_t {
  state,               ///< qvsim/state               TruthState
  vector_measurement,  ///< qvsim/measurement/vector  VectorMeasurement
  gyro_measurement,    ///< qvsim/measurement/gyro    GyroMeasurement
  command,             ///< qvsim/command             ActuatorCommand
  estimate,            ///< qvsim/estimate            AttitudeEstimate
  status,              ///< qvsim/status              ServiceStatus
  event,               ///< qvsim/event               Event
  fault,               ///< qvsim/fault               FaultCommand
};
inline constexpr std::size_t kTopicCount = 8;
inline constexpr std::array<TopicId, kTopicCount> kAllTopics = {
    TopicId::state,    TopicId::vector_measurement, TopicId::gyro_measurement, TopicId::command,
    TopicId::estimate, TopicId::status,             TopicId::event,            TopicId::fault};

constexpr std::size_t index_of(TopicId id) { return static_cast<std::size_t>(id); }

/// The DDS topic name, e.g. "qvsim/state".
std::string_view topic_name(TopicId id);
std::optional<TopicId> topic_from_name(std::string_view name);

/// The topics `service` publishes, in the order of the table above.
std::span<const TopicId> published_topics(ServiceId service);
/// Their names, in the same order.
std::span<const std::string_view> published_topic_names(ServiceId service);

}  // namespace qvsim::messages
