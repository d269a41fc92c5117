// report_figures on the synthetic recording of report_test_support.hpp, against its analytic
// answers: the attitude error of an estimate rotated by a fixed inertial rotation a from a truth
// spinning about ẑ is −R(q)ᵀ a in body axes (computed here with Eigen's AngleAxis, not with the
// report's log map); residuals are the sensor biases; latency percentiles of a permutation of
// 1..n µs are ⌈p·n/100⌉ µs; rates, drifts, pointing error and sequence gaps follow from how the
// file was written.
#include <gtest/gtest.h>

#include <cmath>

#include "report/figures.hpp"
#include "../support/report_recordings.hpp"

namespace qvsim::report {
namespace {

using report_test::Synthetic;
using report_test::TempDir;

const TopicFigures& topic(const Figures& f, const std::string& name) {
  for (const TopicFigures& t : f.topics) {
    if (t.topic == name) {
      return t;
    }
  }
  throw std::runtime_error("no topic " + name);
}

class ReportFigures : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    report_test::write_synthetic(*dir_ / "run.mcap", Synthetic{});
    recording_ = new Recording(load_recording(*dir_ / "run.mcap", mcap::ReadMode::strict));
  }
  static void TearDownTestSuite() {
    delete recording_;
    delete dir_;
  }
  // The target: the final truth attitude turned by 0.05 rad about body x.
  static physics::Quat target(const Synthetic& s) {
    return s.truth_q(s.last_tick) * Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  }
  static TempDir* dir_;
  static Recording* recording_;
  Synthetic spec_;
};
TempDir* ReportFigures::dir_ = nullptr;
Recording* ReportFigures::recording_ = nullptr;

TEST_F(ReportFigures, AttitudeErrorIsTheBodyFrameRightError) {
  const Series s = build_series(*recording_, std::nullopt);
  ASSERT_EQ(s.attitude_error.size(), spec_.estimate_ticks());
  EXPECT_EQ(s.estimates_without_truth, 0u);
  double within_x = 0.0;
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < s.attitude_error.size(); ++i) {
    const AttitudeErrorRow& row = s.attitude_error[i];
    ASSERT_EQ(row.tick, i * spec_.estimate_every);  // tick order, one per tick
    const Eigen::Vector3d expected = spec_.expected_dtheta_B(row.tick);
    // At the duplicated tick this holds only if the later estimate counts.
    EXPECT_LT((row.dtheta_B - expected).norm(), 1e-12) << "tick " << row.tick;
    EXPECT_NEAR(row.angle_rad, spec_.error_N.norm(), 1e-12);
    EXPECT_LT((row.sigma3_B - 3.0 * spec_.sigma_B).norm(), 1e-15);
    within_x += std::abs(expected.x()) <= 3.0 * spec_.sigma_B.x() ? 1.0 : 0.0;
    sum_sq += expected.cwiseAbs2();
  }
  const Figures f = compute_figures(*recording_, s);
  ASSERT_TRUE(f.attitude.has_value());
  const AttitudeFigures& a = *f.attitude;
  const double n = static_cast<double>(spec_.estimate_ticks());
  EXPECT_EQ(a.matched, spec_.estimate_ticks());
  EXPECT_EQ(a.final_tick, spec_.last_tick);
  EXPECT_NEAR(a.final_rad, 0.01, 1e-12);
  EXPECT_NEAR(a.rms_rad, 0.01, 1e-12);
  EXPECT_NEAR(a.rms_second_half_rad, 0.01, 1e-12);
  EXPECT_NEAR(a.max_rad, 0.01, 1e-12);
  EXPECT_LT((a.rms_axis_rad - (sum_sq / n).cwiseSqrt()).norm(), 1e-12);
  // z error is the constant a_z = 0.008, always outside 3σ_z = 0.006; y always inside (0.03);
  // x oscillates with amplitude 0.006 against 3σ_x = 0.003: inside a third of the time.
  EXPECT_NEAR(a.rms_axis_rad.z(), 0.008, 1e-12);
  EXPECT_DOUBLE_EQ(a.within_3sigma.y(), 1.0);
  EXPECT_DOUBLE_EQ(a.within_3sigma.z(), 0.0);
  EXPECT_DOUBLE_EQ(a.within_3sigma.x(), within_x / n);
  EXPECT_NEAR(a.within_3sigma.x(), 1.0 / 3.0, 0.03);
}

TEST_F(ReportFigures, ResidualsAreTheSensorBiases) {
  const Series s = build_series(*recording_, std::nullopt);
  ASSERT_EQ(s.residuals.size(), 2 * spec_.measurement_ticks());
  EXPECT_EQ(s.measurements_without_estimate, 1u);  // the one at orphan_tick
  for (const ResidualRow& row : s.residuals) {
    const report_test::Sensor& sensor = spec_.sensors.at(row.sensor_id - 1);
    EXPECT_LT((row.r_B - sensor.bias_B).norm(), 1e-12) << "sensor " << row.sensor_id << " tick " << row.tick;
    EXPECT_EQ(row.sigma, sensor.sigma);
  }
  const Figures f = compute_figures(*recording_, s);
  ASSERT_EQ(f.residuals.size(), 2u);
  for (const ResidualFigures& r : f.residuals) {
    const report_test::Sensor& sensor = spec_.sensors.at(r.sensor_id - 1);
    EXPECT_EQ(r.count, spec_.measurement_ticks());
    EXPECT_LT((r.rms_B - sensor.bias_B.cwiseAbs()).norm(), 1e-12);
    EXPECT_NEAR(r.rms_norm, sensor.bias_B.norm(), 1e-12);
    EXPECT_NEAR(r.mean_sigma, sensor.sigma, 1e-15);
  }
}

