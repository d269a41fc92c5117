// The launcher's run monitor (launch/run_monitor.hpp) on an in-process bus, fed by hand: truth
// and estimates paired by tick whatever their order, an estimate whose truth never came, the
// accuracy figures and convergence time against values known by construction, the pointing
// error, a resumed dynamics' replayed ticks, the events it keeps, and the estimate's σ.
#include "launch/run_monitor.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "../support/test_bus.hpp"
#include "common/run_events.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::launch {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTick = 0.01;
constexpr std::uint64_t kEstimateEvery = 10;  // output period 0.1 s

core::SimScenario scenario() {
  core::SimScenario s;
  s.duration_s = 100.0;
  s.dynamics.tick_s = kTick;
  s.estimator.output_period_s = 0.1;
  s.controller.target_q_RN = physics::Quat::Identity();
  return s;
}

/// The truth of tick k: a slow rotation about z, so that no two ticks share an attitude.
physics::Quat truth_q(std::uint64_t k) {
  return physics::exp_map(Eigen::Vector3d(0.0, 0.0, 0.3 * static_cast<double>(k) * kTick));
}

messages::TruthState truth(std::uint64_t k, const physics::Quat& q) {
  messages::TruthState s;
  s.header.tick = k;
  s.header.sim_time_s = static_cast<double>(k) * kTick;
  s.q_BN = q;
  return s;
}

/// An estimate of tick k off the truth by `error_deg` about the body x axis.
messages::AttitudeEstimate estimate(std::uint64_t k, double error_deg) {
  messages::AttitudeEstimate e;
  e.header.tick = k;
  e.header.sim_time_s = static_cast<double>(k) * kTick;
  e.q_BN = physics::hamilton(truth_q(k), physics::exp_map(Eigen::Vector3d(error_deg * kDeg, 0.0, 0.0)));
  return e;
}

messages::Event event(messages::EventKind kind, messages::Severity severity, services::EventCode code,
                      const std::string& text) {
  return services::make_event(kind, severity, code, text, 0, 0.0);
}

class RunMonitorTest : public ::testing::Test {
 protected:
  RunMonitorTest()
      : bus_(qvsim::testing::make_test_bus(201, "test", false)),
        monitor_(scenario(), bus_, bus_),
        truth_out_(bus_.writer<messages::TruthState>("dynamics")),
        estimate_out_(bus_.writer<messages::AttitudeEstimate>("estimator")) {}

  void send_truth(std::uint64_t k) { ASSERT_TRUE(truth_out_.write(truth(k, truth_q(k)))); }
  void send_truth(std::uint64_t k, const physics::Quat& q) { ASSERT_TRUE(truth_out_.write(truth(k, q))); }
  void send_estimate(std::uint64_t k, double error_deg) { ASSERT_TRUE(estimate_out_.write(estimate(k, error_deg))); }

  bus::Bus bus_;
  RunMonitor monitor_;
  bus::Writer<messages::TruthState> truth_out_;
  bus::Writer<messages::AttitudeEstimate> estimate_out_;
};

