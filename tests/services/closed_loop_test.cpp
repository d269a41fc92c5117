// Dynamics + controller in one process on the in-process bus, controlling on truth (use_truth)
// with the demo scenario: the tumble is damped, then the spacecraft slews to the target and holds
// it within the system test's threshold; the lockstep run is bit-identical when repeated.
#include <cmath>
#include <future>
#include <numbers>

#include <gtest/gtest.h>

#include "controller/controller_service.hpp"
#include "dynamics/dynamics_service.hpp"
#include "service_test_support.hpp"

namespace qvsim::services {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct ClosedLoop final {
  DynamicsSummary dynamics;
  ControllerSummary controller;
  std::vector<messages::TruthState> truth;
};

ClosedLoop run_closed_loop(const core::SimScenario& s, std::uint32_t domain) {
  const bus::Bus dynamics_bus = testing::make_bus(domain, "dynamics", true);
  const bus::Bus controller_bus = testing::make_bus(domain, "controller", true);
  testing::Recorder<messages::TruthState> truth(dynamics_bus);  // stands in for the sensors' reader
  DynamicsService dynamics(s, dynamics_bus, testing::quiet_logger("dynamics"));
  ControllerService controller(s, controller_bus, testing::quiet_logger("controller"));
  auto control = std::async(std::launch::async, [&] { return controller.run(std::stop_token{}); });
  ClosedLoop out;
  out.dynamics = dynamics.run(std::stop_token{});
  out.controller = control.get();
  out.truth = truth.samples();
  return out;
}

core::SimScenario demo_on_truth() {
  core::SimScenario s = core::load_sim_scenario(std::string(QVSIM_SCENARIOS_DIR) + "/demo.yaml");
  s.controller.use_truth = true;
  s.dynamics.state_publish_every_ticks = 1;  // the checks below look at every tick's state
  return s;
}

TEST(ClosedLoop, DemoDetumblesThenPointsWithinTheThresholds) {
  const core::SimScenario s = demo_on_truth();
  const ClosedLoop run = run_closed_loop(s, 41);
  ASSERT_TRUE(run.dynamics.ok) << run.dynamics.failure;
  ASSERT_TRUE(run.controller.ok) << run.controller.failure;
  EXPECT_TRUE(run.controller.run_complete_seen);
  EXPECT_EQ(run.dynamics.lockstep_timeouts, 0u);
  ASSERT_EQ(run.truth.size(), 30001u);
  EXPECT_EQ(run.dynamics.commands_applied, 3000u);

  // Detumble: the rate falls below the exit rate, and the controller then points.
  double detumbled_s = -1.0;
  for (const auto& x : run.truth) {
    if (x.omega_BN_B.norm() < s.controller.detumble_exit_rate_rad_s) {
      detumbled_s = x.header.sim_time_s;
      break;
    }
  }
  ASSERT_GT(detumbled_s, 0.0) << "never detumbled";
  EXPECT_LT(detumbled_s, 60.0);
  EXPECT_GE(run.controller.pointing_start_s, detumbled_s);
  EXPECT_LT(run.controller.pointing_start_s, detumbled_s + 1.0);
  EXPECT_EQ(run.controller.final_mode, ControlMode::pointing);

  // Pointing: within 2° (the system test's threshold) well before the end, and held.
  const auto error_at = [&](std::size_t k) {
    return physics::angle_between(run.truth[k].q_BN, s.controller.target_q_RN);
  };
  double worst_late = 0.0;
  for (std::size_t k = 20000; k < run.truth.size(); ++k) {
    worst_late = std::max(worst_late, error_at(k));
  }
  EXPECT_LT(worst_late, 0.2 * kDeg) << "error over the last 100 s";
  EXPECT_LT(error_at(30000), 0.1 * kDeg);
  // Wheels only: the inertial momentum is the initial one, now held by the wheels.
  const Eigen::Vector3d H0 = run.truth.front().H_N;
  EXPECT_LT((run.truth.back().H_N - H0).norm(), 1e-10);
  EXPECT_LT(run.truth.back().omega_BN_B.norm(), 1e-4);
  double settled_s = 0.0;  // from here on within 2°
  double peak_wheel = 0.0;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    if (error_at(k) >= 2.0 * kDeg) {
      settled_s = run.truth[k].header.sim_time_s + s.dynamics.tick_s;
    }
    peak_wheel = std::max(peak_wheel, run.truth[k].h_wheels_B.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(settled_s, 150.0);
  std::printf(
      "closed loop on truth: |omega| < %.3f rad/s at t = %.2f s, pointing from %.2f s, within 2 deg from "
      "%.2f s, error %.5f deg at %.0f s (worst %.5f deg over the last 100 s), peak |h_w| %.3f N m s, "
      "momentum-limited ticks %llu\n",
      s.controller.detumble_exit_rate_rad_s, detumbled_s, run.controller.pointing_start_s, settled_s,
      error_at(30000) / kDeg, s.duration_s, worst_late / kDeg, peak_wheel,
      static_cast<unsigned long long>(run.dynamics.momentum_limited_ticks));
}

TEST(ClosedLoop, ALockstepRunRepeatsBitForBit) {
  core::SimScenario s = demo_on_truth();
  s.duration_s = 30.0;
  const ClosedLoop a = run_closed_loop(s, 42);
  const ClosedLoop b = run_closed_loop(s, 43);
  ASSERT_TRUE(a.dynamics.ok && b.dynamics.ok);
  EXPECT_EQ(a.dynamics.truth_sha256, b.dynamics.truth_sha256);
}

}  // namespace
}  // namespace qvsim::services
