#include "estimation/mekf_update.hpp"

#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "estimation/random_stream.hpp"

namespace qvsim::estimation {
namespace {

using physics::Quat;

Matrix6d random_covariance(RandomStream& rng, double scale) {
  Matrix6d L;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      L(i, j) = rng.normal();
    }
  }
  return scale * (L * L.transpose() + 0.1 * Matrix6d::Identity());
}

std::vector<VectorMeasurement> measurements_of(const Quat& q_true, RandomStream& rng, int count, double sigma) {
  std::vector<VectorMeasurement> out;
  for (int i = 0; i < count; ++i) {
    VectorMeasurement m;
    m.sensor_id = i;
    m.r_N = rng.normal3().normalized() * (1.0 + i);  // deliberately not unit
    m.sigma = sigma * (1.0 + 0.5 * i);
    m.b_B = physics::dcm(q_true).transpose() * m.r_N + m.sigma * rng.normal3();
    out.push_back(m);
  }
  return out;
}

TEST(MekfUpdate, MeasurementJacobianMatchesFiniteDifferences) {
  // H = [S(b̂) 0] is the derivative of b(δθ) = A(q̂ ⊗ exp(δθ)) r at δθ = 0.
  const Quat q = physics::normalized(physics::quat_from_xyzw(0.1, 0.7, -0.3, 0.6));
  const Eigen::Vector3d r(0.3, -0.5, 0.8);
  Eigen::Matrix3d fd;
  const double eps = 1e-6;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(j) = eps;
    const auto b = [&](const Eigen::Vector3d& dt) -> Eigen::Vector3d {
      return physics::dcm(q * physics::exp_map(dt)).transpose() * r;
    };
    fd.col(j) = (b(d) - b(-d)) / (2.0 * eps);
  }
  EXPECT_LT((fd - physics::skew(physics::dcm(q).transpose() * r)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(MekfUpdate, NoiseFreeMeasurementsPullTowardTheTruth) {
  RandomStream rng(3);
  const Quat q_true = physics::normalized(physics::quat_from_xyzw(0.2, 0.1, -0.4, 0.85));
  const Quat q_hat = q_true * physics::exp_map(Eigen::Vector3d(0.01, -0.02, 0.015));
  std::vector<VectorMeasurement> z = measurements_of(q_true, rng, 2, 1e-6);
  for (VectorMeasurement& m : z) {
    m.b_B = physics::dcm(q_true).transpose() * m.r_N;
  }
  Quat q = q_hat;
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  Matrix6d P = Matrix6d::Identity() * 1e-2;
  ASSERT_EQ(vector_update(q, w, P, z, {}), UpdateStatus::applied);
  // First-order linearisation: the residual error is O(|δθ|²) ≈ 1e-4 rad.
  EXPECT_LT(physics::angle_between(q, q_true), 2e-4);
  EXPECT_GT(physics::angle_between(q_hat, q_true), 0.02);
}

TEST(MekfUpdate, SequentialEqualsBatchToRoundOff) {
  RandomStream rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Quat q = physics::normalized(physics::quat_from_xyzw(Eigen::Vector4d(rng.normal(), rng.normal(),
                                                                                rng.normal(), rng.normal())));
    const Matrix6d P = random_covariance(rng, 1e-4);
    const int count = 2 + trial % 6;  // also beyond the batch block of four vectors
    const std::vector<VectorMeasurement> z =
        measurements_of(q * physics::exp_map(0.01 * rng.normal3()), rng, count, 0.01);
    const Correction batch = compute_correction(q, P, z, UpdateMode::batch);
    const Correction seq = compute_correction(q, P, z, UpdateMode::sequential);
    ASSERT_EQ(batch.status, UpdateStatus::applied);
    ASSERT_EQ(seq.status, UpdateStatus::applied);
    EXPECT_LT((batch.dx - seq.dx).norm(), 1e-12 * batch.dx.norm());
    EXPECT_LT((batch.P - seq.P).norm(), 1e-11 * P.norm());
  }
}

TEST(MekfUpdate, BatchEqualsTheTextbookStackedUpdate) {
  // Independent reference: explicit stacked H, R, S⁻¹ by full-pivot LU, K = P Hᵀ S⁻¹,
  // the non-Joseph form P⁺ = (1 − KH) P (equal to Joseph for the optimal gain).
  RandomStream rng(5);
  const Quat q = physics::normalized(physics::quat_from_xyzw(0.3, -0.1, 0.2, 0.9));
  const Matrix6d P = random_covariance(rng, 1e-3);
  const std::vector<VectorMeasurement> z = measurements_of(q, rng, 3, 0.02);
  const int rows = 9;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(rows, 6);
  Eigen::VectorXd y(rows);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(rows, rows);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d b_hat = physics::dcm(q).transpose() * z[static_cast<std::size_t>(i)].r_N;
    H.block(3 * i, 0, 3, 3) = physics::skew(b_hat);
    y.segment(3 * i, 3) = z[static_cast<std::size_t>(i)].b_B - b_hat;
    R.block(3 * i, 3 * i, 3, 3) = std::pow(z[static_cast<std::size_t>(i)].sigma, 2) * Eigen::Matrix3d::Identity();
  }
  const Eigen::MatrixXd S = H * P * H.transpose() + R;
  const Eigen::MatrixXd K = P * H.transpose() * S.fullPivLu().inverse();
  const Eigen::VectorXd dx = K * y;
  const Eigen::MatrixXd P_plus = (Eigen::MatrixXd::Identity(6, 6) - K * H) * P;
  const Correction c = compute_correction(q, P, z, UpdateMode::batch);
  EXPECT_LT((c.dx - dx).norm(), 1e-12 * dx.norm());
  EXPECT_LT((c.P - P_plus).norm(), 1e-10 * P_plus.norm());
  EXPECT_EQ(c.P, c.P.transpose());
}

