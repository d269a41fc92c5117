#include "estimation/mekf.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/random_stream.hpp"
#include "estimation/rk4_propagator.hpp"
#include "estimation/vector_sensor.hpp"
#include "estimation/vi_propagator.hpp"
#include "physics/signal.hpp"
#include "physics/variational_integrator.hpp"

namespace qvsim::estimation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const Eigen::Matrix3d kInertia = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
const Eigen::Vector3d kOmega0 = Eigen::Vector3d(4.0, -5.0, 6.0) * (std::numbers::pi / 180.0);

std::unique_ptr<ErrorStatePropagator> ekf_ds() {
  return std::make_unique<Rk4Propagator>(TorqueFreeModel(kInertia), Rk4PropagatorOptions{0.1, Rk4Transition::variational});
}

MekfState initial_state() {
  MekfState s;
  s.t_s = 10.0;
  s.q_BN = physics::normalized(physics::quat_from_xyzw(0.1, 0.2, -0.3, 0.9));
  s.omega_BN_B = kOmega0;
  s.P = 1e-4 * Matrix6d::Identity();
  return s;
}

TEST(Mekf, ProcessNoiseIsTheIntegralOfWhiteAngularAcceleration) {
  // δθ̇ = δω, δω̇ = w (the ω̂ = 0 limit): Q_d = ∫₀^Δt Φ(s) [0 0; 0 q_w] Φ(s)ᵀ ds, Φ(s) = [1 s; 0 1].
  const double qw = 1e-6, dt = 3.0;
  const int n = 20000;
  Eigen::Matrix2d integral = Eigen::Matrix2d::Zero();
  for (int i = 0; i < n; ++i) {
    const double s = (i + 0.5) * dt / n;
    const Eigen::Vector2d g(s, 1.0);
    integral += qw * g * g.transpose() * (dt / n);
  }
  const Matrix6d Q = process_noise(qw, dt);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(Q(i, i), integral(0, 0), 1e-8 * integral(0, 0));
    EXPECT_NEAR(Q(i, i + 3), integral(0, 1), 1e-8 * integral(0, 1));
    EXPECT_NEAR(Q(i + 3, i + 3), integral(1, 1), 1e-12 * integral(1, 1));
    EXPECT_EQ(Q(i, (i + 1) % 3), 0.0);
  }
}

TEST(Mekf, PredictionIsPhiPPhiTransposePlusQOncePerInterval) {
  MekfOptions options;
  options.process_noise_psd = 1e-8;
  Mekf filter(ekf_ds(), initial_state(), options);
  const MekfState before = filter.state();
  ASSERT_EQ(filter.predict_to(11.0), PredictStatus::ok);
  // Independent: the same propagator called directly, Q_d(1 s) added once (not 10 × Q_d(0.1 s)).
  const Prediction p = ekf_ds()->propagate(before.q_BN, before.omega_BN_B, 1.0);
  const Matrix6d expected = p.Phi * before.P * p.Phi.transpose() + process_noise(1e-8, 1.0);
  EXPECT_LT((filter.state().P - expected).norm(), 1e-15 * expected.norm());
  EXPECT_EQ(filter.state().P, filter.state().P.transpose());
  EXPECT_EQ(filter.state().t_s, 11.0);
  EXPECT_EQ(filter.state().q_BN.coeffs(), p.q_BN.coeffs());

  MekfState zero = initial_state();
  zero.P.setZero();
  filter.set_state(zero);
  ASSERT_EQ(filter.predict_to(13.0), PredictStatus::ok);
  EXPECT_LT((filter.state().P - process_noise(1e-8, 3.0)).norm(), 1e-16);
}

