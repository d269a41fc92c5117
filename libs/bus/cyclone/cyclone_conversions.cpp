#include "bus/cyclone/cyclone_conversions.hpp"

#include <cstdint>

#include "bus/wire_packing.hpp"

namespace qvsim::bus::cyclone {
namespace {

// The IDL bounds and the domain types' limits are the same numbers (char arrays hold bound + 1).
static_assert(sizeof(qvsim_Header::source) == messages::kMaxSourceChars + 1);
static_assert(sizeof(qvsim_Event::text) == messages::kMaxEventTextChars + 1);
static_assert(sizeof(qvsim_FaultCommand::target) == messages::kMaxTargetChars + 1);
static_assert(sizeof(qvsim_FaultCommand::topic) == messages::kMaxTopicChars + 1);
static_assert(sizeof(qvsim_FaultCommand::peer) == messages::kMaxTargetChars + 1);

template <std::size_t N>
void put_text(const std::string& s, char (&out)[N]) {
  wire::put_text(s, out, N - 1);
}

/// The sequence borrows scratch's storage (no release by Cyclone).
void borrow(std::vector<double>& scratch, dds_sequence_double& out) {
  out._buffer = scratch.data();
  out._length = static_cast<std::uint32_t>(scratch.size());
  out._maximum = out._length;
  out._release = false;
}

void to_wire(const messages::Header& in, qvsim_Header& out) {
  out.seq = in.seq;
  out.tick = in.tick;
  out.sim_time_s = in.sim_time_s;
  out.wall_time_ns = in.wall_time_ns;
  put_text(in.source, out.source);
}

void from_wire(const qvsim_Header& in, messages::Header& out) {
  out.seq = in.seq;
  out.tick = in.tick;
  out.sim_time_s = in.sim_time_s;
  out.wall_time_ns = in.wall_time_ns;
  out.source = in.source;
}

}  // namespace

void to_wire(const messages::TruthState& in, qvsim_TruthState& out) {
  to_wire(in.header, out.header);
  wire::put(in.q_BN, out.q_BN);
  wire::put(in.omega_BN_B, out.omega_BN_B);
  wire::put(in.h_wheels_B, out.h_wheels_B);
  out.has_damper = in.has_damper;
  wire::put(in.omega_DN_B, out.omega_DN_B);
  out.energy_J = in.energy_J;
  wire::put(in.H_N, out.H_N);
  out.newton_iterations = in.newton_iterations;
}

void from_wire(const qvsim_TruthState& in, messages::TruthState& out) {
  from_wire(in.header, out.header);
  out.q_BN = wire::quat(in.q_BN);
  out.omega_BN_B = wire::vector3(in.omega_BN_B);
  out.h_wheels_B = wire::vector3(in.h_wheels_B);
  out.has_damper = in.has_damper;
  out.omega_DN_B = wire::vector3(in.omega_DN_B);
  out.energy_J = in.energy_J;
  out.H_N = wire::vector3(in.H_N);
  out.newton_iterations = in.newton_iterations;
}

void to_wire(const messages::VectorMeasurement& in, qvsim_VectorMeasurement& out) {
  to_wire(in.header, out.header);
  out.sensor_id = in.sensor_id;
  wire::put(in.b_B, out.b_B);
  wire::put(in.r_N, out.r_N);
  out.sigma = in.sigma;
}

void from_wire(const qvsim_VectorMeasurement& in, messages::VectorMeasurement& out) {
  from_wire(in.header, out.header);
  out.sensor_id = in.sensor_id;
  out.b_B = wire::vector3(in.b_B);
  out.r_N = wire::vector3(in.r_N);
  out.sigma = in.sigma;
}

void to_wire(const messages::GyroMeasurement& in, qvsim_GyroMeasurement& out) {
  to_wire(in.header, out.header);
  out.sensor_id = in.sensor_id;
  wire::put(in.omega_m_B, out.omega_m_B);
  out.sigma_v = in.sigma_v;
  out.sigma_u = in.sigma_u;
}

void from_wire(const qvsim_GyroMeasurement& in, messages::GyroMeasurement& out) {
  from_wire(in.header, out.header);
  out.sensor_id = in.sensor_id;
  out.omega_m_B = wire::vector3(in.omega_m_B);
  out.sigma_v = in.sigma_v;
  out.sigma_u = in.sigma_u;
}

void to_wire(const messages::ActuatorCommand& in, qvsim_ActuatorCommand& out, std::vector<double>& scratch) {
  to_wire(in.header, out.header);
  out.apply_tick = in.apply_tick;
  wire::put(in.torque_B, out.torque_B);
  scratch.assign(in.wheel_torques.data(), in.wheel_torques.data() + in.wheel_torques.size());
  borrow(scratch, out.wheel_torques);
}

void from_wire(const qvsim_ActuatorCommand& in, messages::ActuatorCommand& out) {
  from_wire(in.header, out.header);
  out.apply_tick = in.apply_tick;
  out.torque_B = wire::vector3(in.torque_B);
  out.wheel_torques =
      Eigen::Map<const Eigen::VectorXd>(in.wheel_torques._buffer, static_cast<Eigen::Index>(in.wheel_torques._length));
}

void to_wire(const messages::AttitudeEstimate& in, qvsim_AttitudeEstimate& out, std::vector<double>& scratch) {
  to_wire(in.header, out.header);
  wire::put(in.q_BN, out.q_BN);
  wire::put(in.omega_BN_B, out.omega_BN_B);
  wire::put(in.gyro_bias_B, out.gyro_bias_B);
  scratch.resize(static_cast<std::size_t>(in.covariance.size()));
  wire::put_row_major(in.covariance, scratch.data());
  borrow(scratch, out.covariance);
  out.is_prediction = in.is_prediction;
  out.last_nis = in.last_nis;
  out.nis_dof = in.nis_dof;
  out.updates = in.updates;
  out.measurements_used = in.measurements_used;
  out.measurements_late = in.measurements_late;
  out.measurements_dropped = in.measurements_dropped;
}

void from_wire(const qvsim_AttitudeEstimate& in, messages::AttitudeEstimate& out) {
  from_wire(in.header, out.header);
  out.q_BN = wire::quat(in.q_BN);
  out.omega_BN_B = wire::vector3(in.omega_BN_B);
  out.gyro_bias_B = wire::vector3(in.gyro_bias_B);
  out.covariance = wire::square_from_row_major(in.covariance._buffer, in.covariance._length);
  out.is_prediction = in.is_prediction;
  out.last_nis = in.last_nis;
  out.nis_dof = in.nis_dof;
  out.updates = in.updates;
  out.measurements_used = in.measurements_used;
  out.measurements_late = in.measurements_late;
  out.measurements_dropped = in.measurements_dropped;
}

void to_wire(const messages::ServiceStatus& in, qvsim_ServiceStatus& out) {
  to_wire(in.header, out.header);
  out.mode = static_cast<std::uint32_t>(in.mode);
  out.heartbeat = in.heartbeat;
  out.ticks = in.ticks;
  out.samples_published = in.samples_published;
  out.samples_received = in.samples_received;
  out.samples_rejected = in.samples_rejected;
  out.deadlines_missed = in.deadlines_missed;
  out.tick_jitter_rms_s = in.tick_jitter_rms_s;
  out.tick_jitter_max_s = in.tick_jitter_max_s;
}

void from_wire(const qvsim_ServiceStatus& in, messages::ServiceStatus& out) {
  from_wire(in.header, out.header);
  out.mode = static_cast<messages::ServiceMode>(in.mode);
  out.heartbeat = in.heartbeat;
  out.ticks = in.ticks;
  out.samples_published = in.samples_published;
  out.samples_received = in.samples_received;
  out.samples_rejected = in.samples_rejected;
  out.deadlines_missed = in.deadlines_missed;
  out.tick_jitter_rms_s = in.tick_jitter_rms_s;
  out.tick_jitter_max_s = in.tick_jitter_max_s;
}

void to_wire(const messages::Event& in, qvsim_Event& out) {
  to_wire(in.header, out.header);
  out.kind = static_cast<std::uint32_t>(in.kind);
  out.severity = static_cast<std::uint32_t>(in.severity);
  out.code = in.code;
  out.old_mode = static_cast<std::uint32_t>(in.old_mode);
  out.new_mode = static_cast<std::uint32_t>(in.new_mode);
  put_text(in.text, out.text);
}

void from_wire(const qvsim_Event& in, messages::Event& out) {
  from_wire(in.header, out.header);
  out.kind = static_cast<messages::EventKind>(in.kind);
  out.severity = static_cast<messages::Severity>(in.severity);
  out.code = in.code;
  out.old_mode = static_cast<messages::ServiceMode>(in.old_mode);
  out.new_mode = static_cast<messages::ServiceMode>(in.new_mode);
  out.text = in.text;
}

void to_wire(const messages::FaultCommand& in, qvsim_FaultCommand& out) {
  to_wire(in.header, out.header);
  out.fault_id = in.fault_id;
  put_text(in.target, out.target);
  put_text(in.topic, out.topic);
  put_text(in.peer, out.peer);
  out.kind = static_cast<std::uint32_t>(in.kind);
  out.probability = in.probability;
  out.delay_s = in.delay_s;
  out.restart_after_s = in.restart_after_s;
  out.start_tick = in.start_tick;
  out.duration_ticks = in.duration_ticks;
}

void from_wire(const qvsim_FaultCommand& in, messages::FaultCommand& out) {
  from_wire(in.header, out.header);
  out.fault_id = in.fault_id;
  out.target = in.target;
  out.topic = in.topic;
  out.peer = in.peer;
  out.kind = static_cast<messages::FaultKind>(in.kind);
  out.probability = in.probability;
  out.delay_s = in.delay_s;
  out.restart_after_s = in.restart_after_s;
  out.start_tick = in.start_tick;
  out.duration_ticks = in.duration_ticks;
}

}  // namespace qvsim::bus::cyclone
