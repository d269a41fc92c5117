#pragma once
// Who is who on the bus (docs/design/architecture.md, "Topics"): the four services, the topics, and which
// service publishes and subscribes to which topic. Defined once here; the scenario loader (which
// topic a fault may name), the services' fault listeners (which writers a fault can reach), the bus
// (topic names, the security grants), the deployment files and the launcher (which service
// receives a faulted topic) all take them from this table.
//
//   service     publishes                                subscribes (its inputs)
//   dynamics    qvsim/state, qvsim/status, qvsim/event   qvsim/command
//   sensors     qvsim/measurement/vector, .../gyro       qvsim/state
//   estimator   qvsim/estimate, qvsim/event              qvsim/measurement/vector, .../gyro,
//                                                        qvsim/command (with estimator.known_inputs;
//                                                        granted always)
//   controller  qvsim/command, qvsim/status, qvsim/event qvsim/state or qvsim/estimate (state
//                                                        with controller.use_truth; both granted)
// Besides its inputs every service reads qvsim/event (the launcher's stop and fault-release
// events) and qvsim/fault (its FaultListener), and writes qvsim/event (the FaultListener's
// reports): kEveryServiceReads, kEveryServiceWrites.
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

/// The names in the order of kServiceIds (constexpr, for tables built at compile time).
inline constexpr std::array<std::string_view, kServiceIds.size()> kServiceNames = {"dynamics", "sensors", "estimator",
                                                                                   "controller"};

/// "dynamics", "sensors", "estimator", "controller" (NUL-terminated literals: data() is a C string).
constexpr std::string_view service_name(ServiceId id) { return kServiceNames[static_cast<std::size_t>(id)]; }
std::optional<ServiceId> service_from_name(std::string_view name);
/// The four names in the order of kServiceIds, for messages and choices.
std::span<const std::string_view> service_names();

/// The recorder's name: its participant, its summary (recorder.json), its security identity. Not
/// a ServiceId: it publishes nothing and no service depends on it.
inline constexpr std::string_view kRecorderName = "recorder";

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
/// The eight names in the order of kAllTopics, for messages and choices.
std::span<const std::string_view> topic_names();

/// The topics `service` publishes, in the order of the table above.
std::span<const TopicId> published_topics(ServiceId service);
/// Their names, in the same order.
std::span<const std::string_view> published_topic_names(ServiceId service);

/// The topics `service` takes as inputs (the table above), in the order of kAllTopics.
std::span<const TopicId> subscribed_topics(ServiceId service);
/// Whether `service` takes `topic` as an input.
bool subscribes(ServiceId service, TopicId topic);

/// What every service reads and writes besides the table's topics (see above).
inline constexpr std::array kEveryServiceReads = {TopicId::event, TopicId::fault};
inline constexpr std::array kEveryServiceWrites = {TopicId::event};

}  // namespace qvsim::messages
