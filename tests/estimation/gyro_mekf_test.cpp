#include "estimation/gyro_mekf.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/rate_gyro.hpp"
#include "estimation/triad.hpp"
#include "estimation/vector_sensor.hpp"
#include "physics/rk4_integrator.hpp"

namespace qvsim::estimation {
namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;

// The discrete mean map of the filter, (q, β) → (q ⊗ exp((ω_m − β)Δt), β), in error coordinates,
// differentiated by central differences: an independent check of Θ and Ψ.
Matrix6d finite_difference_transition(const physics::Quat& q, const Eigen::Vector3d& bias,
                                      const Eigen::Vector3d& omega_m, double dt) {
  const physics::Quat q_nom = q * physics::exp_map((omega_m - bias) * dt);
  const auto error_after = [&](const Vector6& dx) {
    const physics::Quat q1 = q * physics::exp_map(dx.head<3>());
    const Eigen::Vector3d b1 = bias + dx.tail<3>();
    Vector6 out;
    out.head<3>() = physics::log_map(q_nom.conjugate() * (q1 * physics::exp_map((omega_m - b1) * dt)));
    out.tail<3>() = dx.tail<3>();
    return out;
  };
  Matrix6d fd;
  const double eps = 1e-6;
  for (int j = 0; j < 6; ++j) {
    Vector6 dx = Vector6::Zero();
    dx(j) = eps;
    fd.col(j) = (error_after(dx) - error_after(-dx)) / (2.0 * eps);
  }
  return fd;
}

TEST(GyroMekf, TransitionMatrixMatchesFiniteDifferences) {
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.2, -0.1, 0.4, 0.9));
  const Eigen::Vector3d bias(0.01, -0.02, 0.005);
  for (const Eigen::Vector3d& w : {Eigen::Vector3d(0.3, -0.5, 0.8), Eigen::Vector3d(1e-4, 2e-4, -1e-4),
                                   Eigen::Vector3d(0.01, -0.02, 0.005)}) {  // the last: ω̂ = 0
    for (double dt : {0.01, 0.5, 3.0}) {
      const Matrix6d Phi = gyro_transition_matrix(w - bias, dt);
      const Matrix6d fd = finite_difference_transition(q, bias, w, dt);
      EXPECT_LT((Phi - fd).cwiseAbs().maxCoeff(), 1e-8) << "dt " << dt << " w " << w.transpose();
    }
  }
}

TEST(GyroMekf, ProcessNoiseIsTheIntegralOfTheContinuousModel) {
  // For ω̂ = 0 the error dynamics δθ̇ = −δβ − η_v, δβ̇ = η_u give
  // Q_d = ∫₀^Δt Φ(s) diag(σ_v², σ_u²) Φ(s)ᵀ ds with Φ(s) = [1 −s; 0 1]: midpoint-rule quadrature.
  const double sv = 3e-4, su = 2e-5, dt = 2.0;
  const int n = 20000;
  Eigen::Matrix2d integral = Eigen::Matrix2d::Zero();
  for (int i = 0; i < n; ++i) {
    const double s = (i + 0.5) * dt / n;
    Eigen::Matrix2d Phi;
    Phi << 1.0, -s, 0.0, 1.0;
    integral += Phi * Eigen::Vector2d(sv * sv, su * su).asDiagonal() * Phi.transpose() * (dt / n);
  }
  const Matrix6d Q = gyro_process_noise(sv, su, dt);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(Q(i, i), integral(0, 0), 1e-9 * integral(0, 0));
    EXPECT_NEAR(Q(i, i + 3), integral(0, 1), 1e-8 * std::abs(integral(0, 1)));
    EXPECT_NEAR(Q(i + 3, i + 3), integral(1, 1), 1e-12 * integral(1, 1));
  }
}

// A tumbling torque-free body seen by a biased gyro at 10 Hz and two vector sensors at 1 Hz.
struct GyroRun {
  double nees = 0.0;
  double bias_error = 0.0;
  double attitude_error = 0.0;
};