TEST(Mekf, ClockOnlyMovesForward) {
  Mekf filter(ekf_ds(), initial_state());
  EXPECT_THROW(filter.predict_to(9.0), std::invalid_argument);
  const MekfState before = filter.state();
  EXPECT_EQ(filter.predict_to(10.0), PredictStatus::ok);  // no-op
  EXPECT_EQ(filter.state().P, before.P);
  EXPECT_EQ(filter.state().q_BN.coeffs(), before.q_BN.coeffs());
}

TEST(Mekf, PredictedCopiesNeverChangeTheFilter) {
  Mekf filter(ekf_ds(), initial_state());
  const MekfState before = filter.state();
  MekfState out;
  for (double t : {10.5, 12.0, 30.0}) {
    ASSERT_EQ(filter.predicted(filter.state(), t, out), PredictStatus::ok);
    EXPECT_EQ(out.t_s, t);
  }
  EXPECT_EQ(filter.state().P, before.P);
  EXPECT_EQ(filter.state().q_BN.coeffs(), before.q_BN.coeffs());
  EXPECT_EQ(filter.state().omega_BN_B, before.omega_BN_B);
}

TEST(Mekf, PropagationFailureIsReportedAndTheStateKept) {
  // One VI step of 1 s at 1000 rad/s is past the fold even after the integrator's subdivisions.
  MekfState s = initial_state();
  s.omega_BN_B = Eigen::Vector3d(600.0, 0.0, 800.0);
  Mekf filter(std::make_unique<ViPropagator>(TorqueFreeModel(kInertia), ViPropagatorOptions{kInf, kInf}), s);
  EXPECT_EQ(filter.predict_to(11.0), PredictStatus::propagation_failed);
  EXPECT_EQ(filter.state().t_s, 10.0);
  EXPECT_EQ(filter.state().omega_BN_B, s.omega_BN_B);
}

TEST(Mekf, UpdateFailureIsReportedAndTheStateKept) {
  MekfState s = initial_state();
  s.P = -Matrix6d::Identity();
  Mekf filter(ekf_ds(), s);
  VectorMeasurement m;
  m.b_B = Eigen::Vector3d::UnitX();
  m.r_N = Eigen::Vector3d::UnitY();
  m.sigma = 0.01;
  const std::vector<VectorMeasurement> z = {m};
  EXPECT_EQ(filter.update(z), UpdateStatus::innovation_not_positive_definite);
  EXPECT_EQ(filter.state().P, s.P);
  EXPECT_FALSE(filter.health().ok());
}

TEST(Mekf, RejectsInvalidConstruction) {
  MekfState s = initial_state();
  EXPECT_THROW(Mekf(nullptr, s), std::invalid_argument);
  MekfOptions bad;
  bad.process_noise_psd = -1.0;
  EXPECT_THROW(Mekf(ekf_ds(), s, bad), std::invalid_argument);
  s.q_BN.coeffs() *= 1.001;  // not unit: set_state stores as is, so it refuses
  EXPECT_THROW(Mekf(ekf_ds(), s), std::invalid_argument);
}

// Issue 15: two slews driven by a commanded torque and by the wheels, seen by two vector sensors
// at 1 Hz, with no gyro. Truth: physics::VariationalIntegrator at 10 ms with the inputs held per
// 1 s command period (τ held, ρ ramped by the held motor torque, as the physics service does),
// plus the white angular-acceleration disturbance that the filter's process noise assumes.
// The filter (VI-s, h = 0.1 s) gets the same commands as known inputs, or none (torque-free).
// Angular accelerations are the same for every body: τ = J α.
struct SlewCommand final {
  Eigen::Vector3d tau_ext_B;
  Eigen::Vector3d h_wheels_rate_B;
};

