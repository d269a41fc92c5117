#include "support/samples.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace qvsim::bus::testing {
namespace {

using messages::Reason;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Values with a full mantissa, distinct per seed and per slot.
double value(std::uint64_t seed, int slot) {
  return std::sin(1.0 + static_cast<double>(seed) * 0.7381 + slot * 1.913) * 0.5;
}
Eigen::Vector3d vec(std::uint64_t seed, int slot) {
  return {value(seed, slot), value(seed, slot + 1), value(seed, slot + 2)};
}
physics::Quat unit_quat(std::uint64_t seed, int slot) {
  return physics::normalized(physics::quat_from_xyzw(value(seed, slot), value(seed, slot + 1), value(seed, slot + 2),
                                                     1.0 + value(seed, slot + 3)));
}

messages::Header header(std::uint64_t seed) {
  messages::Header h;
  h.seq = 1000 + seed;
  h.tick = 77 + 3 * seed;
  h.sim_time_s = 7.7 + value(seed, 40);
  h.wall_time_ns = 1'767'225'600'123'456'789 + static_cast<std::int64_t>(seed);  // 2026-01-01 and a bit
  h.source = "svc-" + std::to_string(seed);
  return h;
}

/// Collects the names of differing fields.
class Diff final {
 public:
  template <class A>
  void operator()(const char* name, const A& a, const A& b) {
    if (!(a == b)) {
      out_ << ' ' << name;
    }
  }
  void operator()(const char* name, const physics::Quat& a, const physics::Quat& b) {
    (*this)(name, Eigen::Vector4d(a.coeffs()), Eigen::Vector4d(b.coeffs()));
  }
  void operator()(const char* name, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    if (a.rows() != b.rows() || a.cols() != b.cols() || (a.size() > 0 && a != b)) {
      out_ << ' ' << name;
    }
  }
  void operator()(const char* name, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    (*this)(name, Eigen::MatrixXd(a), Eigen::MatrixXd(b));
  }
  void header(const messages::Header& a, const messages::Header& b) {
    (*this)("header.seq", a.seq, b.seq);
    (*this)("header.tick", a.tick, b.tick);
    (*this)("header.sim_time_s", a.sim_time_s, b.sim_time_s);
    (*this)("header.wall_time_ns", a.wall_time_ns, b.wall_time_ns);
    (*this)("header.source", a.source, b.source);
  }
  ::testing::AssertionResult result() const {
    const std::string fields = out_.str();
    if (fields.empty()) {
      return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure() << "fields differ:" << fields;
  }

 private:
  std::ostringstream out_;
};

template <class T>
BadSample<T> bad(std::string label, T sample, Reason reason, bool fits_wire = true) {
  return BadSample<T>{std::move(label), std::move(sample), reason, fits_wire};
}

}  // namespace

template <>
messages::TruthState valid_sample(std::uint64_t seed) {
  messages::TruthState s;
  s.header = header(seed);
  s.q_BN = unit_quat(seed, 0);
  s.omega_BN_B = vec(seed, 4);
  s.h_wheels_B = vec(seed, 7);
  s.has_damper = true;
  s.omega_DN_B = vec(seed, 10);
  s.energy_J = 1.0 + value(seed, 13);
  s.H_N = vec(seed, 14);
  s.newton_iterations = static_cast<std::uint32_t>(3 + seed);
  return s;
}

template <>
messages::VectorMeasurement valid_sample(std::uint64_t seed) {
  messages::VectorMeasurement m;
  m.header = header(seed);
  m.sensor_id = static_cast<std::uint32_t>(11 + seed);
  m.r_N = Eigen::Vector3d(0.5, 0.5, std::sqrt(0.5)) + 0.1 * vec(seed, 0);
  m.b_B = m.r_N.reverse() + 0.01 * vec(seed, 3);
  m.sigma = 0.01 + 0.001 * value(seed, 6);
  return m;
}

template <>
messages::GyroMeasurement valid_sample(std::uint64_t seed) {
  messages::GyroMeasurement m;
  m.header = header(seed);
  m.sensor_id = static_cast<std::uint32_t>(21 + seed);
  m.omega_m_B = vec(seed, 0);
  m.sigma_v = 1e-4 * (1.0 + value(seed, 3));
  m.sigma_u = 1e-6 * (1.0 + value(seed, 4));
  return m;
}

template <>
messages::ActuatorCommand valid_sample(std::uint64_t seed) {
  messages::ActuatorCommand c;
  c.header = header(seed);
  c.apply_tick = c.header.tick + 1;
  c.torque_B = 1e-3 * vec(seed, 0);
  c.wheel_torques = Eigen::VectorXd(4);
  for (Eigen::Index i = 0; i < 4; ++i) {
    c.wheel_torques[i] = 1e-2 * value(seed, 3 + static_cast<int>(i));
  }
  return c;
}

template <>
messages::AttitudeEstimate valid_sample(std::uint64_t seed) {
  messages::AttitudeEstimate e;
  e.header = header(seed);
  e.q_BN = unit_quat(seed, 0);
  e.omega_BN_B = vec(seed, 4);
  e.gyro_bias_B = 1e-3 * vec(seed, 7);
  Eigen::MatrixXd a(6, 6);
  for (Eigen::Index r = 0; r < 6; ++r) {
    for (Eigen::Index c = 0; c < 6; ++c) {
      a(r, c) = value(seed, static_cast<int>(10 + 6 * r + c));
    }
  }
  e.covariance = a * a.transpose() + Eigen::MatrixXd::Identity(6, 6);  // symmetric positive definite
  e.covariance = 0.5 * (e.covariance + e.covariance.transpose()).eval();
  e.is_prediction = true;
  e.last_nis = 2.5 + value(seed, 50);
  e.nis_dof = 6;
  e.updates = 40 + seed;
  e.measurements_used = 80 + seed;
  e.measurements_late = 3 + seed;
  e.measurements_dropped = 1 + seed;
  return e;
}

template <>
messages::ServiceStatus valid_sample(std::uint64_t seed) {
  messages::ServiceStatus s;
  s.header = header(seed);
  s.mode = messages::ServiceMode::degraded;
  s.heartbeat = 5 + seed;
  s.ticks = 500 + seed;
  s.samples_published = 600 + seed;
  s.samples_received = 700 + seed;
  s.samples_rejected = 8 + seed;
  s.deadlines_missed = 9 + seed;
  s.tick_jitter_rms_s = 1e-4 * (1.0 + value(seed, 0));
  s.tick_jitter_max_s = 1e-3 * (1.0 + value(seed, 1));
  return s;
}

template <>
messages::Event valid_sample(std::uint64_t seed) {
  messages::Event e;
  e.header = header(seed);
  e.kind = messages::EventKind::mode_change;
  e.severity = messages::Severity::warning;
  e.code = static_cast<std::uint32_t>(42 + seed);
  e.old_mode = messages::ServiceMode::running;
  e.new_mode = messages::ServiceMode::safe;
  e.text = "estimator entered safe mode\tafter seed " + std::to_string(seed) + "\nsecond line";
  return e;
}

template <>
messages::FaultCommand valid_sample(std::uint64_t seed) {
  messages::FaultCommand f;
  f.header = header(seed);
  f.fault_id = 900 + seed;
  f.target = "sensors";
  switch (seed % 3) {  // the seeds the round trips use (3, 7, 11) carry each number field once
    case 0:
      f.kind = messages::FaultKind::delay;
      f.topic = "qvsim/measurement/vector";
      f.delay_s = 0.25 + 0.1 * value(seed, 0);
      break;
    case 1:
      f.kind = messages::FaultKind::loss;
      f.peer = "estimator";
      f.probability = 0.25 + 0.1 * value(seed, 0);
      break;
    default:
      f.kind = messages::FaultKind::kill;
      f.restart_after_s = 1.5 + value(seed, 0);
      break;
  }
  f.start_tick = 1200 + seed;
  f.duration_ticks = 30 + seed;
  return f;
}

::testing::AssertionResult same(const messages::TruthState& a, const messages::TruthState& b) {
  Diff d;
  d.header(a.header, b.header);
  d("q_BN", a.q_BN, b.q_BN);
  d("omega_BN_B", a.omega_BN_B, b.omega_BN_B);
  d("h_wheels_B", a.h_wheels_B, b.h_wheels_B);
  d("has_damper", a.has_damper, b.has_damper);
  d("omega_DN_B", a.omega_DN_B, b.omega_DN_B);
  d("energy_J", a.energy_J, b.energy_J);
  d("H_N", a.H_N, b.H_N);
  d("newton_iterations", a.newton_iterations, b.newton_iterations);
  return d.result();
}

::testing::AssertionResult same(const messages::VectorMeasurement& a, const messages::VectorMeasurement& b) {
  Diff d;
  d.header(a.header, b.header);
  d("sensor_id", a.sensor_id, b.sensor_id);
  d("b_B", a.b_B, b.b_B);
  d("r_N", a.r_N, b.r_N);
  d("sigma", a.sigma, b.sigma);
  return d.result();
}

::testing::AssertionResult same(const messages::GyroMeasurement& a, const messages::GyroMeasurement& b) {
  Diff d;
  d.header(a.header, b.header);
  d("sensor_id", a.sensor_id, b.sensor_id);
  d("omega_m_B", a.omega_m_B, b.omega_m_B);
  d("sigma_v", a.sigma_v, b.sigma_v);
  d("sigma_u", a.sigma_u, b.sigma_u);
  return d.result();
}

::testing::AssertionResult same(const messages::ActuatorCommand& a, const messages::ActuatorCommand& b) {
  Diff d;
  d.header(a.header, b.header);
  d("apply_tick", a.apply_tick, b.apply_tick);
  d("torque_B", a.torque_B, b.torque_B);
  d("wheel_torques", a.wheel_torques, b.wheel_torques);
  return d.result();
}

::testing::AssertionResult same(const messages::AttitudeEstimate& a, const messages::AttitudeEstimate& b) {
  Diff d;
  d.header(a.header, b.header);
  d("q_BN", a.q_BN, b.q_BN);
  d("omega_BN_B", a.omega_BN_B, b.omega_BN_B);
  d("gyro_bias_B", a.gyro_bias_B, b.gyro_bias_B);
  d("covariance", a.covariance, b.covariance);
  d("is_prediction", a.is_prediction, b.is_prediction);
  d("last_nis", a.last_nis, b.last_nis);
  d("nis_dof", a.nis_dof, b.nis_dof);
  d("updates", a.updates, b.updates);
  d("measurements_used", a.measurements_used, b.measurements_used);
  d("measurements_late", a.measurements_late, b.measurements_late);
  d("measurements_dropped", a.measurements_dropped, b.measurements_dropped);
  return d.result();
}

::testing::AssertionResult same(const messages::ServiceStatus& a, const messages::ServiceStatus& b) {
  Diff d;
  d.header(a.header, b.header);
  d("mode", a.mode, b.mode);
  d("heartbeat", a.heartbeat, b.heartbeat);
  d("ticks", a.ticks, b.ticks);
  d("samples_published", a.samples_published, b.samples_published);
  d("samples_received", a.samples_received, b.samples_received);
  d("samples_rejected", a.samples_rejected, b.samples_rejected);
  d("deadlines_missed", a.deadlines_missed, b.deadlines_missed);
  d("tick_jitter_rms_s", a.tick_jitter_rms_s, b.tick_jitter_rms_s);
  d("tick_jitter_max_s", a.tick_jitter_max_s, b.tick_jitter_max_s);
  return d.result();
}

::testing::AssertionResult same(const messages::Event& a, const messages::Event& b) {
  Diff d;
  d.header(a.header, b.header);
  d("kind", a.kind, b.kind);
  d("severity", a.severity, b.severity);
  d("code", a.code, b.code);
  d("old_mode", a.old_mode, b.old_mode);
  d("new_mode", a.new_mode, b.new_mode);
  d("text", a.text, b.text);
  return d.result();
}

::testing::AssertionResult same(const messages::FaultCommand& a, const messages::FaultCommand& b) {
  Diff d;
  d.header(a.header, b.header);
  d("fault_id", a.fault_id, b.fault_id);
  d("target", a.target, b.target);
  d("topic", a.topic, b.topic);
  d("peer", a.peer, b.peer);
  d("kind", a.kind, b.kind);
  d("probability", a.probability, b.probability);
  d("delay_s", a.delay_s, b.delay_s);
  d("restart_after_s", a.restart_after_s, b.restart_after_s);
  d("start_tick", a.start_tick, b.start_tick);
  d("duration_ticks", a.duration_ticks, b.duration_ticks);
  return d.result();
}

// Each list starts with header defects every topic shares, then the topic's own.
namespace {

template <class T>
std::vector<BadSample<T>> header_defects() {
  std::vector<BadSample<T>> out;
  T s = valid_sample<T>(1);
  s.header.seq = 0;
  out.push_back(bad("seq 0", s, Reason::bad_header));
  s = valid_sample<T>(1);
  s.header.source = "";
  out.push_back(bad("empty source", s, Reason::bad_header));
  s = valid_sample<T>(1);
  s.header.sim_time_s = -1.0;
  out.push_back(bad("negative sim time", s, Reason::bad_timestamp));
  s = valid_sample<T>(1);
  s.header.wall_time_ns = 0;
  out.push_back(bad("unstamped wall clock", s, Reason::bad_timestamp));
  return out;
}

}  // namespace

template <>
std::vector<BadSample<messages::TruthState>> bad_samples() {
  auto out = header_defects<messages::TruthState>();
  auto s = valid_sample<messages::TruthState>(2);
  s.q_BN.coeffs() *= 1.01;
  out.push_back(bad("non-unit q_BN", s, Reason::not_unit_quaternion));
  s = valid_sample<messages::TruthState>(2);
  s.omega_BN_B.y() = kNaN;
  out.push_back(bad("NaN omega", s, Reason::non_finite));
  s = valid_sample<messages::TruthState>(2);
  s.omega_BN_B = Eigen::Vector3d(0.0, 0.0, 100.0);
  out.push_back(bad("100 rad/s", s, Reason::out_of_range));
  s = valid_sample<messages::TruthState>(2);
  s.energy_J = -1.0;
  out.push_back(bad("negative energy", s, Reason::out_of_range));
  s = valid_sample<messages::TruthState>(2);
  s.has_damper = false;
  out.push_back(bad("damper rate without damper", s, Reason::inconsistent));
  return out;
}

template <>
std::vector<BadSample<messages::VectorMeasurement>> bad_samples() {
  auto out = header_defects<messages::VectorMeasurement>();
  auto s = valid_sample<messages::VectorMeasurement>(2);
  s.r_N.setZero();
  out.push_back(bad("zero reference", s, Reason::out_of_range));
  s = valid_sample<messages::VectorMeasurement>(2);
  s.b_B.x() = std::numeric_limits<double>::infinity();
  out.push_back(bad("infinite b", s, Reason::non_finite));
  s = valid_sample<messages::VectorMeasurement>(2);
  s.sigma = -0.1;
  out.push_back(bad("negative sigma", s, Reason::out_of_range));
  s = valid_sample<messages::VectorMeasurement>(2);
  s.b_B *= 1e3;
  out.push_back(bad("b 1000x the reference", s, Reason::out_of_range));
  return out;
}

template <>
std::vector<BadSample<messages::GyroMeasurement>> bad_samples() {
  auto out = header_defects<messages::GyroMeasurement>();
  auto s = valid_sample<messages::GyroMeasurement>(2);
  s.omega_m_B.z() = kNaN;
  out.push_back(bad("NaN rate", s, Reason::non_finite));
  s = valid_sample<messages::GyroMeasurement>(2);
  s.omega_m_B = Eigen::Vector3d(30.0, 0.0, 0.0);
  out.push_back(bad("30 rad/s", s, Reason::out_of_range));
  s = valid_sample<messages::GyroMeasurement>(2);
  s.sigma_u = -1e-6;
  out.push_back(bad("negative sigma_u", s, Reason::out_of_range));
  return out;
}

template <>
std::vector<BadSample<messages::ActuatorCommand>> bad_samples() {
  auto out = header_defects<messages::ActuatorCommand>();
  auto s = valid_sample<messages::ActuatorCommand>(2);
  s.torque_B.x() = kNaN;
  out.push_back(bad("NaN torque", s, Reason::non_finite));
  s = valid_sample<messages::ActuatorCommand>(2);
  s.wheel_torques[2] = 5e3;
  out.push_back(bad("5 kN m wheel torque", s, Reason::out_of_range));
  s = valid_sample<messages::ActuatorCommand>(2);
  s.apply_tick = s.header.tick - 1;
  out.push_back(bad("applies before computed", s, Reason::inconsistent));
  s = valid_sample<messages::ActuatorCommand>(2);
  s.wheel_torques = Eigen::VectorXd::Zero(13);
  out.push_back(bad("13 wheels", s, Reason::bad_size, false));
  return out;
}

template <>
std::vector<BadSample<messages::AttitudeEstimate>> bad_samples() {
  auto out = header_defects<messages::AttitudeEstimate>();
  auto s = valid_sample<messages::AttitudeEstimate>(2);
  s.q_BN.coeffs() *= 0.9;
  out.push_back(bad("non-unit q", s, Reason::not_unit_quaternion));
  s = valid_sample<messages::AttitudeEstimate>(2);
  s.covariance(1, 2) += 0.5;
  out.push_back(bad("asymmetric covariance", s, Reason::bad_covariance));
  s = valid_sample<messages::AttitudeEstimate>(2);
  s.covariance(3, 3) = -1.0;
  out.push_back(bad("negative variance", s, Reason::bad_covariance));
  s = valid_sample<messages::AttitudeEstimate>(2);
  s.covariance = Eigen::MatrixXd::Identity(7, 7);
  out.push_back(bad("7x7 covariance", s, Reason::bad_size));
  s = valid_sample<messages::AttitudeEstimate>(2);
  s.covariance(0, 0) = kNaN;
  out.push_back(bad("NaN covariance", s, Reason::non_finite));
  s = valid_sample<messages::AttitudeEstimate>(2);
  s.measurements_used = s.updates - 1;
  out.push_back(bad("fewer measurements than updates", s, Reason::inconsistent));
  return out;
}

template <>
std::vector<BadSample<messages::ServiceStatus>> bad_samples() {
  auto out = header_defects<messages::ServiceStatus>();
  auto s = valid_sample<messages::ServiceStatus>(2);
  s.mode = static_cast<messages::ServiceMode>(17);
  out.push_back(bad("mode 17", s, Reason::unknown_code));
  s = valid_sample<messages::ServiceStatus>(2);
  s.tick_jitter_max_s = kNaN;
  out.push_back(bad("NaN jitter", s, Reason::non_finite));
  s = valid_sample<messages::ServiceStatus>(2);
  s.tick_jitter_rms_s = 2.0 * s.tick_jitter_max_s;
  out.push_back(bad("rms above max", s, Reason::inconsistent));
  return out;
}

template <>
std::vector<BadSample<messages::Event>> bad_samples() {
  auto out = header_defects<messages::Event>();
  auto s = valid_sample<messages::Event>(2);
  s.kind = static_cast<messages::EventKind>(99);
  out.push_back(bad("kind 99", s, Reason::unknown_code));
  s = valid_sample<messages::Event>(2);
  s.severity = static_cast<messages::Severity>(4);
  out.push_back(bad("severity 4", s, Reason::unknown_code));
  s = valid_sample<messages::Event>(2);
  s.text = "bell\a";
  out.push_back(bad("control character", s, Reason::bad_text));
  s = valid_sample<messages::Event>(2);
  s.new_mode = s.old_mode;
  out.push_back(bad("mode change to the same mode", s, Reason::inconsistent));
  return out;
}

template <>
std::vector<BadSample<messages::FaultCommand>> bad_samples() {
  auto out = header_defects<messages::FaultCommand>();
  auto s = valid_sample<messages::FaultCommand>(2);
  s.kind = static_cast<messages::FaultKind>(12);
  out.push_back(bad("kind 12", s, Reason::unknown_code));
  s = valid_sample<messages::FaultCommand>(2);
  s.target = "";
  out.push_back(bad("no target", s, Reason::bad_text));
  s = valid_sample<messages::FaultCommand>(1);  // a loss
  s.probability = 1.5;
  out.push_back(bad("loss probability 1.5", s, Reason::out_of_range));
  s = valid_sample<messages::FaultCommand>(2);  // a kill
  s.delay_s = 0.5;
  out.push_back(bad("a delay on a kill", s, Reason::out_of_range));
  return out;
}

}  // namespace qvsim::bus::testing
