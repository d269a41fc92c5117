// The four services in one process on the in-process bus with a scenario as shipped (controller
// on the estimate), the demo and the 3U CubeSat: the thresholds of the system test, estimate error
// < 1° from 100 s on and final pointing error < 2°, hold with margin.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "controller/controller_service.hpp"
#include "dynamics/dynamics_service.hpp"
#include "estimator/estimator_service.hpp"
#include "sensors/sensors_service.hpp"
#include "service_test_support.hpp"

namespace qvsim::services {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct FullLoopRun final {
  DynamicsSummary dynamics;
  ControllerSummary controller;
  EstimatorSummary estimator;
  SensorsSummary sensors;
  double worst_estimate_after_100 = 0.0;  // rad
  double final_error = 0.0;               // rad, to the target
};

// The scenario as shipped, its four services on the in-process bus; the estimate is compared with
// the truth of the same tick (the state is published on every estimator output tick).
FullLoopRun run_full_loop(const std::string& name, std::uint32_t domain) {
  const core::SimScenario s = core::load_sim_scenario(std::string(QVSIM_SCENARIOS_DIR) + "/" + name);
  EXPECT_FALSE(s.controller.use_truth);
  const bus::Bus dynamics_bus = testing::make_bus(domain, "dynamics", true);
  const bus::Bus sensors_bus = testing::make_bus(domain, "sensors", true);
  const bus::Bus estimator_bus = testing::make_bus(domain, "estimator", true);
  const bus::Bus controller_bus = testing::make_bus(domain, "controller", true);
  testing::Recorder<messages::TruthState> truth(dynamics_bus);
  testing::Recorder<messages::AttitudeEstimate> estimates(dynamics_bus);
  DynamicsService dynamics(s, dynamics_bus, testing::quiet_logger("dynamics"));
  SensorsService sensors(s, sensors_bus, testing::quiet_logger("sensors"));
  EstimatorService estimator(s, estimator_bus, testing::quiet_logger("estimator"));
  ControllerService controller(s, controller_bus, testing::quiet_logger("controller"));
  auto sensing = std::async(std::launch::async, [&] { return sensors.run(std::stop_token{}); });
  auto estimating = std::async(std::launch::async, [&] { return estimator.run(std::stop_token{}); });
  auto control = std::async(std::launch::async, [&] { return controller.run(std::stop_token{}); });
  FullLoopRun run;
  run.dynamics = dynamics.run(std::stop_token{});
  run.controller = control.get();
  run.estimator = estimating.get();
  run.sensors = sensing.get();

  // State every state_publish_every_ticks (the estimator's output ticks among them).
  const std::vector<messages::TruthState> x = truth.samples();
  const std::uint64_t every = s.dynamics.state_publish_every_ticks;
  const auto ticks = static_cast<std::uint64_t>(std::llround(s.duration_s / s.dynamics.tick_s));
  EXPECT_EQ(x.size(), ticks / every + 1);
  if (x.size() != ticks / every + 1) {
    return run;
  }
  double worst_estimate_rate_after_100 = 0.0;
  for (const messages::AttitudeEstimate& est : estimates.samples()) {
    EXPECT_EQ(est.header.tick % every, 0u);
    const messages::TruthState& t = x[est.header.tick / every];
    EXPECT_EQ(t.header.tick, est.header.tick);
    if (est.header.sim_time_s >= 100.0) {
      run.worst_estimate_after_100 = std::max(run.worst_estimate_after_100, physics::angle_between(est.q_BN, t.q_BN));
      worst_estimate_rate_after_100 = std::max(worst_estimate_rate_after_100, (est.omega_BN_B - t.omega_BN_B).norm());
    }
  }
  run.final_error = physics::angle_between(x.back().q_BN, s.controller.target_q_RN);
  double settled_s = 0.0;
  for (const auto& state : x) {
    if (physics::angle_between(state.q_BN, s.controller.target_q_RN) >= 2.0 * kDeg) {
      settled_s = state.header.sim_time_s + static_cast<double>(every) * s.dynamics.tick_s;
    }
  }
  std::printf(
      "full loop, %s: pointing from %.1f s, within 2 deg from %.1f s, final pointing error %.4f deg; estimate "
      "error after 100 s at most %.4f deg, rate error %.2e rad/s\n",
      name.c_str(), run.controller.pointing_start_s, settled_s, run.final_error / kDeg,
      run.worst_estimate_after_100 / kDeg, worst_estimate_rate_after_100);
  return run;
}

void expect_ok(const FullLoopRun& run) {
  EXPECT_TRUE(run.dynamics.ok) << run.dynamics.failure;
  EXPECT_TRUE(run.controller.ok) << run.controller.failure;
  EXPECT_TRUE(run.estimator.ok);
  EXPECT_TRUE(run.sensors.ok);
  EXPECT_EQ(run.controller.safe_entries, 0u);
  EXPECT_EQ(run.controller.final_mode, ControlMode::pointing);
}

TEST(FullLoop, DemoConvergesOnTheEstimate) {
  const FullLoopRun run = run_full_loop("demo.yaml", 51);
  expect_ok(run);
  EXPECT_LT(run.worst_estimate_after_100, 0.8 * kDeg) << "threshold 1°, with margin";
  EXPECT_LT(run.final_error, 1.0 * kDeg) << "threshold 2°, with margin";
}

TEST(FullLoop, CubeSat3uConvergesOnTheEstimate) {
  // Inertia 0.01–0.04 kg m², 1 mN m / 5 mN m s wheels, sun sensor, magnetometer and gyro (the
  // gyro-driven MEKF): the demo's thresholds, and the wheels never at a limit.
  const FullLoopRun run = run_full_loop("cubesat_3u.yaml", 52);
  expect_ok(run);
  EXPECT_EQ(run.estimator.filter, "gyro");
  EXPECT_LT(run.controller.pointing_start_s, 60.0);
  EXPECT_EQ(run.dynamics.momentum_limited_ticks, 0u);
  EXPECT_EQ(run.dynamics.torque_limited_ticks, 0u);
  EXPECT_LT(run.worst_estimate_after_100, 0.8 * kDeg) << "threshold 1°, with margin";
  EXPECT_LT(run.final_error, 1.0 * kDeg) << "threshold 2°, with margin";
}

}  // namespace
}  // namespace qvsim::services
