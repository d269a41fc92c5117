// CommandInputs: the per-tick known inputs the estimator derives from the commands, against the
// wheel model's analytic momenta (a held torque ramps h by τ·t until max_torque clips it and
// max_momentum stops it: the same figures tests/services/dynamics checks the dynamics against),
// the zero-order hold, late commands, and the window.
#include "estimator/command_inputs.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "service_test_support.hpp"

namespace qvsim::services {
namespace {

messages::ActuatorCommand command(std::uint64_t apply_tick, const Eigen::Vector3d& wheel_torques,
                                  const Eigen::Vector3d& torque_B = Eigen::Vector3d::Zero()) {
  messages::ActuatorCommand c;
  c.header.tick = apply_tick;
  c.header.sim_time_s = static_cast<double>(apply_tick) * 0.01;
  c.apply_tick = apply_tick;
  c.torque_B = torque_B;
  c.wheel_torques = wheel_torques;
  return c;
}

TEST(CommandInputs, MirrorTheWheelsUnderHeldClippedAndSaturatingCommands) {
  core::SimScenario s = testing::small_scenario(10.0);  // h = 0.01 s, 0.05 N m, 1 N m s wheels
  s.spacecraft.wheels[0].max_momentum_N_m_s = 0.2;      // 0.05 N m fills it in 4 s
  s.initial.wheel_momenta_N_m_s = Eigen::Vector3d(0.0, 0.0, 0.1);
  CommandInputs inputs(s);
  // Before any command: zero torques, the initial momenta.
  const std::vector<estimation::KnownInputs> none = inputs.inputs(0, 1);
  EXPECT_EQ(none[0].h_wheels_B, Eigen::Vector3d(0.0, 0.0, 0.1));
  EXPECT_TRUE(none[0].h_wheels_rate_B.isZero());
  EXPECT_EQ(inputs.add(command(0, Eigen::Vector3d(1.0, -0.01, 0.0), Eigen::Vector3d(1e-3, 0, 0))), 0u);
  const std::vector<estimation::KnownInputs> u = inputs.inputs(0, 600);
  for (std::size_t j = 0; j < u.size(); ++j) {
    const double t = 0.01 * static_cast<double>(j);
    EXPECT_NEAR(u[j].h_wheels_B.x(), std::min(0.05 * t, 0.2), 1e-12) << t;
    EXPECT_NEAR(u[j].h_wheels_B.y(), -0.01 * t, 1e-12) << t;
    EXPECT_EQ(u[j].h_wheels_B.z(), 0.1);
    EXPECT_EQ(u[j].tau_ext_B, Eigen::Vector3d(1e-3, 0, 0));  // held: sent once at tick 0
    // The rate is what the wheel can do over the tick: 0.05 N m clipped, then what is left of 0.2.
    const double rate_x = std::clamp((0.2 - u[j].h_wheels_B.x()) / 0.01, 0.0, 0.05);
    EXPECT_NEAR(u[j].h_wheels_rate_B.x(), rate_x, 1e-9) << t;
  }
  EXPECT_NEAR(inputs.momenta_at(600)[0], 0.2, 1e-15);
}

TEST(CommandInputs, ALateCommandChangesItsTicksOnAndTheLastOfEqualApplyTicksWins) {
  CommandInputs inputs(testing::small_scenario(10.0));
  ASSERT_TRUE(inputs.add(command(0, Eigen::Vector3d(0.01, 0, 0))));
  const std::vector<estimation::KnownInputs> before = inputs.inputs(0, 30);
  EXPECT_EQ(inputs.add(command(10, Eigen::Vector3d(0, 0.02, 0))), 10u);
  EXPECT_EQ(inputs.add(command(10, Eigen::Vector3d(0, 0.03, 0))), 10u);  // replaces the first
  const std::vector<estimation::KnownInputs> after = inputs.inputs(0, 30);
  for (std::size_t j = 0; j < 10; ++j) {
    EXPECT_EQ(after[j].h_wheels_B, before[j].h_wheels_B);
    EXPECT_EQ(after[j].h_wheels_rate_B, before[j].h_wheels_rate_B);
  }
  EXPECT_EQ(after[10].h_wheels_B, before[10].h_wheels_B);  // the momentum at its start is the earlier ticks'
  EXPECT_EQ(after[10].h_wheels_rate_B, Eigen::Vector3d(0, 0.03, 0));
  EXPECT_NEAR(after[29].h_wheels_B.y(), 0.03 * 0.19, 1e-15);
  EXPECT_NEAR(after[29].h_wheels_B.x(), 0.01 * 0.10, 1e-15);
}

TEST(CommandInputs, ForgetsBeforeItsWindowAndRefusesWhatItCanNoLongerRecompute) {
  CommandInputs inputs(testing::small_scenario(10.0));
  ASSERT_TRUE(inputs.add(command(0, Eigen::Vector3d(0.01, 0, 0))));
  ASSERT_TRUE(inputs.add(command(10, Eigen::Vector3d(0.02, 0, 0))));
  const std::vector<estimation::KnownInputs> kept = inputs.inputs(20, 40);
  inputs.forget_before(20);
  EXPECT_EQ(inputs.first_tick(), 20u);
  EXPECT_THROW((void)inputs.inputs(19, 21), std::out_of_range);
  EXPECT_FALSE(inputs.add(command(15, Eigen::Vector3d(0.5, 0, 0))));  // before the window: ignored
  const std::vector<estimation::KnownInputs> again = inputs.inputs(20, 40);
  for (std::size_t j = 0; j < kept.size(); ++j) {
    EXPECT_EQ(again[j].h_wheels_B, kept[j].h_wheels_B);  // the command held at tick 20 stays
    EXPECT_EQ(again[j].h_wheels_rate_B, kept[j].h_wheels_rate_B);
  }
  messages::ActuatorCommand two_wheels = command(30, Eigen::Vector3d::Zero());
  two_wheels.wheel_torques = Eigen::Vector2d(0.01, 0.0);
  EXPECT_THROW((void)inputs.add(two_wheels), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::services
