#include "message_codec.hpp"

#include <algorithm>
#include <stdexcept>

namespace qvsim::fuzz {
namespace {

messages::Header read_header(FieldReader& in) {
  messages::Header h;
  h.seq = in.u64();
  h.tick = in.u64();
  h.sim_time_s = in.real();
  h.wall_time_ns = in.i64();
  h.source = in.text();
  return h;
}

void write_header(FieldWriter& out, const messages::Header& h) {
  out.u64(h.seq);
  out.u64(h.tick);
  out.real(h.sim_time_s);
  out.i64(h.wall_time_ns);
  out.text(h.source);
}

Eigen::MatrixXd read_matrix(FieldReader& in) {
  const Eigen::Index n = in.u8() % 11;
  const bool symmetric = in.boolean();
  Eigen::MatrixXd p(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < (symmetric ? i + 1 : n); ++j) {
      p(i, j) = in.real();
      if (symmetric) {
        p(j, i) = p(i, j);
      }
    }
  }
  return p;
}

void write_matrix(FieldWriter& out, const Eigen::MatrixXd& p) {
  if (p.rows() != p.cols() || p.rows() > 10) {
    throw std::invalid_argument("write_matrix: square, at most 10 x 10");
  }
  out.u8(static_cast<std::uint8_t>(p.rows()));
  out.boolean(false);
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    for (Eigen::Index j = 0; j < p.cols(); ++j) {
      out.real(p(i, j));
    }
  }
}

}  // namespace

template <>
messages::TruthState read(FieldReader& in) {
  messages::TruthState m;
  m.header = read_header(in);
  m.q_BN = in.quaternion();
  m.omega_BN_B = in.vector3();
  m.h_wheels_B = in.vector3();
  m.has_damper = in.boolean();
  m.omega_DN_B = in.vector3();
  m.energy_J = in.real();
  m.H_N = in.vector3();
  m.newton_iterations = in.u32();
  return m;
}

void write(FieldWriter& out, const messages::TruthState& m) {
  write_header(out, m.header);
  out.quaternion(m.q_BN);
  out.vector3(m.omega_BN_B);
  out.vector3(m.h_wheels_B);
  out.boolean(m.has_damper);
  out.vector3(m.omega_DN_B);
  out.real(m.energy_J);
  out.vector3(m.H_N);
  out.u32(m.newton_iterations);
}

template <>
messages::VectorMeasurement read(FieldReader& in) {
  messages::VectorMeasurement m;
  m.header = read_header(in);
  m.sensor_id = in.u32();
  m.b_B = in.vector3();
  m.r_N = in.vector3();
  m.sigma = in.real();
  return m;
}

void write(FieldWriter& out, const messages::VectorMeasurement& m) {
  write_header(out, m.header);
  out.u32(m.sensor_id);
  out.vector3(m.b_B);
  out.vector3(m.r_N);
  out.real(m.sigma);
}

template <>
messages::GyroMeasurement read(FieldReader& in) {
  messages::GyroMeasurement m;
  m.header = read_header(in);
  m.sensor_id = in.u32();
  m.omega_m_B = in.vector3();
  m.sigma_v = in.real();
  m.sigma_u = in.real();
  return m;
}

void write(FieldWriter& out, const messages::GyroMeasurement& m) {
  write_header(out, m.header);
  out.u32(m.sensor_id);
  out.vector3(m.omega_m_B);
  out.real(m.sigma_v);
  out.real(m.sigma_u);
}

template <>
messages::AttitudeEstimate read(FieldReader& in) {
  messages::AttitudeEstimate m;
  m.header = read_header(in);
  m.q_BN = in.quaternion();
  m.omega_BN_B = in.vector3();
  m.gyro_bias_B = in.vector3();
  m.covariance = read_matrix(in);
  m.is_prediction = in.boolean();
  m.last_nis = in.real();
  m.nis_dof = in.u32();
  m.updates = in.u64();
  m.measurements_used = in.u64();
  m.measurements_late = in.u64();
  m.measurements_dropped = in.u64();
  return m;
}

