#include "estimation/rate_gyro.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace qvsim::estimation {
namespace {

TEST(RateGyro, WhiteNoiseVarianceIsArwSquaredOverDt) {
  RateGyroConfig c;
  c.sample_period_s = 0.05;
  c.sigma_v = 1e-4;
  c.initial_bias_B = Eigen::Vector3d(1e-3, -2e-3, 3e-3);
  RateGyro gyro(c, 11);
  const Eigen::Vector3d omega(0.1, -0.2, 0.3);
  const int n = 60000;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  for (int k = 1; k <= n; ++k) {
    const Eigen::Vector3d e = gyro.measure(k * c.sample_period_s, omega).omega_m_B - omega - c.initial_bias_B;
    mean += e;
    var += e.cwiseProduct(e);
  }
  mean /= n;
  var /= n;
  const double s2 = c.sigma_v * c.sigma_v / c.sample_period_s;
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 5.0 * std::sqrt(s2 / n));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(var(i), s2, 5.0 * std::sqrt(2.0 / n) * s2);
  }
  EXPECT_EQ(gyro.bias_B(), c.initial_bias_B);  // σ_u = 0: the bias stays put
}

TEST(RateGyro, BiasIsARandomWalkAndTheRateSeesItsIntervalMean) {
  RateGyroConfig c;
  c.sample_period_s = 0.2;
  c.sigma_u = 1e-5;
  RateGyro gyro(c, 12);
  const int n = 60000;
  double step_var = 0.0;
  double residual_var = 0.0;
  Eigen::Vector3d prev = gyro.bias_B();
  for (int k = 1; k <= n; ++k) {
    const Eigen::Vector3d w = gyro.measure(k * c.sample_period_s, Eigen::Vector3d::Zero()).omega_m_B;
    const Eigen::Vector3d step = gyro.bias_B() - prev;
    const Eigen::Vector3d residual = w - 0.5 * (gyro.bias_B() + prev);
    step_var += step.squaredNorm() / 3.0;
    residual_var += residual.squaredNorm() / 3.0;
    prev = gyro.bias_B();
  }
  step_var /= n;
  residual_var /= n;
  const double u2 = c.sigma_u * c.sigma_u;
  const double band = 5.0 * std::sqrt(2.0 / (3.0 * n));
  EXPECT_NEAR(step_var / (u2 * c.sample_period_s), 1.0, band);                    // σ_u² Δt
  EXPECT_NEAR(residual_var / (u2 * c.sample_period_s / 12.0), 1.0, band);         // σ_u² Δt / 12
}

TEST(RateGyro, SeededAndSequenced) {
  RateGyroConfig c;
  c.sigma_v = 1e-3;
  c.sigma_u = 1e-4;
  RateGyro a(c, 3), b(c, 3);
  for (std::uint64_t k = 0; k < 20; ++k) {
    const GyroMeasurement ma = a.measure(0.1 * static_cast<double>(k), Eigen::Vector3d::Zero());
    EXPECT_EQ(ma.seq, k);
    EXPECT_EQ(ma.omega_m_B, b.measure(0.1 * static_cast<double>(k), Eigen::Vector3d::Zero()).omega_m_B);
  }
}

TEST(RateGyro, RejectsBadConfiguration) {
  RateGyroConfig c;
  c.sample_period_s = 0.0;
  EXPECT_THROW(RateGyro(c, 0), std::invalid_argument);
  c.sample_period_s = 0.1;
  c.sigma_v = -1.0;
  EXPECT_THROW(RateGyro(c, 0), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::estimation
