// The controller service alone on the in-process bus with scripted estimates: the detumble law's
// sign and the command schedule, bad estimates rejected and never used, pointing convergence on
// a reference plant (RK4, not the dynamics service), and safe mode on a stale estimate.
#include "controller/controller_service.hpp"

#include <chrono>
#include <future>
#include <numbers>
#include <thread>

#include <gtest/gtest.h>

#include "controller/attitude_control_law.hpp"
#include "service_test_support.hpp"
#include "wheel_plant.hpp"

namespace qvsim::services {
namespace {

using messages::ActuatorCommand;
using messages::AttitudeEstimate;
using testing::Recorder;

AttitudeEstimate estimate(std::uint64_t tick, double tick_s, const physics::Quat& q, const Eigen::Vector3d& omega) {
  AttitudeEstimate e;
  e.header.tick = tick;
  e.header.sim_time_s = static_cast<double>(tick) * tick_s;
  e.q_BN = q;
  e.omega_BN_B = omega;
  e.covariance = 1e-6 * Eigen::MatrixXd::Identity(6, 6);
  return e;
}

messages::Event run_complete(std::uint64_t tick) {
  return make_event(messages::EventKind::info, messages::Severity::info, EventCode::run_complete, "done", tick, 0.0);
}

/// Waits until `n` commands have been recorded (or a few seconds passed).
bool wait_for_commands(const Recorder<ActuatorCommand>& commands, std::size_t n) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (commands.samples().size() < n) {
    if (std::chrono::steady_clock::now() > deadline) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

TEST(ControllerService, DetumbleCommandsOpposeTheRateOnEveryControlTick) {
  core::SimScenario s = testing::small_scenario(1.0);
  s.controller.detumble_gain_N_m_s = 2.0;
  const bus::Bus bus = testing::make_bus(31, "test", true);
  Recorder<ActuatorCommand> commands(bus);
  Recorder<messages::Event> events(bus);
  auto estimates = bus.writer<AttitudeEstimate>();
  auto event_out = bus.writer<messages::Event>();
  ControllerService controller(s, bus, testing::quiet_logger("controller"));

  const Eigen::Vector3d omega(0.02, -0.01, 0.03);
  for (std::uint64_t j = 0; j < 100; j += 10) {
    if (j == 30) {
      AttitudeEstimate bad = estimate(j, 0.01, physics::Quat::Identity(), -omega);
      bad.q_BN.coeffs() *= 2.0;  // not unit: the bus refuses it
      bad.header.seq = 500;
      bad.header.source = "intruder";
      bad.header.wall_time_ns = 1'700'000'000'000'000'000;
      estimates.write_raw(bad);
      AttitudeEstimate future = estimate(j, 0.01, physics::Quat::Identity(), -omega);
      future.header.sim_time_s = 5.0;  // after its tick's time: the controller drops it
      estimates.write(future);
    }
    estimates.write(estimate(j, 0.01, physics::Quat::Identity(), omega));
  }
  auto result = std::async(std::launch::async, [&] { return controller.run(std::stop_token{}); });
  ASSERT_TRUE(wait_for_commands(commands, 10));
  event_out.write(run_complete(100));
  const ControllerSummary summary = result.get();

  ASSERT_TRUE(summary.ok) << summary.failure;
  EXPECT_TRUE(summary.run_complete_seen);
  EXPECT_EQ(summary.commands_published, 10u);
  EXPECT_EQ(summary.input_stats.rejected[static_cast<std::size_t>(messages::Reason::not_unit_quaternion)], 1u);
  EXPECT_EQ(summary.inputs_bad_time, 1u);
  const std::vector<ActuatorCommand> sent = commands.samples();
  ASSERT_EQ(sent.size(), 10u);
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(sent[i].header.tick, 10 * i);
    EXPECT_EQ(sent[i].apply_tick, 10 * i);
    // Wheels get +K_d ω, so the body feels −K_d ω; K_d ω_z = 0.06 > 0.05 saturates wheel z, and
    // the whole vector is scaled, its direction kept.
    const Eigen::Vector3d body = -sent[i].wheel_torques;
    EXPECT_NEAR(body.normalized().dot(-omega.normalized()), 1.0, 1e-12) << i;
    EXPECT_NEAR(sent[i].wheel_torques.cwiseAbs().maxCoeff(), 0.05, 1e-12) << i;
  }
  EXPECT_EQ(summary.final_mode, ControlMode::detumble);
}

TEST(ControllerService, HoldsAnEstimateOverControlTicksBetweenEstimatorOutputs) {
  core::SimScenario s = testing::small_scenario(1.0);
  s.estimator.output_period_s = 0.2;             // estimates on ticks 0, 20, ...; control on 0, 10, 20, ...
  s.controller.detumble_exit_rate_rad_s = 1e-6;  // detumble throughout
  const bus::Bus bus = testing::make_bus(34, "test", true);
  Recorder<ActuatorCommand> commands(bus);
  auto estimates = bus.writer<AttitudeEstimate>();
  auto event_out = bus.writer<messages::Event>();
  ControllerService controller(s, bus, testing::quiet_logger("controller"));
  for (std::uint64_t j = 0; j < 100; j += 20) {
    const Eigen::Vector3d omega(0.0004 * static_cast<double>(j + 1), 0, 0);
    estimates.write(estimate(j, 0.01, physics::Quat::Identity(), omega));
  }
  auto result = std::async(std::launch::async, [&] { return controller.run(std::stop_token{}); });
  ASSERT_TRUE(wait_for_commands(commands, 10));
  event_out.write(run_complete(100));
  ASSERT_TRUE(result.get().ok);
  const std::vector<ActuatorCommand> sent = commands.samples();
  ASSERT_EQ(sent.size(), 10u);
  for (std::size_t i = 0; i < sent.size(); ++i) {
    const double omega_x = 0.0004 * static_cast<double>(20 * (i / 2) + 1);    // the estimate of tick 20·⌊i/2⌋
    EXPECT_DOUBLE_EQ(sent[i].wheel_torques.x(), omega_x) << "command " << i;  // τ_w = +K_d ω, K_d = 1
  }
}

TEST(ControllerService, SwitchesToPointingAndRestoresTheAttitudeOnAPlant) {
  core::SimScenario s = testing::small_scenario(150.0);
  s.controller.pointing_k_N_m = 0.4;
  s.controller.pointing_p_N_m_s = 2.5;
  s.controller.max_slew_rate_rad_s = 0.03;
  s.controller.target_q_RN = physics::exp_map(Eigen::Vector3d(0.2, -0.3, 0.5));
  const bus::Bus bus = testing::make_bus(32, "test", true);
  auto command_in = bus.reader<ActuatorCommand>();
  auto estimates = bus.writer<AttitudeEstimate>();
  auto event_out = bus.writer<messages::Event>();
  Recorder<messages::Event> events(bus);
  ControllerService controller(s, bus, testing::quiet_logger("controller"));
  auto result = std::async(std::launch::async, [&] { return controller.run(std::stop_token{}); });

  physics::AttitudeState x0;
  x0.q_BN = physics::hamilton(s.controller.target_q_RN, physics::exp_map(Eigen::Vector3d(0.0, 1.0, 0.3)));  // 60° off
  x0.omega_BN_B = Eigen::Vector3d(0.004, 0.0, -0.003);  // below the detumble exit rate
  Eigen::Matrix3Xd axes = Eigen::Matrix3d::Identity();
  testing::WheelPlant plant(s.spacecraft.inertia_B, axes, x0, Eigen::Vector3d::Zero());
  for (std::uint64_t k = 0; k < 15000; k += 10) {
    estimates.write(estimate(k, 0.01, plant.state().q_BN, plant.state().omega_BN_B));
    ASSERT_TRUE(command_in.wait(std::chrono::seconds(5))) << "no command for tick " << k;
    const ActuatorCommand c = *command_in.take_one();
    ASSERT_EQ(c.apply_tick, k);
    plant.hold(c.wheel_torques, 0.1, 0.01);
  }
  event_out.write(run_complete(15000));
  const ControllerSummary summary = result.get();
  ASSERT_TRUE(summary.ok) << summary.failure;
  EXPECT_EQ(summary.final_mode, ControlMode::pointing);
  EXPECT_EQ(summary.pointing_start_s, 0.0);
  EXPECT_LT(physics::angle_between(plant.state().q_BN, s.controller.target_q_RN), 0.1 * std::numbers::pi / 180);
  EXPECT_TRUE(testing::has_event(events.samples(), messages::EventKind::info, EventCode::mode_change));
}

TEST(ControllerService, EntersSafeModeOnAStaleEstimateAndLeavesItWhenFresh) {
  core::SimScenario s = testing::small_scenario(100.0);
  s.dynamics.lockstep = false;
  s.dynamics.real_time_factor = 1.0;
  s.controller.period_s = 0.05;
  s.estimator.output_period_s = 0.05;
  s.controller.stale_estimate_timeout_s = 0.3;
  const bus::Bus bus = testing::make_bus(33, "test", false);
  Recorder<ActuatorCommand> commands(bus);
  Recorder<messages::Event> events(bus);
  auto estimates = bus.writer<AttitudeEstimate>();
  auto event_out = bus.writer<messages::Event>();
  ControllerService controller(s, bus, testing::quiet_logger("controller"));

  // Staleness is wall-clock here: the controller stamps an estimate when it takes it, so a safe
  // entry needs a control tick more than the timeout after the tick that took the newest one, with
  // nothing written in between: every entry lies in a gap between writes (estimates, and last
  // run_complete) longer than the timeout. The silence is one such gap; a loaded machine that
  // stalls this publisher may add more, each of which may add an entry. So the test counts those
  // gaps instead of assuming there are none, and waits for the events instead of sleeping.
  using Clock = std::chrono::steady_clock;
  const auto timeout = std::chrono::duration<double>(s.controller.stale_estimate_timeout_s);
  const Eigen::Vector3d omega(0.02, 0.0, 0.0);
  std::uint64_t tick = 0;
  std::size_t long_gaps = 0;
  Clock::time_point last_write_from = Clock::now();
  const auto write = [&](const auto& write_one) {  // true after a long gap
    const Clock::time_point from = Clock::now();
    write_one();
    const bool long_gap = Clock::now() - last_write_from > timeout;
    long_gaps += long_gap ? 1 : 0;
    last_write_from = from;
    return long_gap;
  };
  const auto write_estimate = [&] {
    write([&] { estimates.write(estimate(tick, 0.01, physics::Quat::Identity(), omega)); });
    tick += 5;
  };
  // Commands after the first `from` ones: with zero wheel torque (safe mode) or rate damping.
  const auto count_commands = [&](std::size_t from, bool zero) {
    const std::vector<ActuatorCommand> sent = commands.samples();
    std::size_t n = 0;
    for (std::size_t i = from; i < sent.size(); ++i) {
      n += sent[i].wheel_torques.isZero(0.0) == zero ? 1 : 0;
    }
    return n;
  };
  const auto mode_changes = [&] {
    std::vector<messages::ServiceMode> changes;
    for (const messages::Event& e : events.samples()) {
      if (e.kind == messages::EventKind::mode_change) {
        changes.push_back(e.new_mode);
      }
    }
    return changes;
  };
  // Publishes an estimate every 50 ms until `done` holds; false if it does not within 10 s.
  const auto publish_until = [&](const auto& done) {
    const Clock::time_point give_up = Clock::now() + std::chrono::seconds(10);
    while (!done()) {
      if (Clock::now() > give_up) {
        return false;
      }
      write_estimate();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return true;
  };

  write_estimate();  // fresh from the start
  auto result = std::async(std::launch::async, [&] { return controller.run(std::stop_token{}); });
  // (EXPECT, not ASSERT, until run_complete is written: the run only ends on it.)
  EXPECT_TRUE(publish_until([&] { return count_commands(0, false) >= 6; })) << "no rate damping";
  // The estimator falls silent: safe mode, zero wheel torque.
  const std::size_t silent_from = commands.samples().size();
  const Clock::time_point give_up = Clock::now() + std::chrono::seconds(10);
  while (count_commands(silent_from, true) < 6 && Clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_GE(count_commands(silent_from, true), 6u) << "no safe mode while the estimator is silent";
  // It speaks again: back to rate damping.
  const std::size_t resumed_from = commands.samples().size();
  EXPECT_TRUE(publish_until([&] { return count_commands(resumed_from, false) >= 6; })) << "no fresh damping";
  const bool long_last_gap = write([&] { event_out.write(run_complete(tick)); });
  const ControllerSummary summary = result.get();

  ASSERT_TRUE(summary.ok) << summary.failure;
  EXPECT_GE(summary.safe_entries, 1u);
  EXPECT_LE(summary.safe_entries, long_gaps) << "a safe entry without a gap in the estimates";
  EXPECT_GE(summary.stale_inputs, 6u);
  // Each entry is left again when estimates come, back to the mode it left; only a long gap
  // before run_complete may end the run in safe mode.
  const bool ends_safe = summary.final_mode == ControlMode::safe;
  EXPECT_TRUE(!ends_safe || long_last_gap) << "safe at the end without a gap in the estimates";
  if (!ends_safe) {
    EXPECT_EQ(summary.final_mode, ControlMode::detumble) << "back to the mode it left";
  }
  std::vector<messages::ServiceMode> expected;
  for (std::size_t i = 0; i < summary.safe_entries; ++i) {
    expected.insert(expected.end(), {messages::ServiceMode::safe, messages::ServiceMode::running});
  }
  if (ends_safe) {
    expected.pop_back();
  }
  EXPECT_EQ(mode_changes(), expected);
  // Zero wheel torque in safe mode (the waits above saw enough of each kind), rate damping else.
  for (const ActuatorCommand& c : commands.samples()) {
    if (!c.wheel_torques.isZero(0.0)) {
      EXPECT_GT(c.wheel_torques.x(), 0.0) << "wheels take +K_d ω";
    }
  }
}

}  // namespace
}  // namespace qvsim::services
