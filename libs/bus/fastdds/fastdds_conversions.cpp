#include "bus/fastdds/fastdds_conversions.hpp"

#include <cstdint>
#include <type_traits>
#include <utility>

#include "bus/wire_packing.hpp"

namespace qvsim::bus::fastdds {
namespace {

// The IDL bounds and the domain types' limits are the same numbers (static checks, so a change
// to one without the other does not build).
static_assert(std::remove_cvref_t<decltype(std::declval<::qvsim::Header>().source())>::max_size ==
              messages::kMaxSourceChars);
static_assert(std::remove_cvref_t<decltype(std::declval<::qvsim::Event>().text())>::max_size ==
              messages::kMaxEventTextChars);
static_assert(std::remove_cvref_t<decltype(std::declval<::qvsim::FaultCommand>().target())>::max_size ==
              messages::kMaxTargetChars);
static_assert(std::remove_cvref_t<decltype(std::declval<::qvsim::FaultCommand>().topic())>::max_size ==
              messages::kMaxTopicChars);
static_assert(std::remove_cvref_t<decltype(std::declval<::qvsim::FaultCommand>().peer())>::max_size ==
              messages::kMaxTargetChars);

void to_wire(const messages::Header& in, ::qvsim::Header& out) {
  out.seq(in.seq);
  out.tick(in.tick);
  out.sim_time_s(in.sim_time_s);
  out.wall_time_ns(in.wall_time_ns);
  out.source(in.source);
}

void from_wire(const ::qvsim::Header& in, messages::Header& out) {
  out.seq = in.seq();
  out.tick = in.tick();
  out.sim_time_s = in.sim_time_s();
  out.wall_time_ns = in.wall_time_ns();
  out.source = in.source().to_string();
}

}  // namespace

void to_wire(const messages::TruthState& in, ::qvsim::TruthState& out) {
  to_wire(in.header, out.header());
  wire::put(in.q_BN, out.q_BN().data());
  wire::put(in.omega_BN_B, out.omega_BN_B().data());
  wire::put(in.h_wheels_B, out.h_wheels_B().data());
  out.has_damper(in.has_damper);
  wire::put(in.omega_DN_B, out.omega_DN_B().data());
  out.energy_J(in.energy_J);
  wire::put(in.H_N, out.H_N().data());
  out.newton_iterations(in.newton_iterations);
}

void from_wire(const ::qvsim::TruthState& in, messages::TruthState& out) {
  from_wire(in.header(), out.header);
  out.q_BN = wire::quat(in.q_BN().data());
  out.omega_BN_B = wire::vector3(in.omega_BN_B().data());
  out.h_wheels_B = wire::vector3(in.h_wheels_B().data());
  out.has_damper = in.has_damper();
  out.omega_DN_B = wire::vector3(in.omega_DN_B().data());
  out.energy_J = in.energy_J();
  out.H_N = wire::vector3(in.H_N().data());
  out.newton_iterations = in.newton_iterations();
}

void to_wire(const messages::VectorMeasurement& in, ::qvsim::VectorMeasurement& out) {
  to_wire(in.header, out.header());
  out.sensor_id(in.sensor_id);
  wire::put(in.b_B, out.b_B().data());
  wire::put(in.r_N, out.r_N().data());
  out.sigma(in.sigma);
}

void from_wire(const ::qvsim::VectorMeasurement& in, messages::VectorMeasurement& out) {
  from_wire(in.header(), out.header);
  out.sensor_id = in.sensor_id();
  out.b_B = wire::vector3(in.b_B().data());
  out.r_N = wire::vector3(in.r_N().data());
  out.sigma = in.sigma();
}

void to_wire(const messages::GyroMeasurement& in, ::qvsim::GyroMeasurement& out) {
  to_wire(in.header, out.header());
  out.sensor_id(in.sensor_id);
  wire::put(in.omega_m_B, out.omega_m_B().data());
  out.sigma_v(in.sigma_v);
  out.sigma_u(in.sigma_u);
}

void from_wire(const ::qvsim::GyroMeasurement& in, messages::GyroMeasurement& out) {
  from_wire(in.header(), out.header);
  out.sensor_id = in.sensor_id();
  out.omega_m_B = wire::vector3(in.omega_m_B().data());
  out.sigma_v = in.sigma_v();
  out.sigma_u = in.sigma_u();
}

void to_wire(const messages::ActuatorCommand& in, ::qvsim::ActuatorCommand& out) {
  to_wire(in.header, out.header());
  out.apply_tick(in.apply_tick);
  wire::put(in.torque_B, out.torque_B().data());
  out.wheel_torques().assign(in.wheel_torques.data(), in.wheel_torques.data() + in.wheel_torques.size());
}

void from_wire(const ::qvsim::ActuatorCommand& in, messages::ActuatorCommand& out) {
  from_wire(in.header(), out.header);
  out.apply_tick = in.apply_tick();
  out.torque_B = wire::vector3(in.torque_B().data());
  out.wheel_torques = Eigen::Map<const Eigen::VectorXd>(in.wheel_torques().data(),
                                                        static_cast<Eigen::Index>(in.wheel_torques().size()));
}

void to_wire(const messages::AttitudeEstimate& in, ::qvsim::AttitudeEstimate& out) {
  to_wire(in.header, out.header());
  wire::put(in.q_BN, out.q_BN().data());
  wire::put(in.omega_BN_B, out.omega_BN_B().data());
  wire::put(in.gyro_bias_B, out.gyro_bias_B().data());
  out.covariance().resize(static_cast<std::size_t>(in.covariance.size()));
  wire::put_row_major(in.covariance, out.covariance().data());
  out.is_prediction(in.is_prediction);
  out.last_nis(in.last_nis);
  out.nis_dof(in.nis_dof);
  out.updates(in.updates);
  out.measurements_used(in.measurements_used);
  out.measurements_late(in.measurements_late);
  out.measurements_dropped(in.measurements_dropped);
}

void from_wire(const ::qvsim::AttitudeEstimate& in, messages::AttitudeEstimate& out) {
  from_wire(in.header(), out.header);
  out.q_BN = wire::quat(in.q_BN().data());
  out.omega_BN_B = wire::vector3(in.omega_BN_B().data());
  out.gyro_bias_B = wire::vector3(in.gyro_bias_B().data());
  out.covariance = wire::square_from_row_major(in.covariance().data(), in.covariance().size());
  out.is_prediction = in.is_prediction();
  out.last_nis = in.last_nis();
  out.nis_dof = in.nis_dof();
  out.updates = in.updates();
  out.measurements_used = in.measurements_used();
  out.measurements_late = in.measurements_late();
  out.measurements_dropped = in.measurements_dropped();
}

void to_wire(const messages::ServiceStatus& in, ::qvsim::ServiceStatus& out) {
  to_wire(in.header, out.header());
  out.mode(static_cast<std::uint32_t>(in.mode));
  out.heartbeat(in.heartbeat);
  out.ticks(in.ticks);
  out.samples_published(in.samples_published);
  out.samples_received(in.samples_received);
  out.samples_rejected(in.samples_rejected);
  out.deadlines_missed(in.deadlines_missed);
  out.tick_jitter_rms_s(in.tick_jitter_rms_s);
  out.tick_jitter_max_s(in.tick_jitter_max_s);
}

void from_wire(const ::qvsim::ServiceStatus& in, messages::ServiceStatus& out) {
  from_wire(in.header(), out.header);
  out.mode = static_cast<messages::ServiceMode>(in.mode());
  out.heartbeat = in.heartbeat();
  out.ticks = in.ticks();
  out.samples_published = in.samples_published();
  out.samples_received = in.samples_received();
  out.samples_rejected = in.samples_rejected();
  out.deadlines_missed = in.deadlines_missed();
  out.tick_jitter_rms_s = in.tick_jitter_rms_s();
  out.tick_jitter_max_s = in.tick_jitter_max_s();
}

void to_wire(const messages::Event& in, ::qvsim::Event& out) {
  to_wire(in.header, out.header());
  out.kind(static_cast<std::uint32_t>(in.kind));
  out.severity(static_cast<std::uint32_t>(in.severity));
  out.code(in.code);
  out.old_mode(static_cast<std::uint32_t>(in.old_mode));
  out.new_mode(static_cast<std::uint32_t>(in.new_mode));
  out.text(in.text);
}

void from_wire(const ::qvsim::Event& in, messages::Event& out) {
  from_wire(in.header(), out.header);
  out.kind = static_cast<messages::EventKind>(in.kind());
  out.severity = static_cast<messages::Severity>(in.severity());
  out.code = in.code();
  out.old_mode = static_cast<messages::ServiceMode>(in.old_mode());
  out.new_mode = static_cast<messages::ServiceMode>(in.new_mode());
  out.text = in.text().to_string();
}

void to_wire(const messages::FaultCommand& in, ::qvsim::FaultCommand& out) {
  to_wire(in.header, out.header());
  out.fault_id(in.fault_id);
  out.target(in.target);
  out.topic(in.topic);
  out.peer(in.peer);
  out.kind(static_cast<std::uint32_t>(in.kind));
  out.probability(in.probability);
  out.delay_s(in.delay_s);
  out.restart_after_s(in.restart_after_s);
  out.start_tick(in.start_tick);
  out.duration_ticks(in.duration_ticks);
}

void from_wire(const ::qvsim::FaultCommand& in, messages::FaultCommand& out) {
  from_wire(in.header(), out.header);
  out.fault_id = in.fault_id();
  out.target = in.target().to_string();
  out.topic = in.topic().to_string();
  out.peer = in.peer().to_string();
  out.kind = static_cast<messages::FaultKind>(in.kind());
  out.probability = in.probability();
  out.delay_s = in.delay_s();
  out.restart_after_s = in.restart_after_s();
  out.start_tick = in.start_tick();
  out.duration_ticks = in.duration_ticks();
}

}  // namespace qvsim::bus::fastdds
