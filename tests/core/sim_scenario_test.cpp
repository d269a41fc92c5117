// The simulation scenario loader: a complete file maps onto SimScenario, and each rule refuses a
// bad file with "FILE:LINE: key 'a.b': reason" pointing at the offending line.
#include "core/sim_scenario.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "core/physics_scenario.hpp"
#include "core/yaml_config.hpp"

namespace qvsim::core {
namespace {

const std::string kGood = R"(seed: 7
duration_s: 300
spacecraft:
  inertia_kg_m2: [10, 12, 8]
  wheels:
    x: {axis_B: [1, 0, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    y: {axis_B: [0, 1, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    z: {axis_B: [0, 0, 1], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.5}
  torque_disturbance_N_m: [1e-6, 0, -2e-6]
initial:
  q_BN: [0, 0, 0, 1]
  omega_BN_B_rad_s: [0.05, -0.04, 0.03]
  wheel_momenta_N_m_s: [0.1, 0, -0.2]
dynamics:
  tick_s: 0.01
  lockstep: true
  real_time_factor: 0
  stale_command_timeout_s: 0.5
  status_period_s: 1
  lockstep_timeout_s: 5
sensors:
  vectors:
    sun: {sensor_id: 1, r_N: [1, 0, 0], sigma: 0.005, period_s: 1}
    mag: {sensor_id: 2, r_N: [0.5, 0.8660254037844386, 0], sigma: 0.01, period_s: 1}
  gyro: {enabled: false, period_s: 0.1, sigma_v_rad_s: 1e-4}
estimator:
  filter: vi-s
  output_period_s: 0.1
  deadline_s: 1.0
controller:
  period_s: 0.1
  use_truth: false
  detumble_gain_N_m_s: 1.0
  target_q_RN: [0, 0, 0.3826834323650898, 0.9238795325112867]
  pointing_k_N_m: 0.5
  pointing_p_N_m_s: 3
  max_slew_rate_rad_s: 0.03
  stale_estimate_timeout_s: 2
)";

/// kGood with `from` (which must occur once) replaced by `to`.
std::string with(const std::string& from, const std::string& to, const std::string& base = kGood) {
  const std::size_t at = base.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(base.find(from, at + 1), std::string::npos) << from << " occurs twice";
  std::string out = base;
  return out.replace(at, from.size(), to);
}

/// 1-based line of the first occurrence of `text` in `yaml`.
int line_of(const std::string& yaml, const std::string& text) {
  const std::size_t at = yaml.find(text);
  EXPECT_NE(at, std::string::npos) << text;
  int line = 1;
  for (std::size_t i = 0; i < at; ++i) {
    line += yaml[i] == '\n' ? 1 : 0;
  }
  return line;
}

/// Expects the scenario to be refused at the line holding `marker`, naming `key`. A mapping's
/// place is the line of its first entry (ConfigMap's convention).
void expect_refused(const std::string& yaml, const std::string& marker, const std::string& key,
                    const std::string& reason_part) {
  try {
    parse_sim_scenario(yaml, "bad.yaml");
    ADD_FAILURE() << "accepted; expected an error for " << key;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    const std::string place = "bad.yaml:" + std::to_string(line_of(yaml, marker)) + ": key '" + key + "'";
    EXPECT_EQ(msg.rfind(place, 0), 0u) << "message: " << msg << "\nexpected prefix: " << place;
    EXPECT_NE(msg.find(reason_part), std::string::npos) << "message: " << msg << "\nexpected: " << reason_part;
  }
}

TEST(SimScenario, EveryShippedScenarioLoads) {
  // scenarios/*.yaml: each is a simulation scenario (qvsim run) or a physics scenario (qvsim
  // propagate) and must load as one of them.
  int simulations = 0;
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(QVSIM_SCENARIOS_DIR)) {
    if (entry.path().extension() != ".yaml") {
      continue;
    }
    ++files;
    SCOPED_TRACE(entry.path().string());
    try {
      const SimScenario s = load_sim_scenario(entry.path().string());
      EXPECT_GT(s.duration_s, 0.0);
      ++simulations;
    } catch (const ConfigError& as_simulation) {
      EXPECT_NO_THROW(load_physics_scenario(entry.path().string())) << "as a simulation: " << as_simulation.what();
    }
  }
  EXPECT_GE(files, 7);
  EXPECT_GE(simulations, 4);  // demo, faults, faults_lockstep, cubesat_3u
}

TEST(SimScenario, ReadsEveryKeyOfAGoodFile) {
  const SimScenario s = parse_sim_scenario(kGood, "good.yaml");
  EXPECT_EQ(s.source_path, "good.yaml");
  EXPECT_EQ(s.text, kGood);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.duration_s, 300.0);
  EXPECT_EQ(s.spacecraft.inertia_B, Eigen::Vector3d(10, 12, 8).asDiagonal().toDenseMatrix());
  ASSERT_EQ(s.spacecraft.wheels.size(), 3u);  // in document order: x, y, z
  EXPECT_EQ(s.spacecraft.wheels[0].axis_B, Eigen::Vector3d::UnitX());
  EXPECT_EQ(s.spacecraft.wheels[2].axis_B, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(s.spacecraft.wheels[1].max_torque_N_m, 0.05);
  EXPECT_EQ(s.spacecraft.wheels[2].max_momentum_N_m_s, 1.5);
  EXPECT_FALSE(s.spacecraft.damper.has_value());
  EXPECT_EQ(s.spacecraft.torque_disturbance_B.value(3.0), Eigen::Vector3d(1e-6, 0, -2e-6));
  EXPECT_EQ(s.initial.q_BN.coeffs(), Eigen::Vector4d(0, 0, 0, 1));
  EXPECT_EQ(s.initial.omega_BN_B, Eigen::Vector3d(0.05, -0.04, 0.03));
  EXPECT_EQ(s.initial.wheel_momenta_N_m_s, Eigen::Vector3d(0.1, 0, -0.2));
  EXPECT_EQ(s.dynamics.tick_s, 0.01);
  EXPECT_TRUE(s.dynamics.lockstep);
  EXPECT_EQ(s.dynamics.real_time_factor, 0.0);
  EXPECT_EQ(s.dynamics.stale_command_timeout_s, 0.5);
  EXPECT_EQ(s.dynamics.lockstep_timeout_s, 5.0);
  ASSERT_EQ(s.sensors.vectors.size(), 2u);
  EXPECT_EQ(s.sensors.vectors[0].name, "sun");
  EXPECT_EQ(s.sensors.vectors[1].name, "mag");
  EXPECT_EQ(s.sensors.vectors[1].sensor_id, 2u);
  EXPECT_NEAR(s.sensors.vectors[1].r_N.dot(s.sensors.vectors[0].r_N), 0.5, 1e-15);  // 60° apart
  EXPECT_EQ(s.sensors.vectors[0].sigma, 0.005);
  EXPECT_FALSE(s.sensors.gyro.has_value()) << "enabled: false leaves the gyro out";
  EXPECT_EQ(s.estimator.filter, estimation::FilterId::vi_s);
  EXPECT_EQ(s.estimator.output_period_s, 0.1);
  EXPECT_FALSE(s.controller.use_truth);
  EXPECT_NEAR(s.controller.target_q_RN.angularDistance(physics::Quat::Identity()), std::numbers::pi / 4, 1e-12);
  EXPECT_EQ(s.controller.pointing_k_N_m, 0.5);
  EXPECT_EQ(s.controller.max_slew_rate_rad_s, 0.03);
  EXPECT_EQ(ticks_per(s.controller.period_s, s.dynamics.tick_s), 10u);
  EXPECT_EQ(ticks_per(s.duration_s, s.dynamics.tick_s), 30000u);
}

TEST(SimScenario, EveryFilterOfTheRegistryCanBeNamed) {
  for (const estimation::FilterId id : estimation::kFilterIds) {
    const std::string name(estimation::filter_name(id));
    EXPECT_EQ(parse_sim_scenario(with("filter: vi-s", "filter: " + name), "f.yaml").estimator.filter, id) << name;
  }
}

TEST(SimScenario, DefaultsFillWhatTheFileLeavesOut) {
  const std::string minimal = R"(spacecraft:
  inertia_kg_m2: [1, 2, 3]
  wheels:
    a: {axis_B: [1, 0, 0], max_torque_N_m: 0.1, max_momentum_N_m_s: 1}
    b: {axis_B: [0, 1, 0], max_torque_N_m: 0.1, max_momentum_N_m_s: 1}
    c: {axis_B: [0, 0, 1], max_torque_N_m: 0.1, max_momentum_N_m_s: 1}
sensors:
  vectors:
    s1: {sensor_id: 1, r_N: [1, 0, 0], sigma: 0.01}
    s2: {sensor_id: 2, r_N: [0, 1, 0], sigma: 0.01}
  gyro: {}
)";
  const SimScenario s = parse_sim_scenario(minimal, "min.yaml");
  const SimScenario defaults;
  EXPECT_EQ(s.seed, defaults.seed);
  EXPECT_EQ(s.duration_s, defaults.duration_s);
  EXPECT_EQ(s.dynamics.tick_s, defaults.dynamics.tick_s);
  EXPECT_EQ(s.dynamics.lockstep, defaults.dynamics.lockstep);
  EXPECT_EQ(s.controller.period_s, defaults.controller.period_s);
  EXPECT_EQ(s.initial.wheel_momenta_N_m_s, Eigen::Vector3d::Zero());
  EXPECT_TRUE(s.sensors.gyro.has_value()) << "a gyro mapping turns the gyro on";
  EXPECT_EQ(s.sensors.gyro->period_s, GyroConfig{}.period_s);
}

TEST(SimScenario, NearUnitAxesAndQuaternionsAreNormalised) {
  std::string yaml = with("x: {axis_B: [1, 0, 0]", "x: {axis_B: [0.7071, 0.7071, 0]");
  yaml = with("y: {axis_B: [0, 1, 0]", "y: {axis_B: [-0.7071, 0.7071, 0]", yaml);
  yaml = with("q_BN: [0, 0, 0, 1]", "q_BN: [0, 0, 0.7071, 0.7071]", yaml);
  const SimScenario s = parse_sim_scenario(yaml, "good.yaml");
  EXPECT_NEAR(s.spacecraft.wheels[0].axis_B.norm(), 1.0, 1e-15);
  EXPECT_NEAR(s.spacecraft.wheels[0].axis_B.x(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(s.initial.q_BN.norm(), 1.0, 1e-15);
}

TEST(SimScenario, RefusesUnknownKeys) {
  expect_refused(with("  status_period_s: 1\n", "  status_period_s: 1\n  tick_ms: 10\n"), "tick_ms", "dynamics.tick_ms",
                 "unknown key");
  expect_refused(with("max_momentum_N_m_s: 1.5}", "max_momentum_N_m_s: 1.5, mass_kg: 1}"), "mass_kg",
                 "spacecraft.wheels.z.mass_kg", "unknown key");
  expect_refused(with("seed: 7", "seed: 7\nsead: 8"), "sead", "sead", "unknown key");
}

TEST(SimScenario, RefusesWrongTypesAndRanges) {
  expect_refused(with("tick_s: 0.01", "tick_s: fast"), "tick_s", "dynamics.tick_s", "expected a number");
  expect_refused(with("lockstep: true", "lockstep: yes"), "lockstep", "dynamics.lockstep",
                 "expected one of true, false");
  expect_refused(with("filter: vi-s", "filter: ukf"), "filter", "estimator.filter", "expected one of");
  expect_refused(
      with("max_torque_N_m: 0.05, max_momentum_N_m_s: 1.5", "max_torque_N_m: -0.05, max_momentum_N_m_s: 1.5"), "-0.05",
      "spacecraft.wheels.z.max_torque_N_m", "must be > 0");
  expect_refused(with("seed: 7", "seed: -7"), "seed", "seed", "must be >= 0");
  expect_refused(with("sigma: 0.005", "sigma: 0.7"), "sigma: 0.7", "sensors.vectors.sun.sigma", "must be < 0.5");
}

TEST(SimScenario, RefusesAMissingRequiredKey) {
  // At the line of the mapping that should hold it (its first entry).
  expect_refused(with("  inertia_kg_m2: [10, 12, 8]\n", ""), "  wheels:", "spacecraft.inertia_kg_m2",
                 "required key is missing");
}

TEST(SimScenario, RefusesPeriodsThatAreNotWholeTicks) {
  expect_refused(with("sigma: 0.005, period_s: 1}", "sigma: 0.005, period_s: 1.005}"), "1.005",
                 "sensors.vectors.sun.period_s", "whole multiple of dynamics.tick_s");
  expect_refused(with("period_s: 0.1\n  use_truth", "period_s: 0.015\n  use_truth"), "0.015", "controller.period_s",
                 "whole multiple");
  expect_refused(with("output_period_s: 0.1", "output_period_s: 0.004"), "0.004", "estimator.output_period_s",
                 "whole multiple");
  expect_refused(with("duration_s: 300", "duration_s: 300.001"), "duration_s", "duration_s", "whole multiple");
}

TEST(SimScenario, RefusesAnInertiaThatIsNotPositiveDefinite) {
  expect_refused(with("inertia_kg_m2: [10, 12, 8]", "inertia_kg_m2: [10, 12, -8]"), "inertia_kg_m2",
                 "spacecraft.inertia_kg_m2", "positive definite");
}

TEST(SimScenario, RefusesATickTooLongForTheInitialRate) {
  // h·|ω0| = 0.01 · 60 > 0.5 rad per tick.
  expect_refused(with("omega_BN_B_rad_s: [0.05, -0.04, 0.03]", "omega_BN_B_rad_s: [60, 0, 0]"), "omega_BN_B_rad_s",
                 "initial.omega_BN_B_rad_s", "too fast for the tick");
}

TEST(SimScenario, RefusesBadWheels) {
  expect_refused(with("x: {axis_B: [1, 0, 0]", "x: {axis_B: [2, 0, 0]"), "[2, 0, 0]", "spacecraft.wheels.x.axis_B",
                 "unit vector");
  expect_refused(with("z: {axis_B: [0, 0, 1]", "z: {axis_B: [0.7071067811865476, 0.7071067811865476, 0]"), "x: {axis_B",
                 "spacecraft.wheels", "span three dimensions");
  expect_refused(with("    z: {axis_B: [0, 0, 1], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.5}\n", ""), "x: {axis_B",
                 "spacecraft.wheels", "expected 3 to 12 wheels");
  expect_refused(with("    y: {axis_B", "    x: {axis_B"), "x: {axis_B: [0, 1", "spacecraft.wheels.x", "name given twice");
  expect_refused(with("wheel_momenta_N_m_s: [0.1, 0, -0.2]", "wheel_momenta_N_m_s: [0.1, 0]"), "wheel_momenta",
                 "initial.wheel_momenta_N_m_s", "one momentum per wheel");
  expect_refused(with("wheel_momenta_N_m_s: [0.1, 0, -0.2]", "wheel_momenta_N_m_s: [0.1, 0, -2]"), "wheel_momenta",
                 "initial.wheel_momenta_N_m_s", "beyond its max_momentum_N_m_s");
}

TEST(SimScenario, RefusesAnUnobservableSensorSet) {
  const std::string mag = "    mag: {sensor_id: 2, r_N: [0.5, 0.8660254037844386, 0], sigma: 0.01, period_s: 1}\n";
  expect_refused(with(mag, ""), "sun: {sensor_id", "sensors.vectors", "at least two vector sensors");
  expect_refused(with("r_N: [0.5, 0.8660254037844386, 0]", "r_N: [-1, 0, 0]"), "sun: {sensor_id", "sensors.vectors",
                 "(anti)parallel");
  expect_refused(with("mag: {sensor_id: 2", "mag: {sensor_id: 1"), "mag:", "sensors.vectors.mag.sensor_id",
                 "already used by sensor 'sun'");
}

TEST(SimScenario, RefusesANonUnitQuaternion) {
  expect_refused(with("q_BN: [0, 0, 0, 1]", "q_BN: [0, 0, 0, 2]"), "q_BN", "initial.q_BN", "unit quaternion");
  expect_refused(with("target_q_RN: [0, 0, 0.3826834323650898, 0.9238795325112867]", "target_q_RN: [0, 0, 0, 0]"),
                 "target_q_RN", "controller.target_q_RN", "unit quaternion");
}

TEST(SimScenario, RefusesInconsistentSections) {
  expect_refused(with("lockstep: true", "lockstep: false"), "real_time_factor", "dynamics.real_time_factor",
                 "must be > 0 without lockstep");
  expect_refused(with("stale_command_timeout_s: 0.5", "stale_command_timeout_s: 0.1"), "stale_command_timeout_s",
                 "dynamics.stale_command_timeout_s", "must exceed controller.period_s");
  expect_refused(with("stale_estimate_timeout_s: 2", "stale_estimate_timeout_s: 0.1"), "stale_estimate_timeout_s",
                 "controller.stale_estimate_timeout_s", "must exceed estimator.output_period_s");
  expect_refused(with("q_BN: [0, 0, 0, 1]", "q_BN: [0, 0, 0, 1]\n  omega_DN_B_rad_s: [0, 0, 0]"), "omega_DN_B",
                 "initial.omega_DN_B_rad_s", "without spacecraft.damper");
}

TEST(SimScenario, ReadsKnownInputsAndRefusesThemWhereNoFilterCanTakeThem) {
  EXPECT_FALSE(parse_sim_scenario(kGood, "good.yaml").estimator.known_inputs);  // the torque-free default
  const std::string on = with("  filter: vi-s\n", "  filter: vi-s\n  known_inputs: true\n");
  EXPECT_TRUE(parse_sim_scenario(on, "good.yaml").estimator.known_inputs);
  expect_refused(with("  filter: vi-s\n", "  filter: vi-s\n  known_inputs: yes\n"), "known_inputs",
                 "estimator.known_inputs", "true, false");
  expect_refused(with("  filter: vi-s\n  known_inputs: true\n", "  filter: ekf-ds\n  known_inputs: true\n", on),
                 "known_inputs", "estimator.known_inputs", "ekf-ds is torque-free");
  expect_refused(with("gyro: {enabled: false", "gyro: {enabled: true", on), "known_inputs", "estimator.known_inputs",
                 "sensors.gyro is enabled");
}

TEST(SimScenario, RefusesAnInertiaNoRigidBodyHas) {
  // Principal moments 1, 1, 3: 1 + 1 < 3, impossible for any mass distribution.
  expect_refused(with("inertia_kg_m2: [10, 12, 8]", "inertia_kg_m2: [1, 1, 3]"), "inertia_kg_m2",
                 "spacecraft.inertia_kg_m2", "triangle inequality");
  // The same body turned 45° about x: entries [1, 2, 2, 0, 0, -1] have eigenvalues 1, 2 ± 1.
  expect_refused(with("inertia_kg_m2: [10, 12, 8]", "inertia_kg_m2: [1, 2, 2, 0, 0, -1]"), "inertia_kg_m2",
                 "spacecraft.inertia_kg_m2", "triangle inequality");
  // A flat plate sits exactly on the limit (I1 + I2 = I3) and is a rigid body.
  const SimScenario plate = parse_sim_scenario(with("inertia_kg_m2: [10, 12, 8]", "inertia_kg_m2: [1, 2, 3]"), "p.yaml");
  EXPECT_EQ(plate.spacecraft.inertia_B(2, 2), 3.0);
}

TEST(SimScenario, RefusesSettingsWhoseSamplesNoSubscriberWouldAccept) {
  // The limits of messages::ValidationLimits: |ω| ≤ 20 rad/s, torque ≤ 1e3 N m, momentum ≤ 1e4 N m s.
  expect_refused(with("omega_BN_B_rad_s: [0.05, -0.04, 0.03]", "omega_BN_B_rad_s: [0, 25, 0]"), "omega_BN_B_rad_s",
                 "initial.omega_BN_B_rad_s", "must be at most 20");
  expect_refused(with("max_torque_N_m: 0.05, max_momentum_N_m_s: 1.5", "max_torque_N_m: 2000, max_momentum_N_m_s: 1.5"),
                 "2000", "spacecraft.wheels.z.max_torque_N_m", "must be at most 1000");
  expect_refused(with("max_torque_N_m: 0.05, max_momentum_N_m_s: 1.5", "max_torque_N_m: 0.05, max_momentum_N_m_s: 2e4"),
                 "2e4", "spacecraft.wheels.z.max_momentum_N_m_s", "must be at most 10000");
  expect_refused(with("max_slew_rate_rad_s: 0.03", "max_slew_rate_rad_s: 21"), "max_slew_rate_rad_s",
                 "controller.max_slew_rate_rad_s", "must be at most 20");
  // A vector sensor's bias against its unit reference.
  expect_refused(with("sigma: 0.005, period_s: 1}", "sigma: 0.005, period_s: 1, bias_B: [0, 1.5, 0]}"), "bias_B",
                 "sensors.vectors.sun.bias_B", "must be at most 1");
  // The gyro: a sample carries σ_v·√period ≤ 20 and σ_u ≤ 20; its bias ≤ 20 rad/s.
  const std::string gyro = "gyro: {enabled: false, period_s: 0.1, sigma_v_rad_s: 1e-4}";
  expect_refused(with(gyro, "gyro: {period_s: 0.1, sigma_v_rad_s: 64}"), "sigma_v_rad_s",
                 "sensors.gyro.sigma_v_rad_s", "sigma_v_rad_s * sqrt(period_s)");
  EXPECT_NO_THROW(parse_sim_scenario(with(gyro, "gyro: {period_s: 0.1, sigma_v_rad_s: 63}"), "g.yaml"))
      << "63 * sqrt(0.1) = 19.9";
  expect_refused(with(gyro, "gyro: {period_s: 0.1, sigma_u_rad_s2: 21}"), "sigma_u", "sensors.gyro.sigma_u_rad_s2",
                 "must be at most 20");
  expect_refused(with(gyro, "gyro: {period_s: 0.1, initial_bias_B_rad_s: [0, 0, -30]}"), "initial_bias",
                 "sensors.gyro.initial_bias_B_rad_s", "must be at most 20");
}

TEST(SimScenario, RefusesADamperRateBeyondTheTickOrTheSampleLimit) {
  const std::string damped =
      with("  torque_disturbance_N_m:", "  damper: {inertia_kg_m2: 0.2, damping_N_m_s: 1}\n  torque_disturbance_N_m:");
  const auto damper_rate = [&](const std::string& rate, const std::string& base) {
    return with("q_BN: [0, 0, 0, 1]", "q_BN: [0, 0, 0, 1]\n  omega_DN_B_rad_s: " + rate, base);
  };
  EXPECT_NO_THROW(parse_sim_scenario(damper_rate("[0, 0, 15]", damped), "d.yaml"));
  expect_refused(damper_rate("[0, 0, 25]", damped), "omega_DN_B", "initial.omega_DN_B_rad_s", "must be at most 20");
  // h = 0.05 s: h·|ω_D0| = 0.75 rad per tick, beyond the VI's step limit.
  expect_refused(with("tick_s: 0.01", "tick_s: 0.05", damper_rate("[0, 0, 15]", damped)), "omega_DN_B",
                 "initial.omega_DN_B_rad_s", "too fast for the tick");
}

TEST(SimScenario, RefusesTimesBeyondTheLongestSampleTime) {
  // Samples carry sim_time_s ≤ 1e9 s; every time in the file is bounded by it, which also keeps
  // each wall-clock wait derived from one representable (a 1e300 s timeout overflowed them).
  expect_refused(with("duration_s: 300", "duration_s: 2e9"), "duration_s", "duration_s", "must be at most 1000000000");
  expect_refused(with("lockstep_timeout_s: 5", "lockstep_timeout_s: 1e300"), "lockstep_timeout_s",
                 "dynamics.lockstep_timeout_s", "must be at most 1000000000");
  expect_refused(with("deadline_s: 1.0", "deadline_s: 1e10"), "deadline_s", "estimator.deadline_s", "must be at most");
  expect_refused(with("stale_estimate_timeout_s: 2", "stale_estimate_timeout_s: 1e12"), "stale_estimate_timeout_s",
                 "controller.stale_estimate_timeout_s", "must be at most");
  // A real-time run may not stretch beyond 1e9 s of wall clock either.
  expect_refused(with("real_time_factor: 0", "real_time_factor: 1e-9"), "real_time_factor",
                 "dynamics.real_time_factor", "s of wall clock");
}

TEST(SimScenario, RefusesFaultAndSupervisionTimesBeyondTheLimit) {
  // These become wall-clock waits of the launcher; 1e300 s would overflow them.
  expect_refused(kGood + "faults:\n  crash: {type: kill, target: sensors, at_s: 1, restart_after_s: 1e300}\n",
                 "restart_after_s", "faults.crash.restart_after_s", "must be at most 1000000000");
  expect_refused(kGood + "faults:\n  nap: {type: pause, target: sensors, at_s: 1, duration_s: 1e12}\n",
                 "duration_s: 1e12", "faults.nap.duration_s", "must be at most 1000000000");
  expect_refused(kGood + "faults:\n  late: {type: pause, target: sensors, at_s: 2e9, duration_s: 1}\n", "at_s: 2e9",
                 "faults.late.at_s", "must be at most 1000000000");
  expect_refused(kGood + "supervision: {restart: on_failure, backoff_s: 1e12, backoff_max_s: 2e12}\n", "supervision:",
                 "supervision.backoff_s", "must be at most 1000000000");
  // 2^32 + 1 restarts used to wrap to 1 in the 32-bit counter.
  expect_refused(kGood + "supervision: {max_restarts: 4294967297}\n", "supervision:", "supervision.max_restarts",
                 "must be at most 1000");
}

TEST(SimScenario, RefusesMoreTicksThanCountExactly) {
  // 1e8 s at 1 ns per tick: 1e17 ticks, beyond 2^53 ≈ 9.007e15 where k·h stops being exact.
  expect_refused(with("tick_s: 0.01", "tick_s: 1e-9", with("duration_s: 300", "duration_s: 1e8")), "duration_s",
                 "duration_s", "more than 2^53 ticks");
}

TEST(SimScenario, RefusesNumbersADoubleCannotHold) {
  expect_refused(with("duration_s: 300", "duration_s: 1e400"), "duration_s", "duration_s", "out of the range of a double");
  expect_refused(with("seed: 7", "seed: 99999999999999999999"), "seed", "seed", "integer out of range");
  expect_refused(with("  status_period_s: 1\n", "  status_period_s: 1\n  monitor_state_readers: 65\n"),
                 "monitor_state_readers", "dynamics.monitor_state_readers", "must be at most 64");
  expect_refused(with("  status_period_s: 1\n", "  status_period_s: 1\n  monitor_estimate_readers: 65\n"),
                 "monitor_estimate_readers", "dynamics.monitor_estimate_readers", "must be at most 64");
}

TEST(SimScenario, ReadsTheReadersOutsideTheServicesEachWriterWaitsFor) {
  const SimScenario s = parse_sim_scenario(
      with("  status_period_s: 1\n", "  status_period_s: 1\n  monitor_state_readers: 1\n  monitor_estimate_readers: 2\n"
                                     "  monitor_measurement_readers: 3\n  monitor_command_readers: 4\n"),
      "test.yaml");
  EXPECT_EQ(s.dynamics.monitor_state_readers, 1u);
  EXPECT_EQ(s.dynamics.monitor_estimate_readers, 2u);
  EXPECT_EQ(s.dynamics.monitor_measurement_readers, 3u);
  EXPECT_EQ(s.dynamics.monitor_command_readers, 4u);
  const SimScenario defaults = parse_sim_scenario(kGood, "test.yaml");
  EXPECT_EQ(defaults.dynamics.monitor_estimate_readers + defaults.dynamics.monitor_measurement_readers +
                defaults.dynamics.monitor_command_readers,
            0u);
}

// What a launcher changes for one run is applied while the file is parsed, so every rule sees
// it, and the file's own values are kept where the override says nothing.
TEST(SimScenario, OverridesApplyWhileTheFileIsParsed) {
  const std::string file = with("  status_period_s: 1\n", "  status_period_s: 1\n  monitor_state_readers: 1\n");
  ScenarioOverrides o;
  o.duration_s = 42.5;
  o.extra_readers = {.state = 2, .estimate = 2, .measurement = 1, .command = 1};
  const SimScenario s = parse_sim_scenario(file, "test.yaml", o);
  EXPECT_EQ(s.duration_s, 42.5);
  EXPECT_EQ(s.dynamics.monitor_state_readers, 3u);  // the file's 1 and the launcher's 2
  EXPECT_EQ(s.dynamics.monitor_estimate_readers, 2u);
  EXPECT_EQ(s.dynamics.monitor_measurement_readers, 1u);
  EXPECT_EQ(s.dynamics.monitor_command_readers, 1u);
  EXPECT_EQ(s.text, file);  // the file as given: no edited copy
  EXPECT_EQ(parse_sim_scenario(file, "test.yaml").duration_s, 300.0);
  EXPECT_EQ(describe(o), "duration_s = 42.5, extra readers state 2, estimate 2, measurement 1, command 1");
  EXPECT_EQ(describe(ScenarioOverrides{}), "none");

  const auto refused = [&](double duration, const std::string& reason, const std::string& yaml) {
    ScenarioOverrides bad;
    bad.duration_s = duration;
    try {
      parse_sim_scenario(yaml, "test.yaml", bad);
      ADD_FAILURE() << "accepted duration_s = " << duration;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
  };
  refused(0.005, "test.yaml: duration_s = 0.005 (override): must be a whole multiple of dynamics.tick_s", kGood);
  refused(-1.0, "(override): must be > 0", kGood);
  refused(2e9, "(override): must be at most", kGood);
  // A later rule sees the overridden duration: a real-time run of 1e9 s at half speed is 2e9 s
  // of wall clock.
  refused(1e9, "dynamics.real_time_factor", with("real_time_factor: 0", "real_time_factor: 0.5"));
}

TEST(SimScenario, ReadsTheRecordingsCompressionAndRefusesOthers) {
  EXPECT_EQ(parse_sim_scenario(kGood, "good.yaml").recording.compression, RecordingConfig{}.compression);
  using C = RecordingCompression;
  EXPECT_EQ(RecordingConfig{}.compression, C::zstd);  // docs/recording.md says why
  for (const auto& [text, c] : {std::pair{"none", C::none}, std::pair{"zstd", C::zstd}, std::pair{"lz4", C::lz4}}) {
    const SimScenario s = parse_sim_scenario(kGood + "recording:\n  compression: " + text + "\n", "good.yaml");
    EXPECT_EQ(s.recording.compression, c) << text;
    ScenarioOverrides o;
    o.recording_compression = C::lz4;  // qvsim run --compression replaces the file's
    EXPECT_EQ(parse_sim_scenario(kGood + "recording: {compression: " + text + "}\n", "good.yaml", o).recording.compression,
              C::lz4);
    EXPECT_EQ(describe(o), "recording.compression = lz4");
  }
  expect_refused(kGood + "recording:\n  compression: gzip\n", "compression: gzip", "recording.compression", "gzip");
  expect_refused(kGood + "recording:\n  compression: zstd\n  level: 3\n", "level: 3", "recording.level", "");
  expect_refused(kGood + "recording:\n  compression: 3\n", "compression: 3", "recording.compression", "");
}

TEST(SimScenario, StatePublishingMustDivideEveryConsumersPeriod) {
  const auto dyn = [](const std::string& keys, const std::string& base = kGood) {
    return with("  status_period_s: 1\n", "  status_period_s: 1\n" + keys, base);
  };
  EXPECT_EQ(parse_sim_scenario(kGood, "good.yaml").dynamics.state_publish_every_ticks, 1u);
  EXPECT_EQ(parse_sim_scenario(dyn("  state_publish_every_ticks: 10\n"), "good.yaml").dynamics.state_publish_every_ticks,
            10u);
  expect_refused(dyn("  state_publish_every_ticks: 0\n"), "state_publish_every_ticks",
                 "dynamics.state_publish_every_ticks", "must be >= 1");
  // 4 divides the sensors' 100 ticks but not the estimator's 10.
  expect_refused(dyn("  state_publish_every_ticks: 4\n"), "state_publish_every_ticks",
                 "dynamics.state_publish_every_ticks", "must divide estimator.output_period_s");
  // 20 would miss half the estimator's ticks; 10 with a gyro at 0.05 s (5 ticks) its samples.
  expect_refused(dyn("  state_publish_every_ticks: 20\n"), "state_publish_every_ticks",
                 "dynamics.state_publish_every_ticks", "must divide estimator.output_period_s");
  expect_refused(dyn("  state_publish_every_ticks: 10\n",
                     with("gyro: {enabled: false, period_s: 0.1", "gyro: {enabled: true, period_s: 0.05")),
                 "state_publish_every_ticks", "dynamics.state_publish_every_ticks", "must divide sensors.gyro.period_s");
}

TEST(SimScenario, ReadsThePacingKeysAndBoundsThem) {
  const std::string real_time = with("lockstep: true", "lockstep: false", with("real_time_factor: 0", "real_time_factor: 2"));
  const auto dyn = [&real_time](const std::string& keys) {
    return with("  status_period_s: 1\n", "  status_period_s: 1\n" + keys, real_time);
  };
  const SimScenario s = parse_sim_scenario(dyn("  spin_margin_s: 0.001\n  fifo_priority: 10\n"), "good.yaml");
  EXPECT_EQ(s.dynamics.spin_margin_s, 0.001);
  EXPECT_EQ(s.dynamics.fifo_priority, 10);
  // One tick of wall clock is tick_s / real_time_factor = 5 ms here.
  expect_refused(dyn("  spin_margin_s: 0.005\n"), "spin_margin_s", "dynamics.spin_margin_s", "below one tick");
  expect_refused(dyn("  spin_margin_s: -1e-6\n"), "spin_margin_s", "dynamics.spin_margin_s", "must be >= 0");
  expect_refused(dyn("  fifo_priority: 100\n"), "fifo_priority", "dynamics.fifo_priority", "must be at most 99");
  expect_refused(dyn("  fifo_priority: -1\n"), "fifo_priority", "dynamics.fifo_priority", "must be >= 0");
}

TEST(SimScenario, ReadsTheRandomDisturbanceTorqueAndBoundsIt) {
  // Off unless given; given, its angular-acceleration PSD in rad²/s³ (the estimator's q_w unit).
  EXPECT_EQ(parse_sim_scenario(kGood, "good.yaml").dynamics.disturbance_psd_rad2_s3, 0.0);
  const auto dyn = [](const std::string& keys) {
    return with("  status_period_s: 1\n", "  status_period_s: 1\n  disturbance_torque: " + keys + "\n");
  };
  EXPECT_EQ(parse_sim_scenario(dyn("{angular_acceleration_psd_rad2_s3: 1.0e-10}"), "good.yaml")
                .dynamics.disturbance_psd_rad2_s3,
            1e-10);
  EXPECT_EQ(parse_sim_scenario(dyn("{angular_acceleration_psd_rad2_s3: 0}"), "good.yaml").dynamics.disturbance_psd_rad2_s3,
            0.0);
  expect_refused(dyn("{angular_acceleration_psd_rad2_s3: -1e-10}"), "disturbance_torque",
                 "dynamics.disturbance_torque.angular_acceleration_psd_rad2_s3", "must be >= 0");
  expect_refused(dyn("{angular_acceleration_psd_rad2_s3: 2}"), "disturbance_torque",
                 "dynamics.disturbance_torque.angular_acceleration_psd_rad2_s3", "must be at most 1");
  expect_refused(dyn("{angular_acceleration_psd_rad2_s3: inf}"), "disturbance_torque",
                 "dynamics.disturbance_torque.angular_acceleration_psd_rad2_s3", "finite");
  expect_refused(dyn("{angular_acceleration_psd_rad2_s3: lots}"), "disturbance_torque",
                 "dynamics.disturbance_torque.angular_acceleration_psd_rad2_s3", "expected a number");
  expect_refused(dyn("{torque_psd: 1e-10}"), "disturbance_torque", "dynamics.disturbance_torque.torque_psd",
                 "unknown key");
  expect_refused(dyn("{}"), "disturbance_torque", "dynamics.disturbance_torque.angular_acceleration_psd_rad2_s3",
                 "missing");
  expect_refused(dyn("1.0e-10"), "disturbance_torque", "dynamics.disturbance_torque", "expected a mapping");
}

TEST(SimScenario, LoadsAFileAndNamesAMissingOne) {
  EXPECT_THROW(load_sim_scenario("/nonexistent/scenario.yaml"), ConfigError);
  try {
    load_sim_scenario("/nonexistent/scenario.yaml");
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/scenario.yaml: cannot open the file");
  }
}

// The scenario's `faults:` (core::FaultSpec) beyond kill and pause: the topic faults (delay, drop,
// duplicate, reorder) and the network faults (loss, partition) are read with their keys, and
// every wrong key, type, topic or range is refused at its file:line with the key and a reason;
// the lockstep rules refuse what would stall the barrier. The base is scenarios/faults.yaml's
// spacecraft in real time, written out here so the test does not depend on the shipped file.

const std::string kBase = R"(seed: 42
duration_s: 100
spacecraft:
  inertia_kg_m2: [10, 12, 8]
  wheels:
    x: {axis_B: [1, 0, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    y: {axis_B: [0, 1, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    z: {axis_B: [0, 0, 1], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
dynamics:
  tick_s: 0.01
  lockstep: false
  real_time_factor: 4
  lockstep_timeout_s: 10
sensors:
  vectors:
    sun: {sensor_id: 1, r_N: [1, 0, 0], sigma: 0.001, period_s: 1}
    mag: {sensor_id: 2, r_N: [0, 1, 0], sigma: 0.003, period_s: 1}
)";

std::string with_faults(const std::string& faults, bool lockstep = false) {
  std::string base = kBase;
  if (lockstep) {
    base.replace(base.find("lockstep: false"), 15, "lockstep: true ");
  }
  return base + "faults:\n" + faults;
}

TEST(SimScenarioFaults, ReadsEachNewType) {
  const SimScenario s = parse_sim_scenario(
      with_faults("  late: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 10, duration_s: 5, "
                  "delay_s: 0.2}\n"
                  "  lossy: {type: drop, target: controller, topic: qvsim/command, at_s: 20, duration_s: 2.5, "
                  "probability: 0.25}\n"
                  "  twice: {type: duplicate, target: estimator, topic: qvsim/estimate, at_s: 30, duration_s: 1, "
                  "probability: 1}\n"
                  "  swap: {type: reorder, target: dynamics, topic: qvsim/state, at_s: 40, duration_s: 1, "
                  "probability: 0.5}\n"
                  "  wan: {type: loss, target: controller, peer: dynamics, at_s: 50, duration_s: 8, percent: 30}\n"
                  "  cut: {type: partition, target: controller, at_s: 60, duration_s: 10}\n"),
      "good.yaml");
  ASSERT_EQ(s.faults.size(), 6u);
  const FaultSpec& d = s.faults[0];
  EXPECT_EQ(d.type, messages::FaultKind::delay);
  EXPECT_EQ(d.target, "sensors");
  EXPECT_EQ(d.topic, "qvsim/measurement/vector");
  EXPECT_EQ(d.at_s, 10.0);
  EXPECT_EQ(d.duration_s, 5.0);
  EXPECT_EQ(d.delay_s, 0.2);
  EXPECT_EQ(s.faults[1].type, messages::FaultKind::drop);
  EXPECT_EQ(s.faults[1].probability, 0.25);
  EXPECT_EQ(s.faults[2].type, messages::FaultKind::duplicate);
  EXPECT_EQ(s.faults[3].type, messages::FaultKind::reorder);
  EXPECT_EQ(s.faults[3].topic, "qvsim/state");
  const FaultSpec& l = s.faults[4];
  EXPECT_EQ(l.type, messages::FaultKind::loss);
  EXPECT_EQ(l.peer, "dynamics");
  EXPECT_DOUBLE_EQ(l.probability, 0.3);
  EXPECT_TRUE(messages::is_network_fault(l.type));
  EXPECT_EQ(s.faults[5].type, messages::FaultKind::partition);
  EXPECT_EQ(s.faults[5].duration_s, 10.0);
  EXPECT_TRUE(messages::is_topic_fault(d.type));
  EXPECT_FALSE(messages::is_topic_fault(l.type));
}

TEST(SimScenarioFaults, RefusesWrongKeysTopicsAndRanges) {
  std::string y = with_faults("  f: {type: delay, target: sensors, topic: qvsim/state, at_s: 1, duration_s: 1, delay_s: 0.1}\n");
  expect_refused(y, "topic: qvsim/state", "faults.f.topic", "expected one of qvsim/measurement/vector");
  y = with_faults("  f: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1}\n");
  expect_refused(y, "f: {", "faults.f.delay_s", "required key is missing");
  y = with_faults(
      "  f: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1, delay_s: 61}\n");
  expect_refused(y, "delay_s: 61", "faults.f.delay_s", "must be at most 60");
  y = with_faults(
      "  f: {type: drop, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1, probability: 1.5}\n");
  expect_refused(y, "probability: 1.5", "faults.f.probability", "must be at most 1");
  y = with_faults(
      "  f: {type: drop, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1.005, "
      "probability: 0.5}\n");
  expect_refused(y, "duration_s: 1.005", "faults.f.duration_s", "whole multiple of dynamics.tick_s");
  y = with_faults(
      "  f: {type: drop, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1, delay_s: 0.1}\n");
  expect_refused(y, "delay_s", "faults.f.delay_s", "unknown key");
  y = with_faults("  f: {type: loss, target: sensors, peer: sensors, at_s: 1, duration_s: 1, percent: 30}\n");
  expect_refused(y, "peer: sensors", "faults.f.peer", "must differ from target");
  y = with_faults("  f: {type: loss, target: sensors, peer: dynamics, at_s: 1, duration_s: 1, percent: 130}\n");
  expect_refused(y, "percent: 130", "faults.f.percent", "must be at most 100");
  y = with_faults("  f: {type: partition, target: router, at_s: 1, duration_s: 1}\n");
  expect_refused(y, "target: router", "faults.f.target", "expected one of");
  y = with_faults("  f: {type: partition, target: sensors, at_s: 1, duration_s: 1, topic: qvsim/state}\n");
  expect_refused(y, "topic", "faults.f.topic", "unknown key");
  y = with_faults("  f: {type: jam, target: sensors, at_s: 1, duration_s: 1}\n");
  expect_refused(y, "type: jam", "faults.f.type",
                 "expected one of kill, pause, delay, drop, duplicate, reorder, loss, partition,");
}

TEST(SimScenarioFaults, LockstepRefusesWhatWouldStallTheBarrier) {
  // A dropped measurement is never delivered: the estimator's barrier would wait its timeout.
  std::string y = with_faults(
      "  f: {type: drop, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1, probability: 0.5}\n",
      true);
  expect_refused(y, "type: drop", "faults.f.type", "drop needs lockstep: false");
  // Status heartbeats are not waited for.
  EXPECT_NO_THROW(parse_sim_scenario(
      with_faults("  f: {type: drop, target: dynamics, topic: qvsim/status, at_s: 1, duration_s: 1, probability: 1}\n",
                  true),
      "good.yaml"));
  // Every delayed sample holds the loop: the bound must cover twice the delay.
  y = with_faults(
      "  f: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1, delay_s: 6}\n",
      true);
  expect_refused(y, "lockstep_timeout_s", "dynamics.lockstep_timeout_s", "twice the outage of fault 'f'");
  y = with_faults("  f: {type: partition, target: sensors, at_s: 1, duration_s: 6}\n", true);
  expect_refused(y, "lockstep_timeout_s", "dynamics.lockstep_timeout_s", "twice the outage of fault 'f'");
}

}  // namespace
}  // namespace qvsim::core
