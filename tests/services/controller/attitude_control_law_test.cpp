// The controller's laws against analytic MRPs, conservation (detumble) and a reference plant
// (pointing), and the allocation's geometry.
#include "controller/attitude_control_law.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "wheel_plant.hpp"

namespace qvsim::services {
namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

std::vector<physics::ReactionWheel> orthogonal_wheels(double max_torque = 0.05) {
  std::vector<physics::ReactionWheel> w(3);
  for (int i = 0; i < 3; ++i) {
    w[static_cast<std::size_t>(i)] = physics::ReactionWheel{Vector3d::Unit(i), max_torque, 10.0};
  }
  return w;
}

Eigen::Matrix3d inertia() { return Vector3d(10, 12, 8).asDiagonal(); }

Eigen::Matrix3Xd axes_of(const std::vector<physics::ReactionWheel>& wheels) {
  Eigen::Matrix3Xd g(3, static_cast<Eigen::Index>(wheels.size()));
  for (std::size_t i = 0; i < wheels.size(); ++i) {
    g.col(static_cast<Eigen::Index>(i)) = wheels[i].spin_axis_B;
  }
  return g;
}

TEST(MrpError, IsTanQuarterAngleAlongTheAxisTheShorterWay) {
  const Vector3d e = Vector3d(1, -2, 0.5).normalized();
  const physics::Quat q_RN = physics::exp_map(Vector3d(0.3, 0.2, -1.0));
  for (const double theta : {0.1, kPi / 2, 3.0}) {
    const physics::Quat q_BN = physics::hamilton(q_RN, physics::exp_map(theta * e));
    EXPECT_TRUE(mrp_error(q_BN, q_RN).isApprox(std::tan(theta / 4) * e, 1e-12)) << theta;
  }
  // 200° about e is 160° about −e: the shadow set keeps |σ| ≤ 1.
  const physics::Quat far = physics::hamilton(q_RN, physics::exp_map(200.0 * kPi / 180.0 * e));
  EXPECT_TRUE(mrp_error(far, q_RN).isApprox(-std::tan(160.0 * kPi / 180.0 / 4) * e, 1e-12));
  EXPECT_LT(mrp_error(far, q_RN).norm(), 1.0);
}

TEST(AttitudeControlLaw, DetumbleDampsTheRateWhileTheWheelsKeepTheMomentum) {
  core::ControllerConfig config;
  config.detumble_gain_N_m_s = 1.0;
  const auto wheels = orthogonal_wheels();
  const AttitudeControlLaw law(config, inertia(), wheels);
  physics::AttitudeState x0;
  x0.omega_BN_B = Vector3d(0.05, -0.04, 0.03);
  testing::WheelPlant plant(inertia(), axes_of(wheels), x0, Eigen::Vector3d::Zero());
  const Vector3d H0 = plant.H_N();
  double energy = plant.energy();
  for (int k = 0; k < 600; ++k) {  // 60 s at 10 Hz
    const Vector3d u = law.detumble_torque(plant.state().omega_BN_B);
    EXPECT_TRUE(u.isApprox(-plant.state().omega_BN_B, 1e-15));
    plant.hold(law.allocate(u).wheel_torques_N_m, 0.1, 0.01);
    EXPECT_LT(plant.energy(), energy) << "kinetic energy must fall every period";
    energy = plant.energy();
  }
  EXPECT_LT(plant.state().omega_BN_B.norm(), 1e-3);
  EXPECT_TRUE(plant.H_N().isApprox(H0, 1e-9)) << "wheels exchange momentum, they cannot remove it";
  EXPECT_LT((plant.rho_B() - plant.state().q_BN.conjugate() * H0).norm(), 0.02) << "the wheels hold nearly all of it";
}

TEST(AttitudeControlLaw, AllocationDeliversTheTorqueOrScalesItWhole) {
  core::ControllerConfig config;
  const AttitudeControlLaw law(config, inertia(), orthogonal_wheels(0.05));
  const Vector3d small(0.01, -0.02, 0.005);
  AttitudeControlLaw::Allocation a = law.allocate(small);
  EXPECT_TRUE(a.wheel_torques_N_m.isApprox(-small, 1e-15)) << "the body feels −τ_w";
  EXPECT_TRUE(a.torque_B.isApprox(small, 1e-15));
  EXPECT_EQ(a.scale, 1.0);
  const Vector3d big(0.2, -0.1, 0.05);
  a = law.allocate(big);
  EXPECT_NEAR(a.wheel_torques_N_m.cwiseAbs().maxCoeff(), 0.05, 1e-15);
  EXPECT_NEAR(a.torque_B.normalized().dot(big.normalized()), 1.0, 1e-15) << "direction kept";
  EXPECT_NEAR(a.scale, 0.25, 1e-15);

  // Four skewed wheels: the least-norm solution still delivers the torque exactly.
  const double c = 1.0 / std::sqrt(3.0);
  std::vector<physics::ReactionWheel> skew = {
      {{c, c, c}, 1.0, 1.0}, {{-c, c, c}, 1.0, 1.0}, {{c, -c, c}, 1.0, 1.0}, {{c, c, -c}, 1.0, 1.0}};
  const AttitudeControlLaw law4(config, inertia(), skew);
  a = law4.allocate(small);
  EXPECT_TRUE((-(axes_of(skew) * a.wheel_torques_N_m)).isApprox(small, 1e-14));
  std::vector<physics::ReactionWheel> flat = orthogonal_wheels();
  flat[2].spin_axis_B = Vector3d(1, 1, 0).normalized();
  EXPECT_THROW(AttitudeControlLaw(config, inertia(), flat), std::invalid_argument);
}

TEST(AttitudeControlLaw, PointingIsTheMrpFeedbackAndCancelsGyroscopicTorque) {
  core::ControllerConfig config;
  config.pointing_k_N_m = 0.4;
  config.pointing_p_N_m_s = 2.0;
  config.max_slew_rate_rad_s = 1.0;  // unsaturated here
  config.target_q_RN = physics::exp_map(Vector3d(0.1, 0.2, 0.3));
  const AttitudeControlLaw law(config, inertia(), orthogonal_wheels());
  const physics::Quat q_BN = physics::hamilton(config.target_q_RN, physics::exp_map(Vector3d(0.2, -0.1, 0.05)));
  const Vector3d omega(0.01, 0.02, -0.015);
  const Vector3d rho(0.3, -0.2, 0.1);
  const Vector3d sigma = mrp_error(q_BN, config.target_q_RN);
  const Vector3d expected = -0.4 * sigma - 2.0 * omega + omega.cross(inertia() * omega + rho);
  EXPECT_TRUE(law.pointing_torque(q_BN, omega, rho).isApprox(expected, 1e-14));
}

TEST(AttitudeControlLaw, PointingConvergesOnAPlantWithinTheSlewRate) {
  core::ControllerConfig config;
  config.pointing_k_N_m = 0.4;
  config.pointing_p_N_m_s = 2.5;
  config.max_slew_rate_rad_s = 0.03;
  config.target_q_RN = physics::exp_map(Vector3d(0.0, 0.0, 0.4));
  const auto wheels = orthogonal_wheels();
  const AttitudeControlLaw law(config, inertia(), wheels);
  physics::AttitudeState x0;
  x0.q_BN = physics::hamilton(config.target_q_RN, physics::exp_map(Vector3d(1.2, -0.8, 0.6)));  // ≈ 90° off
  testing::WheelPlant plant(inertia(), axes_of(wheels), x0, Eigen::Vector3d(0.2, -0.1, 0.3));
  double peak_rate = 0.0;
  for (int k = 0; k < 2000; ++k) {  // 200 s at 10 Hz
    const Vector3d u = law.pointing_torque(plant.state().q_BN, plant.state().omega_BN_B, plant.rho_B());
    plant.hold(law.allocate(u).wheel_torques_N_m, 0.1, 0.01);
    peak_rate = std::max(peak_rate, plant.state().omega_BN_B.norm());
  }
  EXPECT_LT(physics::angle_between(plant.state().q_BN, config.target_q_RN), 1e-3);
  EXPECT_LT(plant.state().omega_BN_B.norm(), 1e-4);
  EXPECT_LT(peak_rate, 1.1 * config.max_slew_rate_rad_s) << "the rate reference bounds the slew";
}

}  // namespace
}  // namespace qvsim::services
