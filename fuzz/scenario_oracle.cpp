#include "scenario_oracle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <Eigen/Eigenvalues>

namespace qvsim::fuzz {
namespace {

void require(bool holds, const char* what) {
  if (!holds) {
    std::fprintf(stderr, "scenario oracle: %s\n", what);
    std::abort();
  }
}

bool finite_positive(double x) { return std::isfinite(x) && x > 0.0; }

/// Every time in a scenario is ≤ 1e9 s (the largest simulation time a sample may carry).
bool sane_time(double x) { return finite_positive(x) && x <= 1e9; }

bool whole_ticks(double period_s, double tick_s) {
  const double ratio = period_s / tick_s;
  return ratio >= 1.0 - 1e-9 && std::abs(ratio - std::round(ratio)) <= 1e-9 * std::round(ratio);
}

bool unit(const Eigen::Ref<const Eigen::VectorXd>& v) { return v.allFinite() && std::abs(v.norm() - 1.0) <= 1e-12; }

bool spd(const physics::Matrix3d& i) {
  if (!i.allFinite() || (i - i.transpose()).norm() > 1e-12 * i.norm()) {
    return false;
  }
  const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<physics::Matrix3d>(i).eigenvalues();
  return eig.minCoeff() > 0.0;
}

bool finite_signal(const physics::Signal3& s) {
  return s.offset.allFinite() && s.slope.allFinite() && s.amplitude.allFinite() && s.angular_frequency.allFinite() &&
         s.phase.allFinite() && std::isfinite(s.t_ref_s);
}

}  // namespace

void require_located_error(const std::string& what, const std::string& source, const std::string& text) {
  require(what.rfind(source + ":", 0) == 0, "a ConfigError that does not start with the source name");
  const std::size_t digits_at = source.size() + 1;
  std::size_t end = digits_at;
  while (end < what.size() && what[end] >= '0' && what[end] <= '9') {
    ++end;
  }
  require(end > digits_at && end < what.size() && what[end] == ':', "a ConfigError without a line number");
  require(end - digits_at <= 9, "a ConfigError line number of more than 9 digits");
  const long line = std::stol(what.substr(digits_at, end - digits_at));
  const long lines = static_cast<long>(std::count(text.begin(), text.end(), '\n')) + 1;
  require(line >= 1 && line <= lines + 1, "a ConfigError line outside the text");
}

void require_sane(const core::SimScenario& s) {
  const double h = s.dynamics.tick_s;
  require(sane_time(h), "tick_s not in (0, 1e9]");
  require(sane_time(s.duration_s) && whole_ticks(s.duration_s, h), "duration_s not a whole number of ticks");
  require(s.duration_s / h <= 9007199254740992.0, "more than 2^53 ticks");
  require(spd(s.spacecraft.inertia_B), "inertia not symmetric positive definite");
  require(s.spacecraft.wheels.size() >= 3 && s.spacecraft.wheels.size() <= 12, "not 3..12 wheels");
  for (const core::WheelConfig& w : s.spacecraft.wheels) {
    require(unit(w.axis_B), "a wheel axis is not a unit vector");
    require(finite_positive(w.max_torque_N_m) && w.max_torque_N_m <= 1e3, "wheel max torque not in (0, 1e3]");
    require(finite_positive(w.max_momentum_N_m_s) && w.max_momentum_N_m_s <= 1e4,
            "wheel max momentum not in (0, 1e4]");
  }
  if (s.spacecraft.damper) {
    require(finite_positive(s.spacecraft.damper->inertia_kg_m2), "damper inertia not > 0");
    require(std::isfinite(s.spacecraft.damper->damping_N_m_s) && s.spacecraft.damper->damping_N_m_s >= 0.0,
            "damper damping not >= 0");
  }
  require(finite_signal(s.spacecraft.torque_disturbance_B), "a non-finite disturbance signal");
  require(unit(s.initial.q_BN.coeffs()), "initial q_BN not a unit quaternion");
  require(s.initial.omega_BN_B.allFinite() && s.initial.omega_BN_B.norm() <= 20.0, "initial |omega| > 20 rad/s");
  require(h * s.initial.omega_BN_B.norm() <= 0.5, "h |omega0| beyond the VI's step limit");
  require(s.initial.omega_DN_B.allFinite() && h * s.initial.omega_DN_B.norm() <= 0.5,
          "h |omega_D0| beyond the VI's step limit");
  require(static_cast<std::size_t>(s.initial.wheel_momenta_N_m_s.size()) == s.spacecraft.wheels.size(),
          "not one initial momentum per wheel");
  for (std::size_t i = 0; i < s.spacecraft.wheels.size(); ++i) {
    require(std::abs(s.initial.wheel_momenta_N_m_s[static_cast<Eigen::Index>(i)]) <=
                s.spacecraft.wheels[i].max_momentum_N_m_s,
            "a wheel starts beyond its momentum limit");
  }
  require(std::isfinite(s.dynamics.real_time_factor) && s.dynamics.real_time_factor >= 0.0,
          "real_time_factor negative");
  require(s.dynamics.real_time_factor > 0.0 || s.dynamics.lockstep, "nothing paces the run");
  require(s.dynamics.disturbance_psd_rad2_s3 >= 0.0 && s.dynamics.disturbance_psd_rad2_s3 <= 1.0,
          "a disturbance PSD negative, non-finite or above 1 rad²/s³");
  require(s.dynamics.real_time_factor == 0.0 || s.duration_s / s.dynamics.real_time_factor <= 1e9,
          "the run's wall time beyond 1e9 s");
  for (const double t : {s.dynamics.stale_command_timeout_s, s.dynamics.lockstep_timeout_s,
                         s.estimator.deadline_s, s.controller.stale_estimate_timeout_s, s.estimator.h_max_s}) {
    require(sane_time(t), "a timeout not in (0, 1e9]");
  }
  require(std::isfinite(s.estimator.max_lag_s) && s.estimator.max_lag_s >= 0.0 && s.estimator.max_lag_s <= 1e9,
          "max_lag_s not in [0, 1e9]");
  for (const double p : {s.dynamics.status_period_s, s.estimator.output_period_s, s.controller.period_s}) {
    require(sane_time(p) && whole_ticks(p, h), "a period not a whole number of ticks");
  }
  require(s.sensors.vectors.size() >= 2, "fewer than two vector sensors");
  for (const core::VectorSensorConfig& v : s.sensors.vectors) {
    require(unit(v.r_N), "a reference direction is not a unit vector");
    require(finite_positive(v.sigma) && v.sigma < 0.5, "a vector sensor sigma not in (0, 0.5)");
    require(v.bias_B.allFinite() && v.bias_B.norm() <= 1.0, "a vector sensor bias beyond 1");
    require(v.misalignment_rad.allFinite() && v.misalignment_rad.norm() <= 0.1, "a misalignment beyond 0.1 rad");
    require(sane_time(v.period_s) && whole_ticks(v.period_s, h), "a sensor period not a whole number of ticks");
  }
  if (s.sensors.gyro) {
    const core::GyroConfig& g = *s.sensors.gyro;
    require(sane_time(g.period_s) && whole_ticks(g.period_s, h), "the gyro period not a whole number of ticks");
    require(std::isfinite(g.sigma_v_rad_s) && g.sigma_v_rad_s >= 0.0 && g.sigma_v_rad_s * std::sqrt(g.period_s) <= 20.0,
            "gyro sigma_v beyond what a gyro sample may carry");
    require(std::isfinite(g.sigma_u_rad_s2) && g.sigma_u_rad_s2 >= 0.0 && g.sigma_u_rad_s2 <= 20.0,
            "gyro sigma_u beyond what a gyro sample may carry");
    require(g.initial_bias_B.allFinite() && g.initial_bias_B.norm() <= 20.0, "gyro bias beyond 20 rad/s");
  }
  require(std::isfinite(s.estimator.process_noise_q_w) && s.estimator.process_noise_q_w >= 0.0,
          "process noise negative");
  require(finite_positive(s.estimator.sigma_omega0_rad_s), "sigma_omega0 not > 0");
  require(unit(s.controller.target_q_RN.coeffs()), "target_q_RN not a unit quaternion");
  for (const double g : {s.controller.detumble_gain_N_m_s, s.controller.detumble_exit_rate_rad_s,
                         s.controller.pointing_k_N_m, s.controller.pointing_p_N_m_s, s.controller.max_slew_rate_rad_s}) {
    require(finite_positive(g), "a controller gain or rate not > 0");
  }
  require(s.dynamics.stale_command_timeout_s > s.controller.period_s, "command timeout within one control period");
  for (const core::FaultSpec& f : s.faults) {
    require(std::isfinite(f.at_s) && f.at_s >= 0.0 && f.at_s <= 1e9, "a fault time not in [0, 1e9]");
    require(!f.restart_after_s || (std::isfinite(*f.restart_after_s) && *f.restart_after_s >= 0.0 &&
                                   *f.restart_after_s <= 1e9),
            "a restart delay not in [0, 1e9]");
    require(f.type == messages::FaultKind::kill || sane_time(f.duration_s), "a pause not in (0, 1e9]");
  }
  require(sane_time(s.supervision.backoff_s) && sane_time(s.supervision.backoff_max_s), "a backoff not in (0, 1e9]");
  require(s.supervision.max_restarts <= 1000, "more than 1000 restarts");
}

void require_sane(const core::PhysicsScenario& s) {
  if (s.inertia_B) {
    require(spd(*s.inertia_B), "inertia not symmetric positive definite");
  }
  require(finite_signal(s.rotor_momentum_B) && finite_signal(s.torque_ext_B), "a non-finite signal");
  if (s.damper) {
    require(finite_positive(s.damper->inertia_kg_m2), "damper inertia not > 0");
    require(std::isfinite(s.damper->damping_N_m_s) && s.damper->damping_N_m_s >= 0.0, "damper damping not >= 0");
  }
  require(!s.damper_omega0_B || (s.damper && s.damper_omega0_B->allFinite()), "a damper rate without a damper");
  require(!s.q0_BN_xyzw || (s.q0_BN_xyzw->allFinite() && s.q0_BN_xyzw->norm() > 0.0), "a zero initial quaternion");
  require(!s.omega0_B || s.omega0_B->allFinite(), "a non-finite initial rate");
  const core::IntegratorSettings& i = s.integrator;
  // Step and span are the CLI's to combine (it bounds the step count); the VI subdivides or
  // reports a step beyond its limit, so the file only needs them finite and positive.
  require(!i.dt_s || finite_positive(*i.dt_s), "dt_s not > 0");
  require(!i.duration_s || finite_positive(*i.duration_s), "duration_s not > 0");
  require(!i.every || *i.every >= 1, "every < 1");
  require(finite_positive(i.rk45.relative_tolerance) && finite_positive(i.rk45.absolute_tolerance),
          "rk45 tolerances not > 0");
  if (s.inertia_B) {
    core::make_model(s, *s.inertia_B);  // validated already: must not throw
  }
}

}  // namespace qvsim::fuzz