SlewCommand slew_command(const Eigen::Matrix3d& J, double t) {
  // 90° about x by the external torque in 0–60 s, 60° about y by the wheels in 60–120 s
  // (bang-bang: α = ±4θ/T²), both bodies at rest in between.
  const double T = 60.0;
  const double alpha_x = 4.0 * (std::numbers::pi / 2.0) / (T * T);
  const double alpha_y = 4.0 * (std::numbers::pi / 3.0) / (T * T);
  SlewCommand c{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  if (t < T) {
    c.tau_ext_B = J * Eigen::Vector3d((t < T / 2 ? 1.0 : -1.0) * alpha_x, 0.0, 0.0);
  } else if (t < 2 * T) {
    c.h_wheels_rate_B = -J * Eigen::Vector3d(0.0, (t < 1.5 * T ? 1.0 : -1.0) * alpha_y, 0.0);  // ρ̇ = −J α
  }
  return c;
}

constexpr double kSlewProcessNoise = 1e-10;  // q_w, rad²/s³ (issue 15)

// Per 1 s sample, the 6-state NEES after the update, summed over `runs` seeded runs.
std::vector<double> slew_nees(const Eigen::Matrix3d& J, bool known_inputs, int runs) {
  const int samples = 120;
  std::vector<double> sum(samples, 0.0);
  for (int run = 0; run < runs; ++run) {
    const std::uint64_t seed = 1000 + static_cast<std::uint64_t>(run);
    physics::SpacecraftModel body;
    body.inertia_B = J;
    physics::VariationalIntegrator truth(body);
    physics::AttitudeState x0;
    x0.q_BN = physics::normalized(physics::quat_from_xyzw(0.1, -0.2, 0.3, 0.9));
    x0.omega_BN_B = Eigen::Vector3d(1e-3, -2e-3, 5e-4);  // a slow residual tumble
    truth.reset(x0);
    VectorSensorConfig sc;
    sc.sigma = 0.005;
    VectorSensor sun(sc, derive_seed(seed, 1));
    sc.sensor_id = 1;
    sc.reference_N = Eigen::Vector3d(0.0, 0.6, 0.8);
    VectorSensor mag(sc, derive_seed(seed, 2));

    // Initial error drawn from P₀ (attitude 0.01 rad, rate 1e-3 rad/s per axis).
    RandomStream draw(derive_seed(seed, 3));
    MekfState s0;
    s0.P.setZero();
    s0.P.topLeftCorner<3, 3>() = 1e-4 * Eigen::Matrix3d::Identity();
    s0.P.bottomRightCorner<3, 3>() = 1e-6 * Eigen::Matrix3d::Identity();
    s0.q_BN = x0.q_BN * physics::exp_map(1e-2 * draw.normal3());
    s0.omega_BN_B = x0.omega_BN_B + 1e-3 * draw.normal3();
    MekfOptions options;
    options.process_noise_psd = kSlewProcessNoise;
    Mekf filter(std::make_unique<ViPropagator>(TorqueFreeModel(J), ViPropagatorOptions{0.1, 0.5}), s0, options);

    Eigen::Vector3d h_wheels_B = Eigen::Vector3d::Zero();
    for (int k = 0; k < samples; ++k) {
      const double t = static_cast<double>(k);
      const SlewCommand c = slew_command(J, t);
      for (int i = 0; i < 100; ++i) {
        // The disturbance the filter's Q stands for: white angular acceleration of PSD q_w, as a
        // torque J w held per 10 ms step with w ~ N(0, q_w/0.01).
        const double t_i = t + 0.01 * i;
        const Eigen::Vector3d disturbance = J * (std::sqrt(kSlewProcessNoise / 0.01) * draw.normal3());
        truth.set_inputs(physics::Signal3::ramp(h_wheels_B + c.h_wheels_rate_B * (0.01 * i), c.h_wheels_rate_B, t_i),
                         physics::Signal3::constant(c.tau_ext_B + disturbance));
        truth.advance(0.01);
      }
      KnownInputs u;
      if (known_inputs) {
        u.tau_ext_B = c.tau_ext_B;
        u.h_wheels_B = h_wheels_B;
        u.h_wheels_rate_B = c.h_wheels_rate_B;
      }
      h_wheels_B += c.h_wheels_rate_B;  // over the 1 s period
      const PredictStatus predicted = filter.predict_to(t + 1.0, u);
      const physics::Quat q_true = physics::normalized(truth.state().q_BN);
      const std::vector<VectorMeasurement> z = {sun.measure(t + 1.0, q_true), mag.measure(t + 1.0, q_true)};
      const UpdateStatus updated = predicted == PredictStatus::ok ? filter.update(z) : UpdateStatus::applied;
      if (predicted != PredictStatus::ok || updated != UpdateStatus::applied) {
        sum[k] = std::numeric_limits<double>::infinity();  // a failed filter is not consistent
        continue;
      }
      Eigen::Matrix<double, 6, 1> dx;
      dx.head<3>() = physics::log_map(filter.state().q_BN.conjugate() * q_true);
      dx.tail<3>() = truth.state().omega_BN_B - filter.state().omega_BN_B;
      sum[k] += dx.dot(filter.state().P.ldlt().solve(dx));
    }
  }
  return sum;
}

std::string band_summary(const std::vector<double>& sum, double lo, double hi) {
  const auto inside = std::count_if(sum.begin(), sum.end(), [&](double v) { return v >= lo && v <= hi; });
  std::ostringstream out;
  double mean = 0.0;
  for (const double v : sum) {
    mean += v / static_cast<double>(sum.size());
  }
  out << inside << "/" << sum.size() << " inside, time mean " << mean << ", max " << *std::max_element(sum.begin(), sum.end()) << ", min "
      << *std::min_element(sum.begin(), sum.end()) << ", final " << sum.back();
  return out.str();
}

TEST(Mekf, KnownInputsKeepTheSlewsConsistentWhereTheTorqueFreeFilterDiverges) {
  // 20 runs: the sum of 20 independent NEES (6 states) at one time is χ²(120), single-time band
  // 0.1 % / 99.9 % = [77.7, 173.7] (Wilson–Hilferty). A consistent filter has ≈ 0.2 % of its
  // 120 times outside; 5 of 120 is allowed for the correlation between times. The torque-free
  // filter at the same q_w = 1e-10 rad²/s³ attributes the slews to nothing it models.
  const int runs = 20;
  const double lo = 77.7, hi = 173.7;
  const struct {
    const char* name;
    Eigen::Matrix3d J;
  } bodies[] = {{"demo", Eigen::Vector3d(10.0, 12.0, 8.0).asDiagonal()},
                {"cubesat_3u", Eigen::Vector3d(0.042, 0.040, 0.012).asDiagonal()}};
  for (const auto& b : bodies) {
    const std::vector<double> known = slew_nees(b.J, true, runs);
    const std::vector<double> free = slew_nees(b.J, false, runs);
    const auto inside = std::count_if(known.begin(), known.end(), [&](double v) { return v >= lo && v <= hi; });
    EXPECT_GE(inside, 115) << b.name << ": " << band_summary(known, lo, hi);
    const auto free_outside = std::count_if(free.begin(), free.end(), [&](double v) { return !(v <= hi); });
    EXPECT_GE(free_outside, 110) << b.name << ": " << band_summary(free, lo, hi);
    EXPECT_GT(*std::max_element(free.begin(), free.end()), 100.0 * hi) << b.name;
    RecordProperty(std::string(b.name) + "_known", band_summary(known, lo, hi));
    RecordProperty(std::string(b.name) + "_torque_free", band_summary(free, lo, hi));
  }
}

TEST(Mekf, KnownInputsToATorqueFreePropagatorAreRefused) {
  Mekf filter(ekf_ds(), initial_state());
  KnownInputs u;
  u.tau_ext_B.x() = 1e-3;
  EXPECT_THROW(filter.predict_to(11.0, u), std::invalid_argument);
  EXPECT_EQ(filter.state().t_s, 10.0);
}

}  // namespace
}  // namespace qvsim::estimation