void write(FieldWriter& out, const messages::AttitudeEstimate& m) {
  write_header(out, m.header);
  out.quaternion(m.q_BN);
  out.vector3(m.omega_BN_B);
  out.vector3(m.gyro_bias_B);
  write_matrix(out, m.covariance);
  out.boolean(m.is_prediction);
  out.real(m.last_nis);
  out.u32(m.nis_dof);
  out.u64(m.updates);
  out.u64(m.measurements_used);
  out.u64(m.measurements_late);
  out.u64(m.measurements_dropped);
}

template <>
messages::ActuatorCommand read(FieldReader& in) {
  messages::ActuatorCommand m;
  m.header = read_header(in);
  m.apply_tick = in.u64();
  m.torque_B = in.vector3();
  m.wheel_torques = in.reals();
  return m;
}

void write(FieldWriter& out, const messages::ActuatorCommand& m) {
  write_header(out, m.header);
  out.u64(m.apply_tick);
  out.vector3(m.torque_B);
  out.reals(m.wheel_torques);
}

template <>
messages::ServiceStatus read(FieldReader& in) {
  messages::ServiceStatus m;
  m.header = read_header(in);
  m.mode = static_cast<messages::ServiceMode>(in.u32());
  m.heartbeat = in.u64();
  m.ticks = in.u64();
  m.samples_published = in.u64();
  m.samples_received = in.u64();
  m.samples_rejected = in.u64();
  m.deadlines_missed = in.u64();
  m.tick_jitter_rms_s = in.real();
  m.tick_jitter_max_s = in.real();
  return m;
}

void write(FieldWriter& out, const messages::ServiceStatus& m) {
  write_header(out, m.header);
  out.u32(static_cast<std::uint32_t>(m.mode));
  out.u64(m.heartbeat);
  out.u64(m.ticks);
  out.u64(m.samples_published);
  out.u64(m.samples_received);
  out.u64(m.samples_rejected);
  out.u64(m.deadlines_missed);
  out.real(m.tick_jitter_rms_s);
  out.real(m.tick_jitter_max_s);
}

template <>
messages::Event read(FieldReader& in) {
  messages::Event m;
  m.header = read_header(in);
  m.kind = static_cast<messages::EventKind>(in.u32());
  m.severity = static_cast<messages::Severity>(in.u32());
  m.code = in.u32();
  m.old_mode = static_cast<messages::ServiceMode>(in.u32());
  m.new_mode = static_cast<messages::ServiceMode>(in.u32());
  // Event text may be 256 bytes, one more than a length byte counts: a second piece follows.
  m.text = in.text();
  m.text += in.text();
  return m;
}

void write(FieldWriter& out, const messages::Event& m) {
  write_header(out, m.header);
  out.u32(static_cast<std::uint32_t>(m.kind));
  out.u32(static_cast<std::uint32_t>(m.severity));
  out.u32(m.code);
  out.u32(static_cast<std::uint32_t>(m.old_mode));
  out.u32(static_cast<std::uint32_t>(m.new_mode));
  const std::size_t first = std::min<std::size_t>(m.text.size(), 255);
  out.text(m.text.substr(0, first));
  out.text(m.text.substr(first));
}

template <>
messages::FaultCommand read(FieldReader& in) {
  messages::FaultCommand m;
  m.header = read_header(in);
  m.fault_id = in.u64();
  m.target = in.text();
  m.topic = in.text();
  m.peer = in.text();
  m.kind = static_cast<messages::FaultKind>(in.u32());
  m.probability = in.real();
  m.delay_s = in.real();
  m.restart_after_s = in.real();
  m.start_tick = in.u64();
  m.duration_ticks = in.u64();
  return m;
}

void write(FieldWriter& out, const messages::FaultCommand& m) {
  write_header(out, m.header);
  out.u64(m.fault_id);
  out.text(m.target);
  out.text(m.topic);
  out.text(m.peer);
  out.u32(static_cast<std::uint32_t>(m.kind));
  out.real(m.probability);
  out.real(m.delay_s);
  out.real(m.restart_after_s);
  out.u64(m.start_tick);
  out.u64(m.duration_ticks);
}

}  // namespace qvsim::fuzz
