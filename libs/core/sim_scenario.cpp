#include "core/sim_scenario.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <Eigen/SVD>
#include <yaml-cpp/yaml.h>

#include "core/physics_scenario.hpp"
#include "core/tick_schedule.hpp"
#include "core/yaml_config.hpp"
#include "messages/actuator_command.hpp"
#include "messages/topology.hpp"
#include "messages/fault_command.hpp"
#include "messages/validation.hpp"

namespace qvsim::core {
namespace {

using physics::Vector3d;

// A hand-written unit vector or quaternion ([0, 0, 0.7071, 0.7071]) is normalised; anything
// further from unit is more likely a typo than rounding, and is refused.
constexpr double kUnitTolerance = 1e-3;
// The command's wheel sequence bound (idl/qvsim.idl).
constexpr std::size_t kMaxWheels = messages::kMaxWheels;
// The bounds every published sample must keep (messages/validation.hpp): a scenario whose own
// settings broke them would have its samples rejected by every subscriber.
const messages::ValidationLimits kSampleLimits;
// Every time in the file (duration, periods, timeouts, lags): at most the longest simulation
// time a sample may carry (about 32 years), which also keeps every time, and every wall-clock
// wait derived from one, in range as integer nanoseconds.
const double kMaxTime_s = kSampleLimits.max_sim_time_s;
// Tick counts stay exact in double arithmetic (t = k h) up to 2^53.
// Readers besides the services' own that a deployment may add (qvsim run adds one monitor).
constexpr long kMaxMonitorStateReaders = 64;
// The highest SCHED_FIFO priority (sched_get_priority_max on Linux).
constexpr long kMaxFifoPriority = 99;
// Restarts of one service before the launcher gives up (a larger count is a typo, and would
// not fit the 32-bit counter).
constexpr long kMaxRestarts = 1000;
// Largest rotation per tick the VI is asked to take at the initial rate (vi_spec §7 feasibility
// is φ·φ ≤ ½; this keeps a wide margin for the rate to grow under control torques).
constexpr double kMaxRotationPerTick_rad = 0.5;
// dynamics.disturbance_torque's angular-acceleration PSD, rad²/s³: more is a typo (the estimator's
// reference q_w is 1e-10, mekf_spec §6.4), and it keeps √(q/h) finite for every tick.
constexpr double kMaxDisturbancePsd = 1.0;
// Two reference directions closer than this (sin of the angle) leave TRIAD ill-conditioned.
constexpr double kMinSinBetweenReferences = 0.05;

/// A number as a person would write it ("0.01", not std::to_string's "0.010000").
std::string num(double x) {
  std::ostringstream out;
  out.precision(12);
  out << x;
  return out.str();
}

/// A unit vector from a near-unit one (see kUnitTolerance).
Vector3d unit_vector(const ConfigMap& map, std::string_view key) {
  const Vector3d v = map.vector3(key);
  if (std::abs(v.norm() - 1.0) > kUnitTolerance) {
    map.fail(key, "must be a unit vector (norm " + num(v.norm()) + ")");
  }
  return v.normalized();
}

physics::Quat unit_quaternion(const ConfigMap& map, std::string_view key) {
  const std::vector<double> c = map.numbers(key, {4});
  const physics::Vector4d xyzw(c[0], c[1], c[2], c[3]);
  if (std::abs(xyzw.norm() - 1.0) > kUnitTolerance) {
    map.fail(key, "must be a unit quaternion [x, y, z, w] (norm " + num(xyzw.norm()) + ")");
  }
  return physics::quat_from_xyzw(xyzw.normalized());
}

bool boolean(const ConfigMap& map, std::string_view key, bool fallback) {
  const std::optional<std::string> text = map.optional_choice(key, {"true", "false"});
  return text ? *text == "true" : fallback;
}

double positive_or(const ConfigMap& map, std::string_view key, double fallback) {
  return map.optional_number(key, Bound::positive).value_or(fallback);
}

double non_negative_or(const ConfigMap& map, std::string_view key, double fallback) {
  return map.optional_number(key, Bound::non_negative).value_or(fallback);
}

/// `value`, read from `key`, unless it exceeds `max`; `what` names the quantity and its limit.
double at_most(const ConfigMap& map, std::string_view key, double value, double max, std::string_view what) {
  if (value > max) {
    map.fail(key, "must be at most " + num(max) + " (" + std::string(what) + "), got " + num(value));
  }
  return value;
}

/// A time in seconds: > 0 (or >= 0 with Bound::non_negative) and at most kMaxTime_s.
double seconds_or(const ConfigMap& map, std::string_view key, double fallback, Bound bound = Bound::positive) {
  return at_most(map, key, map.optional_number(key, bound).value_or(fallback), kMaxTime_s,
                 "s, the longest simulation time a sample may carry");
}

/// Why `period` is no usable number of ticks (at least one, on the grid: core::grid_ticks);
/// nullopt if it is one.
std::optional<std::string> not_whole_ticks(double period, double tick_s) {
  if (const std::optional<std::uint64_t> n = grid_ticks(period, tick_s); n && *n >= 1) {
    return std::nullopt;
  }
  const double ratio = period / tick_s;
  if (std::round(ratio) > static_cast<double>(kMaxGridTicks)) {
    return "is more than 2^53 ticks of dynamics.tick_s = " + num(tick_s) + " s (tick counts would be inexact)";
  }
  return "must be a whole multiple of dynamics.tick_s = " + num(tick_s) + " s (got " + num(period) + " s = " +
         num(ratio) + " ticks)";
}

/// A period that must be a whole number (≥ 1) of ticks.
double period_or(const ConfigMap& map, std::string_view key, double fallback, double tick_s) {
  const double period = seconds_or(map, key, fallback);
  if (const std::optional<std::string> why = not_whole_ticks(period, tick_s)) {
    map.fail(key, *why);
  }
  return period;
}

void read_wheels(const ConfigMap& sc, SpacecraftConfig& out) {
  const ConfigMap wheels = sc.map("wheels");
  const std::vector<std::string> names = wheels.keys();
  if (names.size() < 3 || names.size() > kMaxWheels) {
    sc.fail("wheels", "expected 3 to " + std::to_string(kMaxWheels) + " wheels, got " + std::to_string(names.size()));
  }
  Eigen::Matrix3Xd axes(3, static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const ConfigMap w = wheels.map(names[i]);
    w.allow_only({"axis_B", "max_torque_N_m", "max_momentum_N_m_s"});
    WheelConfig wheel;
    wheel.axis_B = unit_vector(w, "axis_B");
    wheel.max_torque_N_m = at_most(w, "max_torque_N_m", w.number("max_torque_N_m", Bound::positive),
                                   kSampleLimits.max_torque_N_m, "N m, the largest torque a command may carry");
    wheel.max_momentum_N_m_s =
        at_most(w, "max_momentum_N_m_s", w.number("max_momentum_N_m_s", Bound::positive),
                kSampleLimits.max_momentum_N_m_s, "N m s, the largest momentum a truth sample may carry");
    axes.col(static_cast<Eigen::Index>(i)) = wheel.axis_B;
    out.wheels.push_back(wheel);
  }
  // Three-axis control needs axes that span space; the controller maps torques through the
  // pseudo-inverse of this matrix, whose conditioning is the smallest singular value.
  const double sigma_min = Eigen::JacobiSVD<Eigen::Matrix3Xd>(axes).singularValues().minCoeff();
  if (sigma_min < 0.1) {
    sc.fail("wheels", "the wheel axes must span three dimensions (smallest singular value " + num(sigma_min) + ")");
  }
}

void read_spacecraft(const ConfigMap& sc, SpacecraftConfig& out) {
  sc.allow_only({"inertia_kg_m2", "wheels", "damper", "torque_disturbance_N_m"});
  out.inertia_B = read_inertia(sc, "inertia_kg_m2");
  read_wheels(sc, out);
  if (const auto damper = sc.optional_map("damper")) {
    damper->allow_only({"inertia_kg_m2", "damping_N_m_s"});
    out.damper = physics::KaneDamper{damper->number("inertia_kg_m2", Bound::positive),
                                     damper->number("damping_N_m_s", Bound::non_negative)};
  }
  if (sc.contains("torque_disturbance_N_m")) {
    out.torque_disturbance_B = read_signal(sc, "torque_disturbance_N_m");
  }
}

void read_initial(const ConfigMap& init, const SpacecraftConfig& sc, double tick_s, InitialConfig& out) {
  init.allow_only({"q_BN", "omega_BN_B_rad_s", "wheel_momenta_N_m_s", "omega_DN_B_rad_s"});
  if (init.contains("q_BN")) {
    out.q_BN = unit_quaternion(init, "q_BN");
  }
  out.omega_BN_B = init.optional_vector3("omega_BN_B_rad_s").value_or(Vector3d::Zero());
  if (tick_s * out.omega_BN_B.norm() > kMaxRotationPerTick_rad) {
    init.fail("omega_BN_B_rad_s", "too fast for the tick: h·|ω0| = " + num(tick_s * out.omega_BN_B.norm()) + " rad > " +
                                      num(kMaxRotationPerTick_rad) + " (lower dynamics.tick_s)");
  }
  at_most(init, "omega_BN_B_rad_s", out.omega_BN_B.norm(), kSampleLimits.max_rate_rad_s,
          "|omega| in rad/s, the largest body rate a truth sample may carry");
  const std::size_t n = sc.wheels.size();
  out.wheel_momenta_N_m_s = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  if (init.contains("wheel_momenta_N_m_s")) {
    const std::vector<double> h = init.numbers("wheel_momenta_N_m_s", {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
    if (h.size() != n) {
      init.fail("wheel_momenta_N_m_s",
                "expected one momentum per wheel (" + std::to_string(n) + "), got " + std::to_string(h.size()));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (std::abs(h[i]) > sc.wheels[i].max_momentum_N_m_s) {
        init.fail("wheel_momenta_N_m_s", "wheel " + std::to_string(i) + " starts beyond its max_momentum_N_m_s");
      }
      out.wheel_momenta_N_m_s[static_cast<Eigen::Index>(i)] = h[i];
    }
  }
  if (init.contains("omega_DN_B_rad_s") && !sc.damper) {
    init.fail("omega_DN_B_rad_s", "given without spacecraft.damper");
  }
  out.omega_DN_B = init.optional_vector3("omega_DN_B_rad_s").value_or(out.omega_BN_B);
  at_most(init, "omega_DN_B_rad_s", out.omega_DN_B.norm(), kSampleLimits.max_rate_rad_s,
          "|omega_D| in rad/s, the largest damper rate a truth sample may carry");
  if (tick_s * out.omega_DN_B.norm() > kMaxRotationPerTick_rad) {
    init.fail("omega_DN_B_rad_s", "too fast for the tick: h·|ω_D0| = " + num(tick_s * out.omega_DN_B.norm()) +
                                      " rad > " + num(kMaxRotationPerTick_rad) + " (lower dynamics.tick_s)");
  }
}

void read_dynamics(const ConfigMap& dyn, DynamicsConfig& out) {
  dyn.allow_only(
      {"tick_s", "real_time_factor", "lockstep", "stale_command_timeout_s", "status_period_s", "lockstep_timeout_s",
       "monitor_state_readers", "monitor_estimate_readers", "monitor_measurement_readers", "monitor_command_readers",
       "checkpoint_every_ticks", "state_publish_every_ticks", "spin_margin_s",
       "fifo_priority", "disturbance_torque"});
  out.tick_s = seconds_or(dyn, "tick_s", out.tick_s);
  out.real_time_factor = non_negative_or(dyn, "real_time_factor", out.real_time_factor);
  out.lockstep = boolean(dyn, "lockstep", out.lockstep);
  out.stale_command_timeout_s = seconds_or(dyn, "stale_command_timeout_s", out.stale_command_timeout_s);
  out.status_period_s = period_or(dyn, "status_period_s", out.status_period_s, out.tick_s);
  out.lockstep_timeout_s = seconds_or(dyn, "lockstep_timeout_s", out.lockstep_timeout_s);
  const auto monitor_readers = [&dyn](const char* key, std::uint32_t fallback) {
    const long monitors = dyn.optional_integer(key, 0).value_or(fallback);
    if (monitors > kMaxMonitorStateReaders) {
      dyn.fail(key, "must be at most " + std::to_string(kMaxMonitorStateReaders) + ", got " + std::to_string(monitors) +
                        " (the start would wait for readers that never come)");
    }
    return static_cast<std::uint32_t>(monitors);
  };
  out.monitor_state_readers = monitor_readers("monitor_state_readers", out.monitor_state_readers);
  out.monitor_estimate_readers = monitor_readers("monitor_estimate_readers", out.monitor_estimate_readers);
  out.monitor_measurement_readers = monitor_readers("monitor_measurement_readers", out.monitor_measurement_readers);
  out.monitor_command_readers = monitor_readers("monitor_command_readers", out.monitor_command_readers);
  out.checkpoint_every_ticks = static_cast<std::uint64_t>(
      dyn.optional_integer("checkpoint_every_ticks", 0).value_or(static_cast<long>(out.checkpoint_every_ticks)));
  out.state_publish_every_ticks = static_cast<std::uint64_t>(
      dyn.optional_integer("state_publish_every_ticks", 1).value_or(static_cast<long>(out.state_publish_every_ticks)));
  const long fifo = dyn.optional_integer("fifo_priority", 0).value_or(out.fifo_priority);
  if (fifo > kMaxFifoPriority) {
    dyn.fail("fifo_priority", "must be at most " + std::to_string(kMaxFifoPriority) + " (SCHED_FIFO), got " +
                                  std::to_string(fifo));
  }
  out.fifo_priority = static_cast<int>(fifo);
  if (!out.lockstep && out.real_time_factor == 0.0) {
    dyn.fail("real_time_factor", "must be > 0 without lockstep (nothing else would pace the run)");
  }
  out.spin_margin_s = non_negative_or(dyn, "spin_margin_s", out.spin_margin_s);
  if (dyn.contains("spin_margin_s") && out.real_time_factor > 0.0 &&
      out.spin_margin_s >= out.tick_s / out.real_time_factor) {
    dyn.fail("spin_margin_s", "must be below one tick of wall clock, tick_s / real_time_factor = " +
                                  num(out.tick_s / out.real_time_factor) + " s (got " + num(out.spin_margin_s) + ")");
  }
  if (const auto disturbance = dyn.optional_map("disturbance_torque")) {
    disturbance->allow_only({"angular_acceleration_psd_rad2_s3"});
    out.disturbance_psd_rad2_s3 =
        at_most(*disturbance, "angular_acceleration_psd_rad2_s3",
                disturbance->number("angular_acceleration_psd_rad2_s3", Bound::non_negative), kMaxDisturbancePsd,
                "rad²/s³: a rate random walk of 1 rad/s per √s, far past any spacecraft's disturbance");
  }
}

void read_sensors(const ConfigMap& sensors, double tick_s, SensorsConfig& out) {
  sensors.allow_only({"vectors", "gyro"});
  const ConfigMap vectors = sensors.map("vectors");
  const std::vector<std::string> names = vectors.keys();
  for (const std::string& name : names) {
    const ConfigMap v = vectors.map(name);
    v.allow_only({"sensor_id", "r_N", "sigma", "bias_B", "misalignment_rad", "period_s"});
    VectorSensorConfig s;
    s.name = name;
    const long id = v.integer("sensor_id", 0);
    if (id > 0xFFFFFFFFL) {
      v.fail("sensor_id", "must fit in 32 bits");
    }
    s.sensor_id = static_cast<std::uint32_t>(id);
    for (const VectorSensorConfig& other : out.vectors) {
      if (other.sensor_id == s.sensor_id) {
        v.fail("sensor_id", "already used by sensor '" + other.name + "'");
      }
    }
    s.r_N = unit_vector(v, "r_N");
    s.sigma = v.number("sigma", Bound::positive);
    if (s.sigma >= 0.5) {
      v.fail("sigma", "must be < 0.5 (a unit reference under noise that large carries no direction)");
    }
    s.bias_B = v.optional_vector3("bias_B").value_or(Vector3d::Zero());
    at_most(v, "bias_B", s.bias_B.norm(), 1.0, "|bias| against the unit reference, which a larger one would swamp");
    s.misalignment_rad = v.optional_vector3("misalignment_rad").value_or(Vector3d::Zero());
    if (s.misalignment_rad.norm() > 0.1) {
      v.fail("misalignment_rad", "must be a small rotation (|m| <= 0.1 rad)");
    }
    s.period_s = period_or(v, "period_s", s.period_s, tick_s);
    out.vectors.push_back(s);
  }
  if (out.vectors.size() < 2) {
    sensors.fail("vectors",
                 "at least two vector sensors are needed (TRIAD), got " + std::to_string(out.vectors.size()));
  }
  bool spanning = false;
  for (std::size_t i = 0; i < out.vectors.size(); ++i) {
    for (std::size_t j = i + 1; j < out.vectors.size(); ++j) {
      spanning = spanning || out.vectors[i].r_N.cross(out.vectors[j].r_N).norm() >= kMinSinBetweenReferences;
    }
  }
  if (!spanning) {
    sensors.fail("vectors", "the reference directions r_N are all (anti)parallel: attitude is unobservable");
  }
  if (const auto gyro = sensors.optional_map("gyro")) {
    gyro->allow_only({"enabled", "period_s", "sigma_v_rad_s", "sigma_u_rad_s2", "initial_bias_B_rad_s"});
    GyroConfig g;
    g.period_s = period_or(*gyro, "period_s", g.period_s, tick_s);
    g.sigma_v_rad_s = non_negative_or(*gyro, "sigma_v_rad_s", g.sigma_v_rad_s);
    // A sample carries σ_v·√period (the angle random walk); the gyro validator bounds it.
    at_most(*gyro, "sigma_v_rad_s", g.sigma_v_rad_s, kSampleLimits.max_rate_rad_s / std::sqrt(g.period_s),
            "rad/s: sigma_v_rad_s * sqrt(period_s) is the noise a gyro sample carries, at most " +
                num(kSampleLimits.max_rate_rad_s));
    g.sigma_u_rad_s2 = at_most(*gyro, "sigma_u_rad_s2", non_negative_or(*gyro, "sigma_u_rad_s2", g.sigma_u_rad_s2),
                               kSampleLimits.max_rate_rad_s, "rad/s^1.5, the largest rate random walk a gyro sample may carry");
    g.initial_bias_B = gyro->optional_vector3("initial_bias_B_rad_s").value_or(Vector3d::Zero());
    at_most(*gyro, "initial_bias_B_rad_s", g.initial_bias_B.norm(), kSampleLimits.max_rate_rad_s,
            "|bias| in rad/s, the largest rate a gyro sample may carry");
    if (boolean(*gyro, "enabled", true)) {
      out.gyro = g;
    }
  }
}

void read_estimator(const ConfigMap& est, double tick_s, EstimatorConfig& out) {
  est.allow_only(
      {"filter", "process_noise_q_w", "h_max_s", "max_lag_s", "sigma_omega0_rad_s", "output_period_s", "deadline_s",
       "known_inputs"});
  static const auto filters = [] {  // the ids of estimation/filter_registry.hpp, in its order
    std::array<std::string_view, estimation::kFilterIds.size()> names;
    std::transform(estimation::kFilterIds.begin(), estimation::kFilterIds.end(), names.begin(), estimation::filter_name);
    return names;
  }();
  if (const auto filter = est.optional_choice("filter", filters)) {
    out.filter = estimation::parse_filter(*filter);
  }
  out.process_noise_q_w = non_negative_or(est, "process_noise_q_w", out.process_noise_q_w);
  out.h_max_s = seconds_or(est, "h_max_s", out.h_max_s);
  out.max_lag_s = seconds_or(est, "max_lag_s", out.max_lag_s, Bound::non_negative);
  out.sigma_omega0_rad_s = at_most(est, "sigma_omega0_rad_s", positive_or(est, "sigma_omega0_rad_s", out.sigma_omega0_rad_s),
                                   kSampleLimits.max_rate_rad_s, "rad/s, the largest rate an estimate may carry");
  out.output_period_s = period_or(est, "output_period_s", out.output_period_s, tick_s);
  out.deadline_s = seconds_or(est, "deadline_s", out.deadline_s);
  out.known_inputs = boolean(est, "known_inputs", out.known_inputs);
}

void read_controller(const ConfigMap& ctl, double tick_s, ControllerConfig& out) {
  ctl.allow_only({"period_s", "use_truth", "detumble_gain_N_m_s", "detumble_exit_rate_rad_s", "target_q_RN",
                  "pointing_k_N_m", "pointing_p_N_m_s", "max_slew_rate_rad_s", "stale_estimate_timeout_s"});
  out.period_s = period_or(ctl, "period_s", out.period_s, tick_s);
  out.use_truth = boolean(ctl, "use_truth", out.use_truth);
  out.detumble_gain_N_m_s = positive_or(ctl, "detumble_gain_N_m_s", out.detumble_gain_N_m_s);
  out.detumble_exit_rate_rad_s =
      at_most(ctl, "detumble_exit_rate_rad_s", positive_or(ctl, "detumble_exit_rate_rad_s", out.detumble_exit_rate_rad_s),
              kSampleLimits.max_rate_rad_s, "rad/s, the largest rate an estimate may carry");
  if (ctl.contains("target_q_RN")) {
    out.target_q_RN = unit_quaternion(ctl, "target_q_RN");
  }
  out.pointing_k_N_m = positive_or(ctl, "pointing_k_N_m", out.pointing_k_N_m);
  out.pointing_p_N_m_s = positive_or(ctl, "pointing_p_N_m_s", out.pointing_p_N_m_s);
  out.max_slew_rate_rad_s =
      at_most(ctl, "max_slew_rate_rad_s", positive_or(ctl, "max_slew_rate_rad_s", out.max_slew_rate_rad_s),
              kSampleLimits.max_rate_rad_s, "rad/s, the largest body rate a truth sample may carry");
  out.stale_estimate_timeout_s = seconds_or(ctl, "stale_estimate_timeout_s", out.stale_estimate_timeout_s);
}

/// Wall-clock allowance for a restarted service to start, rediscover its peers and catch up.
constexpr double kRestartAllowanceS = 5.0;

/// A topic the target publishes (messages/topology.hpp).
std::string published_topic(const ConfigMap& f, const std::string& target) {
  return f.choice("topic", messages::published_topic_names(*messages::service_from_name(target)));
}

// Longest delay the shim holds a sample for (messages::kMaxFaultDelay_s).
constexpr double kMaxDelayS = messages::kMaxFaultDelay_s;

messages::FaultKind fault_type(const ConfigMap& f) {
  static const auto names = [] {
    std::array<std::string_view, messages::kInjectableFaultKinds.size()> out;
    std::transform(messages::kInjectableFaultKinds.begin(), messages::kInjectableFaultKinds.end(), out.begin(),
                   messages::fault_kind_name);
    return out;
  }();
  const std::string t = f.choice("type", names);
  return *std::find_if(messages::kInjectableFaultKinds.begin(), messages::kInjectableFaultKinds.end(),
                       [&t](messages::FaultKind k) { return t == messages::fault_kind_name(k); });
}

void read_faults(const ConfigMap& faults, double tick_s, std::vector<FaultSpec>& out) {
  for (const std::string& name : faults.keys()) {
    const ConfigMap f = faults.map(name);
    FaultSpec spec;
    spec.name = name;
    spec.type = fault_type(f);
    using T = messages::FaultKind;
    switch (spec.type) {
      case T::kill: f.allow_only({"type", "target", "at_s", "restart_after_s"}); break;
      case T::pause: f.allow_only({"type", "target", "at_s", "duration_s"}); break;
      case T::delay: f.allow_only({"type", "target", "topic", "at_s", "duration_s", "delay_s"}); break;
      case T::drop:
      case T::duplicate:
      case T::reorder: f.allow_only({"type", "target", "topic", "at_s", "duration_s", "probability"}); break;
      case T::loss: f.allow_only({"type", "target", "peer", "at_s", "duration_s", "percent"}); break;
      case T::partition: f.allow_only({"type", "target", "at_s", "duration_s"}); break;
      case T::clear: break;  // not a scenario fault: fault_type() never returns it
    }
    spec.target = f.choice("target", messages::service_names());
    spec.at_s = f.number("at_s", Bound::non_negative);
    if (spec.at_s > 0.0) {
      period_or(f, "at_s", spec.at_s, tick_s);  // on a tick, so "at t" is one definite tick
    }
    if (spec.type == T::kill) {
      if (f.contains("restart_after_s")) {
        spec.restart_after_s = seconds_or(f, "restart_after_s", 0.0, Bound::non_negative);
      }
    } else if (messages::is_topic_fault(spec.type)) {
      // Simulation time, on a whole number of ticks: the fault's window is a set of ticks.
      spec.duration_s = period_or(f, "duration_s", f.number("duration_s", Bound::positive), tick_s);
    } else {
      spec.duration_s = at_most(f, "duration_s", f.number("duration_s", Bound::positive), kMaxTime_s,
                                "s, the longest simulation time a sample may carry");
    }
    if (messages::is_topic_fault(spec.type)) {
      spec.topic = published_topic(f, spec.target);
    }
    if (spec.type == T::delay) {
      spec.delay_s = at_most(f, "delay_s", f.number("delay_s", Bound::positive), kMaxDelayS,
                             "s, the longest the shim holds a sample");
    } else if (spec.type == T::drop || spec.type == T::duplicate || spec.type == T::reorder) {
      spec.probability = at_most(f, "probability", f.number("probability", Bound::positive), 1.0, "a probability");
    } else if (spec.type == T::loss) {
      spec.peer = f.choice("peer", messages::service_names());
      if (spec.peer == spec.target) {
        f.fail("peer", "must differ from target (loss is between the hosts of two services)");
      }
      spec.probability = at_most(f, "percent", f.number("percent", Bound::positive), 100.0, "percent") / 100.0;
    }
    out.push_back(spec);
  }
  std::stable_sort(out.begin(), out.end(), [](const FaultSpec& a, const FaultSpec& b) { return a.at_s < b.at_s; });
}

void read_supervision(const ConfigMap& sup, SupervisionConfig& out) {
  sup.allow_only({"restart", "max_restarts", "backoff_s", "backoff_max_s"});
  out.restart_on_failure = sup.optional_choice("restart", {"on_failure", "never"}).value_or("never") == "on_failure";
  const long restarts = sup.optional_integer("max_restarts", 0).value_or(out.max_restarts);
  if (restarts > kMaxRestarts) {
    sup.fail("max_restarts", "must be at most " + std::to_string(kMaxRestarts) + ", got " + std::to_string(restarts));
  }
  out.max_restarts = static_cast<std::uint32_t>(restarts);
  out.backoff_s = seconds_or(sup, "backoff_s", out.backoff_s);
  out.backoff_max_s = seconds_or(sup, "backoff_max_s", out.backoff_max_s);
  if (out.backoff_max_s < out.backoff_s) {
    sup.fail("backoff_max_s", "must be >= backoff_s = " + num(out.backoff_s));
  }
}

void read_recording(const ConfigMap& rec, RecordingConfig& out) {
  rec.allow_only({"compression"});
  if (const auto c = rec.optional_choice("compression", {"none", "zstd", "lz4"})) {
    out.compression = *recording_compression_from_name(*c);
  }
}

/// Fails at section.key, or at the section's place in the root when the file leaves it out.
[[noreturn]] void fail_in(const ConfigMap& root, std::string_view section, std::string_view key,
                          const std::string& reason) {
  if (const auto m = root.optional_map(section)) {
    m->fail(key, reason);
  }
  root.fail(section, "(default " + std::string(key) + ") " + reason);
}

/// dynamics.state_publish_every_ticks must divide the period of everything that reads the state
/// at given ticks, or those ticks would never be published.
void check_state_consumers(const ConfigMap& root, const SimScenario& s) {
  const std::uint64_t every = s.dynamics.state_publish_every_ticks;
  const double h = s.dynamics.tick_s;
  std::vector<std::pair<std::string, double>> periods;
  for (const VectorSensorConfig& v : s.sensors.vectors) {
    periods.emplace_back("sensors.vectors." + v.name + ".period_s", v.period_s);
  }
  if (s.sensors.gyro) {
    periods.emplace_back("sensors.gyro.period_s", s.sensors.gyro->period_s);
  }
  periods.emplace_back("estimator.output_period_s", s.estimator.output_period_s);
  if (s.controller.use_truth) {
    periods.emplace_back("controller.period_s (use_truth)", s.controller.period_s);
  }
  for (const auto& [name, period_s] : periods) {
    if (ticks_per(period_s, h) % every != 0) {
      fail_in(root, "dynamics", "state_publish_every_ticks",
              "= " + std::to_string(every) + " must divide " + name + " = " + std::to_string(ticks_per(period_s, h)) +
                  " ticks (those ticks' states would never be published)");
    }
  }
}

/// Rules that relate sections to each other.
void check_consistency(const ConfigMap& root, const SimScenario& s) {
  const double rtf = s.dynamics.real_time_factor;
  if (rtf > 0.0 && s.duration_s / rtf > kMaxTime_s) {
    fail_in(root, "dynamics", "real_time_factor",
            "paces duration_s = " + num(s.duration_s) + " s over " + num(s.duration_s / rtf) +
                " s of wall clock, more than " + num(kMaxTime_s) + " s");
  }
  if (s.dynamics.stale_command_timeout_s <= s.controller.period_s) {
    fail_in(
        root, "dynamics", "stale_command_timeout_s",
        "must exceed controller.period_s = " + num(s.controller.period_s) + " s (every held command would be stale)");
  }
  check_state_consumers(root, s);
  if (s.estimator.known_inputs && s.sensors.gyro) {
    fail_in(root, "estimator", "known_inputs",
            "needs the dynamics-driven filter, but sensors.gyro is enabled (the gyro-driven filter has no dynamics "
            "model to take the commands)");
  }
  if (s.estimator.known_inputs && s.estimator.filter != estimation::FilterId::vi_1 &&
      s.estimator.filter != estimation::FilterId::vi_s) {
    fail_in(root, "estimator", "known_inputs",
            "needs a filter that models the commands (vi-1 or vi-s); estimator.filter " +
                std::string(estimation::filter_name(s.estimator.filter)) + " is torque-free");
  }
  if (!s.controller.use_truth && s.estimator.output_period_s >= s.controller.stale_estimate_timeout_s) {
    fail_in(root, "controller", "stale_estimate_timeout_s",
            "must exceed estimator.output_period_s = " + num(s.estimator.output_period_s) +
                " s (every estimate would be stale)");
  }
}

/// Lockstep: every service waits for the others, so the loop stands still while one is down and
/// a wait longer than dynamics.lockstep_timeout_s (the estimator's barrier: half of it) ends the
/// run. A fault must therefore end, and its service be back, well within those bounds.
void check_faults_in_lockstep(const ConfigMap& root, const SimScenario& s) {
  if (!s.dynamics.lockstep) {
    return;
  }
  for (const FaultSpec& f : s.faults) {
    std::optional<double> outage_s;
    using T = messages::FaultKind;
    switch (f.type) {
      case T::pause:
      case T::partition:
        outage_s = f.duration_s;
        break;
      case T::kill:
        if (f.restart_after_s) {
          outage_s = *f.restart_after_s + kRestartAllowanceS;
        } else if (s.supervision.restart_on_failure && s.supervision.max_restarts > 0) {
          outage_s = s.supervision.backoff_max_s + kRestartAllowanceS;
        }
        break;
      case T::delay:
        outage_s = f.delay_s;  // every delayed sample holds its consumer's barrier this long
        break;
      case T::reorder:
        outage_s = std::chrono::duration<double>(messages::kReorderHold).count();  // a held sample's longest wait
        break;
      case T::drop:
        if (f.topic != messages::topic_name(messages::TopicId::status) &&
            f.topic != messages::topic_name(messages::TopicId::event)) {
          root.map("faults").map(f.name).fail(
              "type", "a dropped sample of " + f.topic +
                          " never reaches the lockstep barrier that waits for it (each costs the barrier's timeout, "
                          "a dropped command or state ends the run): drop needs lockstep: false");
        }
        outage_s = 0.0;
        break;
      case T::duplicate:
      case T::loss:
      case T::clear:  // not a scenario fault
        outage_s = 0.0;  // receivers drop the repeats; reliable topics resend what is lost
        break;
    }
    if (!outage_s) {
      root.map("faults").map(f.name).fail(
          "type", "a killed " + f.target +
                      " that is never restarted stops a lockstep run (give restart_after_s or supervision.restart)");
    }
    if (s.dynamics.lockstep_timeout_s < 2.0 * *outage_s) {
      fail_in(root, "dynamics", "lockstep_timeout_s",
              "must be at least twice the outage of fault '" + f.name + "' (" + num(*outage_s) +
                  " s wall clock, restart allowance included) in lockstep: the estimator's barrier waits half of it");
    }
  }
}

SimScenario read_scenario(const ConfigMap& root, const std::string& text, const std::string& source,
                          const ScenarioOverrides& overrides) {
  root.allow_only({"seed", "duration_s", "spacecraft", "initial", "dynamics", "sensors", "estimator", "controller",
                   "faults", "supervision", "recording"});
  SimScenario s;
  s.source_path = source;
  s.text = text;
  s.seed = static_cast<std::uint64_t>(root.optional_integer("seed", 0).value_or(1));
  if (const auto dyn = root.optional_map("dynamics")) {
    read_dynamics(*dyn, s.dynamics);
  }
  s.dynamics.monitor_state_readers += overrides.extra_readers.state;
  s.dynamics.monitor_estimate_readers += overrides.extra_readers.estimate;
  s.dynamics.monitor_measurement_readers += overrides.extra_readers.measurement;
  s.dynamics.monitor_command_readers += overrides.extra_readers.command;
  const double h = s.dynamics.tick_s;
  s.duration_s = period_or(root, "duration_s", s.duration_s, h);
  if (overrides.duration_s) {
    const double d = *overrides.duration_s;
    std::optional<std::string> why;
    if (!std::isfinite(d) || d <= 0.0) {
      why = "must be > 0";
    } else if (d > kMaxTime_s) {
      why = "must be at most " + num(kMaxTime_s) + " (s, the longest simulation time a sample may carry)";
    } else {
      why = not_whole_ticks(d, h);
    }
    if (why) {
      throw ConfigError(source + ": duration_s = " + num(d) + " (override): " + *why);
    }
    s.duration_s = d;
  }
  read_spacecraft(root.map("spacecraft"), s.spacecraft);
  if (const auto init = root.optional_map("initial")) {
    read_initial(*init, s.spacecraft, h, s.initial);
  } else {
    s.initial.wheel_momenta_N_m_s = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(s.spacecraft.wheels.size()));
  }
  read_sensors(root.map("sensors"), h, s.sensors);
  if (const auto est = root.optional_map("estimator")) {
    read_estimator(*est, h, s.estimator);
  }
  if (const auto ctl = root.optional_map("controller")) {
    read_controller(*ctl, h, s.controller);
  }
  if (const auto sup = root.optional_map("supervision")) {
    read_supervision(*sup, s.supervision);
  }
  if (const auto faults = root.optional_map("faults")) {
    read_faults(*faults, h, s.faults);
  }
  if (const auto rec = root.optional_map("recording")) {
    read_recording(*rec, s.recording);
  }
  if (overrides.recording_compression) {
    s.recording.compression = *overrides.recording_compression;
  }
  check_consistency(root, s);
  check_faults_in_lockstep(root, s);
  return s;
}

}  // namespace

std::string_view recording_compression_name(RecordingCompression c) {
  switch (c) {
    case RecordingCompression::zstd: return "zstd";
    case RecordingCompression::lz4: return "lz4";
    case RecordingCompression::none: break;
  }
  return "none";
}

std::optional<RecordingCompression> recording_compression_from_name(std::string_view name) {
  for (const RecordingCompression c : {RecordingCompression::none, RecordingCompression::zstd, RecordingCompression::lz4}) {
    if (name == recording_compression_name(c)) {
      return c;
    }
  }
  return std::nullopt;
}

std::string describe(const ScenarioOverrides& o) {
  std::string out;
  if (o.duration_s) {
    out = "duration_s = " + num(*o.duration_s);
  }
  if (o.extra_readers != ExtraReaders{}) {
    const ExtraReaders& r = o.extra_readers;
    out += (out.empty() ? "" : ", ") + std::string("extra readers state ") + std::to_string(r.state) + ", estimate " +
           std::to_string(r.estimate) + ", measurement " + std::to_string(r.measurement) + ", command " +
           std::to_string(r.command);
  }
  if (o.recording_compression) {
    out += (out.empty() ? "" : ", ") + std::string("recording.compression = ") +
           std::string(recording_compression_name(*o.recording_compression));
  }
  return out.empty() ? "none" : out;
}

SimScenario load_sim_scenario(const std::string& path, const ScenarioOverrides& overrides) {
  std::ifstream file(path);
  if (!file) {
    throw ConfigError(path + ": cannot open the file");
  }
  std::ostringstream text;
  text << file.rdbuf();
  return parse_sim_scenario(text.str(), path, overrides);
}

SimScenario parse_sim_scenario(const std::string& yaml_text, const std::string& source_name,
                               const ScenarioOverrides& overrides) {
  return read_scenario(ConfigMap::parse(yaml_text, source_name), yaml_text, source_name, overrides);
}

std::optional<std::uint64_t> lockstep_fault_tick(const SimScenario& scenario, const FaultSpec& fault) {
  if (!scenario.dynamics.lockstep || (fault.type != messages::FaultKind::kill && fault.type != messages::FaultKind::pause)) {
    return std::nullopt;
  }
  const TickSchedule schedule(scenario);
  const std::uint64_t every = schedule.all_sensors_every();
  const std::uint64_t at = ticks_per(fault.at_s, schedule.tick_s());  // on the grid (the loader's check)
  return (at + every - 1) / every * every;
}

}  // namespace qvsim::core