TEST_F(ReportFigures, TimesRatesAndLatencies) {
  const Figures f = compute_figures(*recording_, build_series(*recording_, std::nullopt));
  EXPECT_EQ(f.ticks, spec_.truth_count());
  EXPECT_EQ(f.first_tick, 0u);
  EXPECT_EQ(f.last_tick, spec_.last_tick);
  EXPECT_NEAR(f.duration_sim_s, spec_.t(spec_.last_tick), 1e-12);

  const TopicFigures& state = topic(f, "qvsim/state");
  EXPECT_EQ(state.schema_name, "qvsim::TruthState");
  EXPECT_EQ(state.messages, spec_.truth_count());
  EXPECT_NEAR(state.rate_sim_hz, 1.0 / spec_.tick_s, 1e-9);
  EXPECT_NEAR(state.rate_wall_hz, 1e9 / static_cast<double>(spec_.wall_step_ns), 1e-9);
  // Latencies 1..n µs in some order: nearest-rank percentiles ⌈p·n/100⌉ µs, mean (n + 1)/2 µs.
  const double n = static_cast<double>(spec_.truth_count());
  EXPECT_EQ(state.latency.count, spec_.truth_count());
  EXPECT_NEAR(state.latency.p50_ms, 1e-3 * std::ceil(0.50 * n), 1e-12);
  EXPECT_NEAR(state.latency.p99_ms, 1e-3 * std::ceil(0.99 * n), 1e-12);
  EXPECT_NEAR(state.latency.max_ms, 1e-3 * n, 1e-12);
  EXPECT_NEAR(state.latency.mean_ms, 1e-3 * (n + 1) / 2, 1e-12);
  EXPECT_EQ(state.sequence_gaps, 0u);

  // Estimates: 2 ms each but the last (50 ms), one tick twice; 10 per simulated second.
  const TopicFigures& estimate = topic(f, "qvsim/estimate");
  const double m = static_cast<double>(spec_.estimate_ticks() + 1);
  EXPECT_EQ(estimate.messages, spec_.estimate_ticks() + 1);
  EXPECT_NEAR(estimate.rate_sim_hz, (m - 1) / spec_.t(spec_.last_tick), 1e-9);
  EXPECT_NEAR(estimate.latency.p50_ms, 2.0, 1e-9);
  EXPECT_NEAR(estimate.latency.p99_ms, 2.0, 1e-9);
  EXPECT_NEAR(estimate.latency.max_ms, 50.0, 1e-9);
  EXPECT_NEAR(estimate.latency.mean_ms, ((m - 1) * 2.0 + 50.0) / m, 1e-9);
  EXPECT_EQ(estimate.sequence_gaps, 0u);

  EXPECT_EQ(topic(f, "qvsim/command").sequence_gaps, 1u);
  EXPECT_EQ(topic(f, "qvsim/event").sequence_gaps, 0u);
  EXPECT_EQ(topic(f, "qvsim/event").invalid, 1u);
  EXPECT_EQ(topic(f, "qvsim/measurement/gyro").decode_failures, 1u);
  EXPECT_TRUE(std::isnan(topic(f, "other/telemetry").rate_sim_hz));
}

TEST_F(ReportFigures, DriftsAndPointing) {
  const Series s = build_series(*recording_, target(spec_));
  ASSERT_EQ(s.truth.size(), spec_.truth_count());
  const Figures f = compute_figures(*recording_, s);
  const double k = static_cast<double>(spec_.last_tick);
  ASSERT_TRUE(f.final_energy_drift && f.max_abs_energy_drift && f.max_momentum_drift);
  EXPECT_NEAR(*f.final_energy_drift, spec_.energy_slope * k, 1e-12);
  EXPECT_NEAR(*f.max_abs_energy_drift, spec_.energy_slope * k, 1e-12);
  EXPECT_NEAR(*f.max_momentum_drift, spec_.momentum_slope * k / (spec_.inertia_B.z() * spec_.spin_rad_s), 1e-12);
  ASSERT_TRUE(f.final_pointing_rad.has_value());
  EXPECT_NEAR(*f.final_pointing_rad, 0.05, 1e-12);
  // Halfway the truth has turned by spin·t/2 less about ẑ, on top of the 0.05 rad about x.
  const TruthRow& mid = s.truth[spec_.last_tick / 2];
  const Eigen::Quaterniond mid_target = target(spec_);
  EXPECT_NEAR(mid.pointing_error_rad, mid_target.angularDistance(spec_.truth_q(spec_.last_tick / 2)), 1e-12);

  const Figures without = compute_figures(*recording_, build_series(*recording_, std::nullopt));
  EXPECT_FALSE(without.final_pointing_rad.has_value());
}

TEST(ReportLatency, NearestRankPercentiles) {
  const LatencyStats l = latency_stats({5.0, 1.0, 4.0, 2.0, 3.0});
  EXPECT_EQ(l.count, 5u);
  EXPECT_EQ(l.p50_ms, 3.0);  // rank ⌈2.5⌉ = 3
  EXPECT_EQ(l.p99_ms, 5.0);  // rank ⌈4.95⌉ = 5
  EXPECT_EQ(l.max_ms, 5.0);
  EXPECT_EQ(l.mean_ms, 3.0);
  const LatencyStats one = latency_stats({-0.5});  // a clock step can make a latency negative
  EXPECT_EQ(one.p50_ms, -0.5);
  EXPECT_EQ(one.p99_ms, -0.5);
  EXPECT_TRUE(std::isnan(latency_stats({}).p50_ms));
}

}  // namespace
}  // namespace qvsim::report
