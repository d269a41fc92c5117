#include "estimation/mekf.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/rk4_propagator.hpp"
#include "estimation/vi_propagator.hpp"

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

}  // namespace
}  // namespace qvsim::estimation