TEST(MekfUpdate, NisOfAHandMadeCaseIsTheClosedForm) {
  // q̂ = 1, P = blkdiag(p 1, 1), one vector r = x̂: b̂ = x̂, S(x̂) S(x̂)ᵀ = 1 − x̂x̂ᵀ, so
  // S = diag(σ², p + σ², p + σ²) and NIS = y_x²/σ² + (y_y² + y_z²)/(p + σ²).
  const double p = 4e-4;
  const double sigma = 0.01;
  Matrix6d P = Matrix6d::Identity();
  P.topLeftCorner<3, 3>() *= p;
  VectorMeasurement m;
  m.r_N = Eigen::Vector3d::UnitX();
  m.b_B = Eigen::Vector3d(1.003, -0.02, 0.01);
  m.sigma = sigma;
  const Correction c = compute_correction(Quat::Identity(), P, std::span(&m, 1), UpdateMode::batch);
  ASSERT_EQ(c.status, UpdateStatus::applied);
  const double expected = 0.003 * 0.003 / (sigma * sigma) + (0.02 * 0.02 + 0.01 * 0.01) / (p + sigma * sigma);
  EXPECT_NEAR(c.nis, expected, 1e-12 * expected);
}

TEST(MekfUpdate, NisIsTheStackedInnovationWeightedByTheInverseOfS) {
  // Independent reference: the stacked y, H, R of every vector, S = H P Hᵀ + R inverted in full
  // (LU), NIS = yᵀ S⁻¹ y. One block (≤ 4 vectors) is that quadratic form itself; more blocks and the
  // sequential mode give it to round-off (each block's y', S are the innovation and its covariance
  // given the earlier blocks).
  RandomStream rng(21);
  for (int trial = 0; trial < 30; ++trial) {
    const Quat q = physics::normalized(physics::quat_from_xyzw(Eigen::Vector4d(rng.normal(), rng.normal(),
                                                                                rng.normal(), rng.normal())));
    const Matrix6d P = random_covariance(rng, 1e-4);
    const int count = 1 + trial % 7;
    const std::vector<VectorMeasurement> z =
        measurements_of(q * physics::exp_map(0.01 * rng.normal3()), rng, count, 0.01);
    const int rows = 3 * count;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(rows, 6);
    Eigen::VectorXd y(rows);
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(rows, rows);
    for (int i = 0; i < count; ++i) {
      const VectorMeasurement& m = z[static_cast<std::size_t>(i)];
      const Eigen::Vector3d b_hat = physics::dcm(q).transpose() * m.r_N;
      H.block(3 * i, 0, 3, 3) = physics::skew(b_hat);
      y.segment(3 * i, 3) = m.b_B - b_hat;
      R.block(3 * i, 3 * i, 3, 3) = m.sigma * m.sigma * Eigen::Matrix3d::Identity();
    }
    const Eigen::MatrixXd S = H * P * H.transpose() + R;
    const double expected = y.dot(S.fullPivLu().inverse() * y);
    const Correction batch = compute_correction(q, P, z, UpdateMode::batch);
    const Correction seq = compute_correction(q, P, z, UpdateMode::sequential);
    ASSERT_EQ(batch.status, UpdateStatus::applied);
    ASSERT_EQ(seq.status, UpdateStatus::applied);
    EXPECT_NEAR(batch.nis, expected, 1e-10 * expected) << count << " vectors";
    EXPECT_NEAR(seq.nis, expected, 1e-10 * expected) << count << " vectors";
    // vector_update hands the same value on.
    Quat q1 = q;
    Eigen::Vector3d w1 = Eigen::Vector3d::Zero();
    Matrix6d P1 = P;
    double nis = -1.0;
    ASSERT_EQ(vector_update(q1, w1, P1, z, {}, &nis), UpdateStatus::applied);
    EXPECT_EQ(nis, batch.nis);
  }
}