GyroRun run(std::uint64_t seed) {
  const Eigen::Matrix3d J = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
  physics::SpacecraftModel body;
  body.inertia_B = J;
  physics::Rk4Integrator truth(body);
  physics::AttitudeState x0;
  x0.omega_BN_B = Eigen::Vector3d(0.05, -0.08, 0.1);
  truth.reset(x0);

  RateGyroConfig gc;
  gc.sample_period_s = 0.1;
  gc.sigma_v = 1e-4;
  gc.sigma_u = 1e-6;
  gc.initial_bias_B = Eigen::Vector3d(2e-3, -1e-3, 1.5e-3);
  RateGyro gyro(gc, derive_seed(seed, 1));
  VectorSensorConfig sc;
  sc.sigma = 0.005;
  VectorSensor sun(sc, derive_seed(seed, 2));
  sc.sensor_id = 1;
  sc.reference_N = Eigen::Vector3d(0.0, 0.6, 0.8);
  VectorSensor mag(sc, derive_seed(seed, 3));

  const VectorMeasurement a0 = sun.measure(0.0, x0.q_BN);
  const VectorMeasurement b0 = mag.measure(0.0, x0.q_BN);
  const TriadSolution fix = triad(a0.b_B, b0.b_B, a0.r_N, b0.r_N, a0.sigma, b0.sigma);
  GyroMekfState s0;
  s0.q_BN = fix.q_BN;
  s0.P.setZero();
  s0.P.topLeftCorner<3, 3>() = fix.covariance_B;
  s0.P.bottomRightCorner<3, 3>() = std::pow(5e-3, 2) * Eigen::Matrix3d::Identity();  // β̂₀ = 0
  GyroMekfOptions options;
  options.sigma_v = gc.sigma_v;
  options.sigma_u = gc.sigma_u;
  GyroMekf filter(s0, options);

  for (int k = 1; k <= 3000; ++k) {
    const double t = 0.1 * k;
    const physics::Quat q_before = physics::normalized(truth.state().q_BN);
    for (int i = 0; i < 10; ++i) {
      truth.advance(0.01);
    }
    const physics::Quat q_true = physics::normalized(truth.state().q_BN);
    // An integrating gyro: the sample at t reports the mean rate of (t − Δt, t], the one whose
    // exp is the interval's rotation, and the filter predicts over that interval with it.
    const Eigen::Vector3d mean_rate = physics::log_map(q_before.conjugate() * q_true) / 0.1;
    const GyroMeasurement g = gyro.measure(t, mean_rate);
    EXPECT_TRUE(filter.predict(g.omega_m_B, 0.1));
    if (k % 10 == 0) {
      const std::vector<VectorMeasurement> z = {sun.measure(t, q_true), mag.measure(t, q_true)};
      EXPECT_EQ(filter.update(z), UpdateStatus::applied);
    }
  }
  const physics::Quat q_true = physics::normalized(truth.state().q_BN);
  Vector6 dx;
  dx.head<3>() = physics::log_map(filter.state().q_BN.conjugate() * q_true);
  dx.tail<3>() = gyro.bias_B() - filter.state().bias_B;
  GyroRun r;
  r.nees = dx.dot(filter.state().P.ldlt().solve(dx));
  r.bias_error = dx.tail<3>().norm();
  r.attitude_error = dx.head<3>().norm();
  EXPECT_TRUE(filter.health().ok());
  return r;
}

TEST(GyroMekf, EstimatesTheBiasConsistently) {
  // 20 runs of 300 s. The sum of 20 independent NEES at the final time is χ²(120): its
  // 0.1 % / 99.9 % quantiles are 77.7 / 173.7 (Wilson–Hilferty).
  const int runs = 20;
  double nees = 0.0;
  double worst_bias = 0.0;
  for (int s = 0; s < runs; ++s) {
    const GyroRun r = run(static_cast<std::uint64_t>(s));
    nees += r.nees;
    worst_bias = std::max(worst_bias, r.bias_error);
    EXPECT_LT(r.attitude_error, 1e-2);  // sanity; the NEES band below is the real test
  }
  EXPECT_GT(nees, 77.7);
  EXPECT_LT(nees, 173.7);
  EXPECT_LT(worst_bias, 2e-4);  // from 2.7e-3 rad/s initial error
}

}  // namespace
}  // namespace qvsim::estimation
