// The random disturbance torque of dynamics.disturbance_torque: through the variational
// integrator (a body at rest, nothing but the held torques), the rate and attitude increments over
// an interval have the covariance of mekf_spec §6.4's Q_d for the angular-acceleration PSD q,
// isotropic in body axes for a non-diagonal inertia; the draw of a tick depends on the seed and
// the tick only; σ = √(q/h).
#include "dynamics/disturbance_torque.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "physics/quaternion.hpp"
#include "physics/variational_integrator.hpp"

namespace qvsim::services {
namespace {

Eigen::Matrix3d skewed_inertia() {
  Eigen::Matrix3d J;
  J << 10.0, 1.5, -0.8, 1.5, 12.0, 0.6, -0.8, 0.6, 8.0;  // SPD, off-diagonal products of inertia
  return J;
}

TEST(DisturbanceTorque, TheIncrementsOverAnIntervalHaveTheCovarianceOfTheFiltersQd) {
  // M intervals of Δt = 1 s (N = 100 ticks of h = 0.01 s), each from rest: the VI (the dynamics
  // service's integrator) driven only by the held torques. Q_d for PSD q (the header):
  // rate q Δt, cross q Δt²/2, attitude q (Δt³/3 − h²Δt/12). q small, so that the body's own
  // dynamics (ω × Jω at |ω| ~ √(qΔt) = 1e-4 rad/s) stay far below the sampling error.
  const Eigen::Matrix3d J = skewed_inertia();
  const double q = 1e-8, h = 0.01, dt = 1.0;
  const int N = 100, M = 2000;
  const DisturbanceTorque disturbance(J, q, h, 2026);
  physics::SpacecraftModel body;
  body.inertia_B = J;
  Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Zero();  // E[x xᵀ], x = [θ; ω]
  for (int m = 0; m < M; ++m) {
    physics::VariationalIntegrator vi(body);
    vi.reset(physics::AttitudeState{});
    for (int i = 0; i < N; ++i) {
      const auto tick = static_cast<std::uint64_t>(m * N + i);
      vi.set_inputs(physics::Signal3{}, physics::Signal3::constant(disturbance.torque_B(tick)));
      vi.advance(h);
    }
    Eigen::Matrix<double, 6, 1> x;
    x << physics::log_map(vi.state().q_BN), vi.state().omega_BN_B;
    C += x * x.transpose() / M;
  }
  const double att = q * (dt * dt * dt / 3.0 - h * h * dt / 12.0), cross = q * dt * dt / 2.0, rate = q * dt;
  // 5 standard errors: the mean of the three axes' variances has a relative one of √(2/(3M)) =
  // 1.8 %; the mean of the three cross terms (products of normals of correlation ρ = √3/2) one of
  // √(1 + ρ²)/(ρ √(3M)) = 2.0 %.
  const double rho = std::sqrt(3.0) / 2.0;
  const double variance_tol = 5.0 * std::sqrt(2.0 / (3.0 * M));
  const double cross_tol = 5.0 * std::sqrt(1.0 + rho * rho) / (rho * std::sqrt(3.0 * M));
  const Eigen::Matrix3d attitude_block = C.topLeftCorner<3, 3>(), rate_block = C.bottomRightCorner<3, 3>(),
                        cross_block = C.topRightCorner<3, 3>();
  EXPECT_NEAR(attitude_block.trace() / 3.0 / att, 1.0, variance_tol);
  EXPECT_NEAR(rate_block.trace() / 3.0 / rate, 1.0, variance_tol);
  EXPECT_NEAR(cross_block.trace() / 3.0 / cross, 1.0, cross_tol);
  // Isotropic in body axes (J⁻¹τ = σ n) although J couples the axes: a torque σ n without the J
  // would give accelerations J⁻¹σ n, correlated up to −0.29 between axes for this J. Each
  // correlation of independent axes has a standard error 1/√M = 0.022.
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      EXPECT_NEAR(C(3 + a, 3 + b) / rate, 0.0, 5.0 / std::sqrt(M)) << "rate, axes " << a << ", " << b;
      EXPECT_NEAR(C(a, b) / att, 0.0, 5.0 / std::sqrt(M)) << "attitude, axes " << a << ", " << b;
    }
  }
}

TEST(DisturbanceTorque, ATicksTorqueDependsOnTheSeedAndTheTickOnly) {
  const Eigen::Matrix3d J = skewed_inertia();
  const DisturbanceTorque a(J, 1e-10, 0.01, 42);
  const DisturbanceTorque resumed(J, 1e-10, 0.01, 42);  // a new object, as after a restart
  const DisturbanceTorque other(J, 1e-10, 0.01, 43);
  for (const std::uint64_t k : {0ull, 1ull, 29999ull, 1ull << 40}) {
    EXPECT_EQ(a.torque_B(k), resumed.torque_B(k)) << k;  // bit for bit, in any order
    EXPECT_NE(a.torque_B(k), other.torque_B(k)) << k;
    EXPECT_NE(a.torque_B(k), a.torque_B(k + 1)) << k;
  }
}

TEST(DisturbanceTorque, ThePerTickSigmaIsThePsdOverTheTick) {
  // The PSD is the invariant: a tick four times shorter draws accelerations twice as large.
  const Eigen::Matrix3d J = skewed_inertia();
  EXPECT_DOUBLE_EQ(DisturbanceTorque(J, 1e-10, 0.01, 1).sigma_rad_s2(), 1e-4);
  EXPECT_DOUBLE_EQ(DisturbanceTorque(J, 1e-10, 0.0025, 1).sigma_rad_s2(), 2e-4);
  // τ = J σ n: the same n for the same seed and tick, whatever the inertia.
  const DisturbanceTorque unit(Eigen::Matrix3d::Identity(), 1e-10, 0.01, 5);
  const DisturbanceTorque body(J, 1e-10, 0.01, 5);
  EXPECT_TRUE(body.torque_B(7).isApprox(J * unit.torque_B(7), 1e-15));
}

TEST(DisturbanceTorque, AnUnusableSettingIsRefused) {
  const Eigen::Matrix3d J = skewed_inertia();
  EXPECT_THROW(DisturbanceTorque(J, 0.0, 0.01, 1), std::invalid_argument);
  EXPECT_THROW(DisturbanceTorque(J, -1e-10, 0.01, 1), std::invalid_argument);
  EXPECT_THROW(DisturbanceTorque(J, std::nan(""), 0.01, 1), std::invalid_argument);
  EXPECT_THROW(DisturbanceTorque(J, 1e-10, 0.0, 1), std::invalid_argument);
  EXPECT_THROW(DisturbanceTorque(J, 1e300, 1e-300, 1), std::invalid_argument);  // σ not finite
  EXPECT_THROW(DisturbanceTorque(-J, 1e-10, 0.01, 1), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::services