TEST_F(RunMonitorTest, PairsTruthAndEstimateByTickInEitherOrder) {
  // Estimate ticks 0, 10, ..., 90; errors 9.5, 8.5, ..., 1.5, 0.5 deg. Even ones arrive before
  // their truth.
  std::vector<double> errors;
  for (std::uint64_t i = 0; i < 10; ++i) {
    errors.push_back(9.5 - static_cast<double>(i));
  }
  for (std::uint64_t k = 0; k <= 90; ++k) {
    const bool estimate_tick = k % kEstimateEvery == 0;
    const std::size_t i = k / kEstimateEvery;
    if (estimate_tick && i % 2 == 0) {
      send_estimate(k, errors[i]);
    }
    send_truth(k);
    if (estimate_tick && i % 2 == 1) {
      send_estimate(k, errors[i]);
    }
  }
  const std::vector<std::pair<double, double>> matched = monitor_.attitude_errors();
  ASSERT_EQ(matched.size(), errors.size());
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    EXPECT_NEAR(matched[i].first, static_cast<double>(i * kEstimateEvery) * kTick, 1e-12);
    EXPECT_NEAR(matched[i].second, errors[i], 1e-9) << "estimate " << i;
    sum_sq += errors[i] * errors[i];
  }
  const MonitorFigures f = monitor_.figures(1.0);
  EXPECT_EQ(f.truth_samples, 91u);
  EXPECT_EQ(f.estimates_matched, 10u);
  ASSERT_TRUE(f.attitude_error_deg_final && f.attitude_error_deg_rms && f.attitude_error_deg_max);
  EXPECT_NEAR(*f.attitude_error_deg_final, 0.5, 1e-9);
  EXPECT_NEAR(*f.attitude_error_deg_max, 9.5, 1e-9);
  EXPECT_NEAR(*f.attitude_error_deg_rms, std::sqrt(sum_sq / 10.0), 1e-9);
  // Below 1 deg from the last estimate (0.9 s) on only.
  ASSERT_TRUE(f.attitude_converged_s);
  EXPECT_NEAR(*f.attitude_converged_s, 0.9, 1e-12);
  const MonitorProgress p = monitor_.progress();
  ASSERT_TRUE(p.last_tick);
  EXPECT_EQ(*p.last_tick, 90u);
  EXPECT_NEAR(p.sim_time_s, 0.9, 1e-12);
  ASSERT_TRUE(p.attitude_error_deg);
  EXPECT_NEAR(*p.attitude_error_deg, 0.5, 1e-9);
}

TEST_F(RunMonitorTest, ConvergenceIsTheStartOfTheLastStretchBelowTheThreshold) {
  const std::vector<double> errors{5.0, 0.5, 0.4, 2.0, 0.3, 0.2, 0.1};  // dips below, leaves, comes back
  for (std::size_t i = 0; i < errors.size(); ++i) {
    send_truth(i * kEstimateEvery);
    send_estimate(i * kEstimateEvery, errors[i]);
  }
  const MonitorFigures f = monitor_.figures(1.0);
  ASSERT_TRUE(f.attitude_converged_s);
  EXPECT_NEAR(*f.attitude_converged_s, 4 * kEstimateEvery * kTick, 1e-12);
  // A threshold nothing stays under: not converged.
  EXPECT_FALSE(monitor_.figures(0.05).attitude_converged_s.has_value());
}

TEST_F(RunMonitorTest, AnEstimateWhoseTruthWasLostIsNotMatchedAndDoesNotBlockTheNext) {
  send_estimate(0, 3.0);
  send_truth(0);
  // Tick 10's truth is lost (the monitor reads state best-effort); tick 20's comes first.
  send_estimate(10, 2.0);
  send_truth(20);
  send_estimate(20, 1.0);
  // A truth whose estimate never comes is dropped once a later estimate arrives.
  send_truth(30);
  send_estimate(40, 0.25);
  send_truth(40);
  const std::vector<std::pair<double, double>> matched = monitor_.attitude_errors();
  ASSERT_EQ(matched.size(), 3u);
  EXPECT_NEAR(matched[0].second, 3.0, 1e-9);
  EXPECT_NEAR(matched[1].second, 1.0, 1e-9);
  EXPECT_NEAR(matched[2].second, 0.25, 1e-9);
  EXPECT_EQ(monitor_.figures(1.0).truth_samples, 4u);
}

TEST_F(RunMonitorTest, PointingErrorIsMeasuredAgainstTheControllersTargetAtEveryTruthTick) {
  // The target is the identity: the truth's angle about z is the pointing error.
  const std::vector<double> angles_deg{10.0, 4.0, 2.0};
  double sum_sq = 0.0;
  for (std::size_t k = 0; k < angles_deg.size(); ++k) {
    send_truth(k, physics::exp_map(Eigen::Vector3d(0.0, 0.0, angles_deg[k] * kDeg)));
    sum_sq += angles_deg[k] * angles_deg[k];
  }
  const MonitorFigures f = monitor_.figures(1.0);
  ASSERT_TRUE(f.pointing_error_deg_final && f.pointing_error_deg_rms);
  EXPECT_NEAR(*f.pointing_error_deg_final, 2.0, 1e-9);
  EXPECT_NEAR(*f.pointing_error_deg_rms, std::sqrt(sum_sq / 3.0), 1e-9);
  EXPECT_EQ(f.estimates_matched, 0u);
  EXPECT_FALSE(f.attitude_error_deg_final.has_value());
}