TEST(MekfUpdate, NisStatisticsCountNewInformationOnly) {
  NisStatistics s;
  EXPECT_EQ(s.per_dof_mean(), 0.0);
  s.record(6.0, 2, true);
  s.record(3.0, 1, true);
  s.record(12.0, 2, false);  // a replay of an unchanged batch: the last value only
  s.record(std::numeric_limits<double>::quiet_NaN(), 2, true);
  EXPECT_EQ(s.last, 12.0);
  EXPECT_EQ(s.last_dof, 6u);
  EXPECT_EQ(s.count, 2u);
  EXPECT_EQ(s.per_dof_mean(), 1.0);
}

TEST(MekfUpdate, ResetKeepsTheQuaternionUnitAndComposesOnTheRight) {
  RandomStream rng(8);
  Quat q = Quat::Identity();
  Quat reference = Quat::Identity();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < 10000; ++i) {
    Vector6d dx;
    dx.head<3>() = 0.5 * rng.normal3();  // large corrections too
    dx.tail<3>() = rng.normal3();
    apply_reset(dx, q, w);
    // Independent composition: the angle-axis rotation applied in body axes.
    reference = reference * Quat(Eigen::AngleAxisd(dx.head<3>().norm(), dx.head<3>().normalized()));
    w_sum += dx.tail<3>();
    ASSERT_NEAR(q.norm(), 1.0, 4.0 * std::numeric_limits<double>::epsilon());
  }
  EXPECT_LT(physics::angle_between(q, reference.normalized()), 1e-10);
  EXPECT_LT((w - w_sum).norm(), 1e-12);
}

TEST(MekfUpdate, CovarianceResetAppliesTheFirstOrderRotation) {
  RandomStream rng(2);
  const Quat q = Quat::Identity();
  const Matrix6d P = random_covariance(rng, 1e-2);
  const std::vector<VectorMeasurement> z = measurements_of(q * physics::exp_map(Eigen::Vector3d(0.05, 0, 0)), rng, 2, 0.01);
  const Correction c = compute_correction(q, P, z, UpdateMode::batch);
  Quat q1 = q;
  Eigen::Vector3d w1 = Eigen::Vector3d::Zero();
  Matrix6d P1 = P;
  UpdateOptions options;
  options.covariance_reset = true;
  ASSERT_EQ(vector_update(q1, w1, P1, z, options), UpdateStatus::applied);
  Matrix6d T = Matrix6d::Identity();
  T.topLeftCorner<3, 3>() -= 0.5 * physics::skew(c.dx.head<3>());
  EXPECT_LT((P1 - T * c.P * T.transpose()).norm(), 1e-14 * P1.norm());
}

TEST(MekfUpdate, FailuresAreReportedAndLeaveTheStateUntouched) {
  RandomStream rng(4);
  const Quat q0 = Quat::Identity();
  std::vector<VectorMeasurement> z = measurements_of(q0, rng, 2, 0.01);
  Quat q = q0;
  Eigen::Vector3d w(1, 2, 3);
  Matrix6d P = -Matrix6d::Identity();  // makes S indefinite
  EXPECT_EQ(vector_update(q, w, P, z, {}), UpdateStatus::innovation_not_positive_definite);
  EXPECT_EQ(q.coeffs(), q0.coeffs());
  EXPECT_EQ(w, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(P, -Matrix6d::Identity());
  z[0].sigma = 0.0;
  P = Matrix6d::Identity();
  EXPECT_THROW(vector_update(q, w, P, z, {}), std::invalid_argument);
}

TEST(MekfUpdate, HealthCheckFlagsEachDefect) {
  RandomStream rng(9);
  const Matrix6d good = random_covariance(rng, 1.0);
  EXPECT_TRUE(check_covariance(good).ok());
  Matrix6d bad = good;
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(check_covariance(bad).finite);
  bad = good;
  bad(0, 1) += 1e-6;
  EXPECT_FALSE(check_covariance(bad).symmetric);
  bad = good;
  bad(3, 3) = -1.0;
  const CovarianceHealth h = check_covariance(bad);
  EXPECT_TRUE(h.symmetric);
  EXPECT_FALSE(h.positive_definite);
  EXPECT_LT(h.min_eigenvalue, 0.0);
}

}  // namespace
}  // namespace qvsim::estimation
