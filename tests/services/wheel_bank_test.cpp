// The reaction-wheel model: torque clipping, the momentum limit, and ρ = G h.
#include "common/wheel_bank.hpp"

#include <gtest/gtest.h>

namespace qvsim::services {
namespace {

WheelBank three_wheels(const Eigen::Vector3d& h0) {
  std::vector<core::WheelConfig> wheels(3);
  for (int i = 0; i < 3; ++i) {
    wheels[static_cast<std::size_t>(i)].axis_B = Eigen::Vector3d::Unit(i);
    wheels[static_cast<std::size_t>(i)].max_torque_N_m = 0.05;
    wheels[static_cast<std::size_t>(i)].max_momentum_N_m_s = 1.0;
  }
  return WheelBank(wheels, h0);
}

TEST(WheelBank, IntegratesTorqueIntoMomentumAlongTheAxes) {
  WheelBank bank = three_wheels(Eigen::Vector3d(0.1, 0.0, -0.2));
  const Eigen::Vector3d tau(0.01, -0.02, 0.03);
  for (int k = 0; k < 100; ++k) {
    const WheelBank::Step step = bank.feasible(tau, 0.01);
    EXPECT_EQ(step.torques_N_m, tau);
    EXPECT_EQ(step.torque_limited + step.momentum_limited, 0u);
    bank.advance(step.torques_N_m, 0.01);
  }
  const Eigen::Vector3d expected = Eigen::Vector3d(0.1, 0.0, -0.2) + tau * 1.0;  // h0 + τ t
  EXPECT_TRUE(bank.momenta().isApprox(expected, 1e-13));
  EXPECT_TRUE(bank.momentum_B().isApprox(expected, 1e-13));
}

TEST(WheelBank, ClipsTorqueAtItsLimit) {
  const WheelBank bank = three_wheels(Eigen::Vector3d::Zero());
  const WheelBank::Step step = bank.feasible(Eigen::Vector3d(1.0, -1.0, 0.01), 0.01);
  EXPECT_EQ(step.torques_N_m, Eigen::Vector3d(0.05, -0.05, 0.01));
  EXPECT_EQ(step.torque_limited, 2u);
}

TEST(WheelBank, StopsAtTheMomentumLimitButCanSlowDown) {
  WheelBank bank = three_wheels(Eigen::Vector3d(0.9995, -0.9995, 0.0));
  WheelBank::Step step = bank.feasible(Eigen::Vector3d(0.05, -0.05, 0.0), 0.1);
  EXPECT_NEAR(step.torques_N_m[0], 0.005, 1e-12);  // only the 0.0005 N m s left, over 0.1 s
  EXPECT_NEAR(step.torques_N_m[1], -0.005, 1e-12);
  EXPECT_EQ(step.momentum_limited, 2u);
  bank.advance(step.torques_N_m, 0.1);
  EXPECT_DOUBLE_EQ(bank.momenta()[0], 1.0);
  step = bank.feasible(Eigen::Vector3d(0.05, 0.05, 0.0), 0.1);
  EXPECT_EQ(step.torques_N_m[0], 0.0) << "at the limit: no further";
  EXPECT_EQ(step.torques_N_m[1], 0.05) << "away from the limit: free";
}

TEST(WheelBank, MapsSkewedAxes) {
  std::vector<core::WheelConfig> wheels(4);
  const double c = 1.0 / std::sqrt(3.0);
  const Eigen::Vector3d axes[4] = {{c, c, c}, {-c, c, c}, {c, -c, c}, {c, c, -c}};
  for (int i = 0; i < 4; ++i) {
    wheels[static_cast<std::size_t>(i)] = core::WheelConfig{axes[i], 0.1, 1.0};
  }
  const Eigen::Vector4d h(0.1, 0.2, -0.3, 0.4);
  const WheelBank bank(wheels, h);
  const Eigen::Vector3d rho = 0.1 * axes[0] + 0.2 * axes[1] - 0.3 * axes[2] + 0.4 * axes[3];
  EXPECT_TRUE(bank.momentum_B().isApprox(rho, 1e-15));
  EXPECT_THROW(WheelBank(wheels, Eigen::Vector3d::Zero()), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::services