TEST_F(RunMonitorTest, AResumedDynamicsReplayIsCountedAndComparedWithTheFirstPass) {
  for (std::uint64_t k = 0; k <= 20; ++k) {
    send_truth(k);
  }
  // Resumed from a checkpoint at tick 15: ticks 15..20 again, tick 17 off by 0.5 deg.
  for (std::uint64_t k = 15; k <= 20; ++k) {
    const double off = k == 17 ? 0.5 * kDeg : 0.0;
    send_truth(k, physics::hamilton(truth_q(k), physics::exp_map(Eigen::Vector3d(off, 0.0, 0.0))));
  }
  send_truth(25);  // then a jump ahead: ticks 21..24 never came
  const TruthContinuity c = monitor_.continuity();
  EXPECT_EQ(c.replayed_ticks, 6u);
  EXPECT_NEAR(c.replay_max_angle_rad, 0.5 * kDeg, 1e-12);
  EXPECT_EQ(c.max_forward_gap_ticks, 5u);
  // Replayed ticks are not new truth samples.
  EXPECT_EQ(monitor_.figures(1.0).truth_samples, 22u);
  EXPECT_EQ(*monitor_.progress().last_tick, 25u);
}

TEST_F(RunMonitorTest, KeepsTheServicesFaultAndErrorEventsAndSeesTheRunComplete) {
  auto estimator_events = bus_.writer<messages::Event>("estimator");
  auto launcher_events = bus_.writer<messages::Event>("launcher");
  auto dynamics_events = bus_.writer<messages::Event>("dynamics");
  using messages::EventKind;
  using messages::Severity;
  using services::EventCode;
  ASSERT_TRUE(estimator_events.write(event(EventKind::info, Severity::info, EventCode::none, "chatter")));
  ASSERT_TRUE(estimator_events.write(event(EventKind::error, Severity::error, EventCode::none, "filter diverged")));
  ASSERT_TRUE(launcher_events.write(event(EventKind::fault, Severity::warning, EventCode::injected, "kill")));
  ASSERT_TRUE(dynamics_events.write(event(EventKind::fault, Severity::warning, EventCode::stale_input, "stale")));
  EXPECT_FALSE(monitor_.progress().run_complete);
  ASSERT_TRUE(dynamics_events.write(services::make_event(EventKind::info, Severity::info, EventCode::run_complete,
                                                         "run complete", 90, 0.9)));
  const MonitorProgress p = monitor_.progress();
  EXPECT_TRUE(p.run_complete);
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_EQ(p.errors[0], "estimator: filter diverged");
  // Not info, not the launcher's own.
  const std::vector<MonitorEvent> kept = monitor_.service_events();
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].source, "estimator");
  EXPECT_EQ(kept[0].kind, EventKind::error);
  EXPECT_EQ(kept[0].text, "filter diverged");
  EXPECT_EQ(kept[1].source, "dynamics");
  EXPECT_EQ(kept[1].kind, EventKind::fault);
}

TEST_F(RunMonitorTest, TheEstimateSigmaIsTheRootOfTheAttitudeCovarianceTrace) {
  messages::AttitudeEstimate e = estimate(10, 0.0);
  e.covariance = Eigen::MatrixXd::Identity(6, 6);
  e.covariance.diagonal().head<3>() = Eigen::Vector3d(1e-4, 2e-4, 3e-4);
  ASSERT_TRUE(estimate_out_.write(e));
  const std::vector<std::pair<double, double>> sigmas = monitor_.attitude_sigmas();
  ASSERT_EQ(sigmas.size(), 1u);
  EXPECT_NEAR(sigmas[0].first, 0.1, 1e-12);
  EXPECT_NEAR(sigmas[0].second, std::sqrt(6e-4) / kDeg, 1e-9);
  EXPECT_EQ(monitor_.estimate_arrivals().size(), 1u);
  EXPECT_TRUE(monitor_.truth_arrivals().empty());
}

}  // namespace
}  // namespace qvsim::launch
