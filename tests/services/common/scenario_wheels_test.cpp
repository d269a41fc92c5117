// The scenario's wheels as the physics model gets them (common/scenario_wheels.hpp): every field
// of every wheel, in order, with the initial momenta.
#include "common/scenario_wheels.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace qvsim::services {
namespace {

TEST(ScenarioWheels, CarriesEveryWheelAndItsInitialMomentum) {
  core::SimScenario s;
  const Eigen::Vector3d skew = Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  s.spacecraft.wheels = {core::WheelConfig{Eigen::Vector3d::UnitZ(), 0.02, 0.5}, core::WheelConfig{skew, 0.07, 2.5}};
  s.initial.wheel_momenta_N_m_s = Eigen::Vector2d(0.1, -0.3);
  const physics::ReactionWheels wheels = scenario_wheels(s);
  ASSERT_EQ(wheels.size(), 2u);
  EXPECT_EQ(wheels.wheels()[0].spin_axis_B, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(wheels.wheels()[0].max_torque_N_m, 0.02);
  EXPECT_EQ(wheels.wheels()[0].max_momentum_N_m_s, 0.5);
  EXPECT_EQ(wheels.wheels()[1].spin_axis_B, skew);
  EXPECT_EQ(wheels.wheels()[1].max_torque_N_m, 0.07);
  EXPECT_EQ(wheels.wheels()[1].max_momentum_N_m_s, 2.5);
  EXPECT_EQ(wheels.momenta(), Eigen::Vector2d(0.1, -0.3));
  s.initial.wheel_momenta_N_m_s = Eigen::Vector3d::Zero();
  EXPECT_THROW(scenario_wheels(s), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::services
