// The four services in one process on the in-process bus with the demo scenario as shipped
// (controller on the estimate): the thresholds of the system test, estimate error < 1° from
// 100 s on and final pointing error < 2°, hold with margin.
#include <cmath>
#include <future>
#include <numbers>

#include <gtest/gtest.h>

#include "controller/controller_service.hpp"
#include "dynamics/dynamics_service.hpp"
#include "estimator/estimator_service.hpp"
#include "sensors/sensors_service.hpp"
#include "service_test_support.hpp"

namespace qvsim::services {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(FullLoop, DemoConvergesOnTheEstimate) {
  const core::SimScenario s = core::load_sim_scenario(std::string(QVSIM_SCENARIOS_DIR) + "/demo.yaml");
  ASSERT_FALSE(s.controller.use_truth);
  constexpr std::uint32_t kDomain = 51;
  const bus::Bus dynamics_bus = testing::make_bus(kDomain, "dynamics", true);
  const bus::Bus sensors_bus = testing::make_bus(kDomain, "sensors", true);
  const bus::Bus estimator_bus = testing::make_bus(kDomain, "estimator", true);
  const bus::Bus controller_bus = testing::make_bus(kDomain, "controller", true);
  testing::Recorder<messages::TruthState> truth(dynamics_bus);
  testing::Recorder<messages::AttitudeEstimate> estimates(dynamics_bus);
  DynamicsService dynamics(s, dynamics_bus, testing::quiet_logger("dynamics"));
  SensorsService sensors(s, sensors_bus, testing::quiet_logger("sensors"));
  EstimatorService estimator(s, estimator_bus, testing::quiet_logger("estimator"));
  ControllerService controller(s, controller_bus, testing::quiet_logger("controller"));
  auto sensing = std::async(std::launch::async, [&] { return sensors.run(std::stop_token{}); });
  auto estimating = std::async(std::launch::async, [&] { return estimator.run(std::stop_token{}); });
  auto control = std::async(std::launch::async, [&] { return controller.run(std::stop_token{}); });
  const DynamicsSummary d = dynamics.run(std::stop_token{});
  const ControllerSummary c = control.get();
  const EstimatorSummary e = estimating.get();
  const SensorsSummary m = sensing.get();
  ASSERT_TRUE(d.ok) << d.failure;
  ASSERT_TRUE(c.ok) << c.failure;
  EXPECT_TRUE(e.ok);
  EXPECT_TRUE(m.ok);
  EXPECT_EQ(c.safe_entries, 0u);

  // The demo publishes the state every state_publish_every_ticks (the estimator's output ticks
  // among them): ticks 0, n, 2n, ..., 30000.
  const std::vector<messages::TruthState> x = truth.samples();
  const std::uint64_t every = s.dynamics.state_publish_every_ticks;
  ASSERT_EQ(x.size(), 30000u / every + 1);
  double worst_estimate_after_100 = 0.0;
  double worst_estimate_rate_after_100 = 0.0;
  for (const messages::AttitudeEstimate& est : estimates.samples()) {
    ASSERT_EQ(est.header.tick % every, 0u);
    const messages::TruthState& t = x[est.header.tick / every];
    ASSERT_EQ(t.header.tick, est.header.tick);
    if (est.header.sim_time_s >= 100.0) {
      worst_estimate_after_100 = std::max(worst_estimate_after_100, physics::angle_between(est.q_BN, t.q_BN));
      worst_estimate_rate_after_100 = std::max(worst_estimate_rate_after_100, (est.omega_BN_B - t.omega_BN_B).norm());
    }
  }
  const double final_error = physics::angle_between(x.back().q_BN, s.controller.target_q_RN);
  double settled_s = 0.0;
  for (const auto& state : x) {
    if (physics::angle_between(state.q_BN, s.controller.target_q_RN) >= 2.0 * kDeg) {
      settled_s = state.header.sim_time_s + static_cast<double>(every) * s.dynamics.tick_s;
    }
  }
  std::printf(
      "full loop: pointing from %.1f s, within 2 deg from %.1f s, final pointing error %.4f deg; estimate "
      "error after 100 s at most %.4f deg, rate error %.2e rad/s\n",
      c.pointing_start_s, settled_s, final_error / kDeg, worst_estimate_after_100 / kDeg,
      worst_estimate_rate_after_100);
  EXPECT_LT(worst_estimate_after_100, 0.8 * kDeg) << "threshold 1°, with margin";
  EXPECT_LT(final_error, 1.0 * kDeg) << "threshold 2°, with margin";
}

}  // namespace
}  // namespace qvsim::services
