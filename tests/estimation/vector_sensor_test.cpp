#include "estimation/vector_sensor.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace qvsim::estimation {
namespace {

using physics::Quat;
using physics::quat_from_xyzw;

Quat test_attitude() { return physics::normalized(quat_from_xyzw(0.3, -0.2, 0.5, 0.8)); }

TEST(VectorSensor, NoiseFreeOutputIsTheInertialVectorInBodyAxes) {
  VectorSensorConfig c;
  c.reference_N = Eigen::Vector3d(0.5, 0.5, std::sqrt(0.5));
  VectorSensor sensor(c, 1);
  const Quat q = test_attitude();
  const VectorMeasurement m = sensor.measure(3.0, q);
  // Independent: rotate r by q† with the quaternion sandwich, x_B = q† ⊗ [r;0] ⊗ q.
  const Quat r(0.0, c.reference_N.x(), c.reference_N.y(), c.reference_N.z());
  const Eigen::Vector3d expected = (q.conjugate() * r * q).vec();
  EXPECT_LT((m.b_B - expected).norm(), 1e-15);
  EXPECT_EQ(m.t_s, 3.0);
  EXPECT_EQ(m.r_N, c.reference_N);
}

TEST(VectorSensor, BiasAndMisalignmentAreApplied) {
  VectorSensorConfig c;
  c.reference_N = Eigen::Vector3d::UnitX();
  c.bias_B = Eigen::Vector3d(0.01, -0.02, 0.03);
  c.misalignment_B = Eigen::Vector3d(0.0, 0.0, 0.1);  // sensor axes turned 0.1 rad about body z
  VectorSensor sensor(c, 1);
  const VectorMeasurement m = sensor.measure(0.0, Quat::Identity());
  // x seen from axes rotated by +0.1 rad about z: [cos 0.1, −sin 0.1, 0].
  const Eigen::Vector3d expected = Eigen::Vector3d(std::cos(0.1), -std::sin(0.1), 0.0) + c.bias_B;
  EXPECT_LT((m.b_B - expected).norm(), 1e-15);
}

TEST(VectorSensor, NoiseHasTheConfiguredCovariance) {
  VectorSensorConfig c;
  c.sigma = 0.01;
  VectorSensor sensor(c, 99);
  const Quat q = test_attitude();
  const Eigen::Vector3d truth = physics::dcm(q).transpose() * c.reference_N;
  const int n = 100000;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d e = sensor.measure(i * 0.1, q).b_B - truth;
    mean += e;
    cov += e * e.transpose();
  }
  mean /= n;
  cov /= n;
  const double s2 = c.sigma * c.sigma;
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 5.0 * c.sigma / std::sqrt(n));
  // Variance standard error √(2/n)σ², covariance σ²/√n: 5-sigma bands.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(cov(i, i), s2, 5.0 * std::sqrt(2.0 / n) * s2);
    for (int j = 0; j < i; ++j) {
      EXPECT_NEAR(cov(i, j), 0.0, 5.0 * s2 / std::sqrt(n));
    }
  }
}

TEST(VectorSensor, SeededAndSequenced) {
  VectorSensorConfig c;
  c.sigma = 0.1;
  VectorSensor a(c, 5), b(c, 5), other(c, 6);
  for (std::uint64_t k = 0; k < 10; ++k) {
    const VectorMeasurement ma = a.measure(0.0, Quat::Identity());
    EXPECT_EQ(ma.seq, k);
    EXPECT_EQ(ma.b_B, b.measure(0.0, Quat::Identity()).b_B);
    EXPECT_NE(ma.b_B, other.measure(0.0, Quat::Identity()).b_B);
  }
}

TEST(VectorSensor, RejectsBadConfiguration) {
  VectorSensorConfig c;
  c.sigma = -1.0;
  EXPECT_THROW(VectorSensor(c, 0), std::invalid_argument);
  c.sigma = 0.0;
  c.reference_N.setZero();
  EXPECT_THROW(VectorSensor(c, 0), std::invalid_argument);
  c.reference_N = Eigen::Vector3d(NAN, 0.0, 0.0);
  EXPECT_THROW(VectorSensor(c, 0), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::estimation
