#include "messages/actuator_command.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace qvsim::messages {
namespace {

ActuatorCommand good() {
  ActuatorCommand c;
  c.header = {4, 100, 10.0, 1'767'225'600'000'000'000, "controller"};
  c.apply_tick = 101;
  c.torque_B = {1e-3, 0.0, -2e-3};
  c.wheel_torques = Eigen::VectorXd::Constant(4, 5e-3);
  return c;
}

TEST(ActuatorCommand, AcceptsACommand) {
  EXPECT_TRUE(validate(good()).ok());
  ActuatorCommand no_wheels = good();
  no_wheels.wheel_torques.resize(0);
  no_wheels.apply_tick = no_wheels.header.tick;  // applying on the tick it was computed is allowed
  EXPECT_TRUE(validate(no_wheels).ok());
  ActuatorCommand twelve = good();
  twelve.wheel_torques = Eigen::VectorXd::Zero(kMaxWheels);
  EXPECT_TRUE(validate(twelve).ok());
}

TEST(ActuatorCommand, RejectsEachDefectWithItsReasonAndField) {
  ActuatorCommand c = good();
  c.header.sim_time_s = -5.0;
  EXPECT_EQ(validate(c).reason, Reason::bad_timestamp);

  c = good();
  c.torque_B.y() = std::nan("");
  EXPECT_EQ(validate(c).reason, Reason::non_finite);
  EXPECT_EQ(validate(c).field, "torque_B");

  c = good();
  c.torque_B = {0.0, 0.0, 1.5e3};
  EXPECT_EQ(validate(c).reason, Reason::out_of_range);

  c = good();
  c.wheel_torques = Eigen::VectorXd::Zero(kMaxWheels + 1);
  EXPECT_EQ(validate(c).reason, Reason::bad_size);
  EXPECT_EQ(validate(c).field, "wheel_torques");

  c = good();
  c.wheel_torques[3] = std::nan("");
  EXPECT_EQ(validate(c).reason, Reason::non_finite);

  c = good();
  c.wheel_torques[0] = -1.1e3;
  EXPECT_EQ(validate(c).reason, Reason::out_of_range);
  EXPECT_EQ(validate(c).field, "wheel_torques");

  c = good();
  c.apply_tick = 99;
  EXPECT_EQ(validate(c).reason, Reason::inconsistent);
  EXPECT_EQ(validate(c).field, "apply_tick");
}

}  // namespace
}  // namespace qvsim::messages
