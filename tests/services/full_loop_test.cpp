// The four services in one process on the in-process bus with a scenario as shipped (controller
// on the estimate), the demo and the 3U CubeSat: the thresholds of the system test, estimate error
// < 1° from 100 s on and final pointing error < 2°, hold with margin. Then issue 15's known inputs:
// the same two bodies without a gyro at the open-loop study's process noise q_w = 1e-10 rad²/s³,
// the estimator propagating with the commands it hears (estimator.known_inputs), converge as well
// (in process and on Fast DDS). Their NEES over a seeded set of closed-loop runs: with a truth
// disturbance of the PSD q_w models (dynamics.disturbance_torque) it stays inside the χ² band
// through the slews; without one (the shipped truth has no process noise) the filter is
// conservative; the torque-free filter's is far outside either way.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "controller/controller_service.hpp"
#include "dynamics/dynamics_service.hpp"
#include "estimator/estimator_service.hpp"
#include "physics/quaternion.hpp"
#include "sensors/sensors_service.hpp"
#include "service_test_support.hpp"

namespace qvsim::services {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// The 6-state NEES of a posterior estimate (not a prediction) against the truth of its tick:
/// x = [δθ; δω], q_true = q̂ ⊗ exp(δθ) (mekf_spec §1), NEES = xᵀ P⁻¹ x.
/// Also the attitude's and the rate's own 3-state NEES (δθ against P_θθ, δω against P_ωω): which
/// half of the state a departure from the band comes from.
struct NeesPoint final {
  std::uint64_t tick = 0;
  double nees = 0.0;
  double attitude = 0.0;
  double rate = 0.0;
};

struct FullLoopRun final {
  DynamicsSummary dynamics;
  ControllerSummary controller;
  EstimatorSummary estimator;
  SensorsSummary sensors;
  double worst_estimate_after_100 = 0.0;  // rad
  double final_error = 0.0;               // rad, to the target
  double settled_s = 0.0;                 // within 2° of the target from here on
  std::vector<NeesPoint> nees;            // every posterior, in tick order
};

core::SimScenario shipped(const std::string& name) {
  return core::load_sim_scenario(std::string(QVSIM_SCENARIOS_DIR) + "/" + name);
}

// The scenario's four services on one bus backend; the estimate is compared with the truth of the
// same tick (the state is published on every estimator output tick).
FullLoopRun run_full_loop(const core::SimScenario& s, const std::string& name, std::uint32_t domain,
                          bus::BackendKind backend = bus::BackendKind::inproc) {
  EXPECT_FALSE(s.controller.use_truth);
  const bus::Bus dynamics_bus = testing::make_bus(domain, "dynamics", true, backend);
  const bus::Bus sensors_bus = testing::make_bus(domain, "sensors", true, backend);
  const bus::Bus estimator_bus = testing::make_bus(domain, "estimator", true, backend);
  const bus::Bus controller_bus = testing::make_bus(domain, "controller", true, backend);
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
    if (!est.is_prediction) {
      Eigen::Matrix<double, 6, 1> dx;
      dx.head<3>() = physics::log_map(est.q_BN.conjugate() * t.q_BN);
      dx.tail<3>() = t.omega_BN_B - est.omega_BN_B;
      const Eigen::Vector3d dtheta = dx.head<3>(), domega = dx.tail<3>();
      run.nees.push_back({est.header.tick, dx.dot(est.covariance.ldlt().solve(dx)),
                          dtheta.dot(est.covariance.topLeftCorner<3, 3>().ldlt().solve(dtheta)),
                          domega.dot(est.covariance.bottomRightCorner<3, 3>().ldlt().solve(domega))});
    }
  }
  run.final_error = physics::angle_between(x.back().q_BN, s.controller.target_q_RN);
  for (const auto& state : x) {
    if (physics::angle_between(state.q_BN, s.controller.target_q_RN) >= 2.0 * kDeg) {
      run.settled_s = state.header.sim_time_s + static_cast<double>(every) * s.dynamics.tick_s;
    }
  }
  std::printf(
      "full loop, %s: pointing from %.1f s, within 2 deg from %.1f s, final pointing error %.4f deg; estimate "
      "error after 100 s at most %.4f deg, rate error %.2e rad/s; truth_sha256 %s\n",
      name.c_str(), run.controller.pointing_start_s, run.settled_s, run.final_error / kDeg,
      run.worst_estimate_after_100 / kDeg, worst_estimate_rate_after_100, run.dynamics.truth_sha256.c_str());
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
  const FullLoopRun run = run_full_loop(shipped("demo.yaml"), "demo.yaml", 51);
  expect_ok(run);
  EXPECT_LT(run.worst_estimate_after_100, 0.8 * kDeg) << "threshold 1°, with margin";
  EXPECT_LT(run.final_error, 1.0 * kDeg) << "threshold 2°, with margin";
}

TEST(FullLoop, CubeSat3uConvergesOnTheEstimate) {
  // Inertia 0.01–0.04 kg m², 1 mN m / 5 mN m s wheels, sun sensor, magnetometer and gyro (the
  // gyro-driven MEKF): the demo's thresholds, and the wheels never at a limit.
  const FullLoopRun run = run_full_loop(shipped("cubesat_3u.yaml"), "cubesat_3u.yaml", 52);
  expect_ok(run);
  EXPECT_EQ(run.estimator.filter, "gyro");
  EXPECT_LT(run.controller.pointing_start_s, 60.0);
  EXPECT_EQ(run.dynamics.momentum_limited_ticks, 0u);
  EXPECT_EQ(run.dynamics.torque_limited_ticks, 0u);
  EXPECT_LT(run.worst_estimate_after_100, 0.8 * kDeg) << "threshold 1°, with margin";
  EXPECT_LT(run.final_error, 1.0 * kDeg) << "threshold 2°, with margin";
}

// Issue 15: the shipped scenario without a gyro, the dynamics-driven filter at process noise q_w,
// with or without the commands as known inputs; seed as given (it draws every sensor's noise).
// disturbance_psd > 0: the truth gets dynamics.disturbance_torque of that angular-acceleration PSD.
core::SimScenario without_gyro(const std::string& name, bool known_inputs, double q_w, std::uint64_t seed,
                               double disturbance_psd = 0.0) {
  core::SimScenario s = shipped(name);
  s.sensors.gyro.reset();
  s.estimator.filter = estimation::FilterId::vi_s;
  s.estimator.known_inputs = known_inputs;
  s.estimator.process_noise_q_w = q_w;
  s.dynamics.disturbance_psd_rad2_s3 = disturbance_psd;
  s.seed = seed;
  return s;
}

constexpr double kOpenLoopQw = 1e-10;  // rad²/s³: mekf_spec §6.4's reference value

void expect_converges(const FullLoopRun& run) {
  expect_ok(run);
  EXPECT_EQ(run.estimator.filter, "vi-s");
  EXPECT_LT(run.worst_estimate_after_100, 0.8 * kDeg) << "threshold 1°, with margin";
  EXPECT_LT(run.final_error, 1.0 * kDeg) << "threshold 2°, with margin";
}

TEST(FullLoop, DemoConvergesWithoutAGyroOnItsKnownInputs) {
  const FullLoopRun run = run_full_loop(without_gyro("demo.yaml", true, kOpenLoopQw, 42), "demo, known inputs", 53);
  expect_converges(run);
  EXPECT_GT(run.estimator.counters.updates, 250u);
  // Lockstep with known inputs is deterministic too: the same run twice, the same truth bits.
  const FullLoopRun again = run_full_loop(without_gyro("demo.yaml", true, kOpenLoopQw, 42), "demo, again", 54);
  EXPECT_EQ(again.dynamics.truth_sha256, run.dynamics.truth_sha256);
  std::printf("demo without a gyro, known inputs, q_w = 1e-10: truth_sha256 %s\n", run.dynamics.truth_sha256.c_str());
}

TEST(FullLoop, CubeSat3uConvergesWithoutAGyroOnItsKnownInputs) {
  const FullLoopRun run =
      run_full_loop(without_gyro("cubesat_3u.yaml", true, kOpenLoopQw, 7), "cubesat_3u, known inputs", 55);
  expect_converges(run);
  EXPECT_EQ(run.dynamics.momentum_limited_ticks, 0u);
}

TEST(FullLoop, DemoConvergesWithoutAGyroOnItsKnownInputsOnFastDds) {
  // Network rule: in a network namespace with loopback only (the services label runs there).
  const FullLoopRun run = run_full_loop(without_gyro("demo.yaml", true, kOpenLoopQw, 42), "demo, known inputs, Fast DDS",
                                        56, bus::BackendKind::fastdds);
  expect_converges(run);
  // The vendors move the same samples: in lockstep the truth is the in-process run's, bit for bit.
  const FullLoopRun inproc = run_full_loop(without_gyro("demo.yaml", true, kOpenLoopQw, 42), "demo, in process", 57);
  EXPECT_EQ(run.dynamics.truth_sha256, inproc.dynamics.truth_sha256);
}

// χ²(k) quantile by Wilson–Hilferty (accurate to < 0.5 % of the value for k ≥ 60).
double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

struct NeesBand final {
  std::size_t inside = 0;
  std::size_t above = 0;  // over the band's upper end: the filter overconfident
  std::size_t below = 0;  // under its lower end: the filter conservative
  std::size_t times = 0;
  double mean_per_dof = 0.0;      // the NEES sum / (6 · runs), averaged over the times: ≈ 1 if consistent
  double attitude_per_dof = 0.0;  // the same for the attitude's own NEES (/ (3 · runs))
  double rate_per_dof = 0.0;      // and the rate's
  double max_sum = 0.0;
  std::string text() const {
    char out[240];
    std::snprintf(out, sizeof out,
                  "%zu/%zu inside, %zu above, %zu below, mean NEES/dof %.3f (attitude %.3f, rate %.3f), max sum %.4g",
                  inside, times, above, below, mean_per_dof, attitude_per_dof, rate_per_dof, max_sum);
    return out;
  }
};

// The NEES summed over the runs at each posterior tick with t in [from_s, to_s] (the same ticks in
// every run: the sensors' schedule), against the two-sided χ²(6·runs) band of ±z standard normal
// quantiles.
NeesBand nees_band(const std::vector<FullLoopRun>& runs, double from_s, double to_s, double tick_s, double z) {
  struct Sum final {
    double nees = 0.0, attitude = 0.0, rate = 0.0;
    std::size_t runs = 0;  // with a posterior at the tick
  };
  std::map<std::uint64_t, Sum> sum;
  for (const FullLoopRun& r : runs) {
    for (const NeesPoint& p : r.nees) {
      Sum& v = sum[p.tick];
      v.nees += p.nees;
      v.attitude += p.attitude;
      v.rate += p.rate;
      ++v.runs;
    }
  }
  const double dof = 6.0 * static_cast<double>(runs.size());
  const double lo = chi2_quantile(dof, -z), hi = chi2_quantile(dof, z);
  NeesBand b;
  for (const auto& [tick, v] : sum) {
    const double t = static_cast<double>(tick) * tick_s;
    if (t < from_s || t > to_s || v.runs != runs.size()) {
      continue;
    }
    ++b.times;
    b.inside += v.nees >= lo && v.nees <= hi ? 1 : 0;
    b.above += v.nees > hi ? 1 : 0;
    b.below += v.nees < lo ? 1 : 0;
    b.mean_per_dof += v.nees / dof;
    b.attitude_per_dof += v.attitude / (dof / 2.0);
    b.rate_per_dof += v.rate / (dof / 2.0);
    b.max_sum = std::max(b.max_sum, v.nees);
  }
  const auto n = static_cast<double>(std::max<std::size_t>(b.times, 1));
  b.mean_per_dof /= n;
  b.attitude_per_dof /= n;
  b.rate_per_dof /= n;
  return b;
}

struct NeesFigures final {
  NeesBand run99, slew99, slew999;  // the whole run after TRIAD; the slews; 99 % and 99.9 % bands
  double slew_from_s = 1e9, slew_to_s = 0.0;
};

// `seeds` seeded closed-loop runs of the shipped scenario without a gyro at process noise q_w, the
// truth with dynamics.disturbance_torque of PSD disturbance_psd (0: none). The slews: from the
// earliest detumble → pointing switch to the latest time the attitude came within 2° of the
// target for good (the wheels work hardest there; the detumble before it is in the whole run).
NeesFigures closed_loop_nees(const std::string& name, bool known_inputs, double q_w, double disturbance_psd, int seeds,
                             std::uint32_t domain) {
  std::vector<FullLoopRun> runs;
  NeesFigures f;
  for (int i = 0; i < seeds; ++i) {
    runs.push_back(
        run_full_loop(without_gyro(name, known_inputs, q_w, 100 + static_cast<std::uint64_t>(i), disturbance_psd),
                      name, domain + static_cast<std::uint32_t>(i)));
    f.slew_from_s = std::min(f.slew_from_s, runs.back().controller.pointing_start_s);
    f.slew_to_s = std::max(f.slew_to_s, runs.back().settled_s);
  }
  const double tick_s = shipped(name).dynamics.tick_s;
  const double z99 = 2.5758, z999 = 3.2905;  // two-sided 99 % and 99.9 %
  f.run99 = nees_band(runs, 0.5, 1e9, tick_s, z99);  // after the TRIAD start at t = 0
  f.slew99 = nees_band(runs, f.slew_from_s, f.slew_to_s, tick_s, z99);
  f.slew999 = nees_band(runs, f.slew_from_s, f.slew_to_s, tick_s, z999);
  std::printf(
      "NEES %s, %s, q_w = %.0e, disturbance PSD %.0e, %d seeds: whole run (99 %%) %s; slews %.0f-%.0f s: 99 %% %s; "
      "99.9 %% %s\n",
      name.c_str(), known_inputs ? "known inputs" : "torque-free", q_w, disturbance_psd, seeds, f.run99.text().c_str(),
      f.slew_from_s, f.slew_to_s, f.slew99.text().c_str(), f.slew999.text().c_str());
  return f;
}

TEST(FullLoop, WithoutADisturbanceTheKnownInputFilterIsConservativeAndTheTorqueFreeOneDiverges) {
  // 10 seeds (the sensors' noise, and so the loop's trajectory), demo and CubeSat bodies, no gyro,
  // q_w = 1e-10: the sum of the 10 runs' NEES at a posterior tick is χ²(60) for a consistent
  // filter. The shipped truth has no process noise, so a filter told q_w > 0 is conservative:
  // never above the band, a whole-run mean NEES/dof well below 1 (0.57 and 0.62 measured), and
  // the rate (the states Q drives) more so than the attitude. That it is the missing noise and
  // nothing else (R, P₀, Q_d's discretisation, the known-input Jacobian) is the next test's
  // point: with the disturbance q_w models in the truth, the same filter is consistent. The
  // torque-free filter at the same q_w is outside nearly all the time (held to it so that the
  // comparison keeps its meaning; the disturbance changes nothing there, mekf_spec §6.2).
  for (const char* name : {"demo.yaml", "cubesat_3u.yaml"}) {
    SCOPED_TRACE(name);
    const NeesFigures known = closed_loop_nees(name, true, kOpenLoopQw, 0.0, 10, 60);
    EXPECT_EQ(known.run99.above, 0u) << known.run99.text();
    EXPECT_LT(known.run99.mean_per_dof, 0.8) << known.run99.text();
    EXPECT_LT(known.run99.rate_per_dof, known.run99.attitude_per_dof) << known.run99.text();
    EXPECT_GE(known.slew999.inside, known.slew999.times / 2) << known.slew999.text();
    EXPECT_GT(known.slew99.mean_per_dof, 0.4) << known.slew99.text();
    EXPECT_LT(known.slew99.mean_per_dof, 1.2) << known.slew99.text();
    const NeesFigures free = closed_loop_nees(name, false, kOpenLoopQw, 0.0, 10, 70);
    EXPECT_GE(free.slew99.above, free.slew99.times * 95 / 100) << free.slew99.text();
    EXPECT_GT(free.slew99.max_sum, 1e4 * chi2_quantile(60.0, 2.5758)) << free.slew99.text();
    RecordProperty(std::string(name) + "_known_inputs", known.run99.text() + "; slews " + known.slew99.text());
    RecordProperty(std::string(name) + "_torque_free", free.run99.text() + "; slews " + free.slew99.text());
  }
}

TEST(FullLoop, WithTheDisturbanceItsProcessNoiseModelsTheClosedLoopNeesStaysInsideItsBandThroughTheSlews) {
  // Issue 15's figure: the truth with dynamics.disturbance_torque of angular-acceleration PSD
  // q_w = 1e-10 rad²/s³ (white, held per 10 ms tick: disturbance_torque.hpp derives that this is
  // the noise mekf_spec §6.4's Q_d stands for), the known-input filter at q_w = 1e-10, the same
  // 10 seeds. Criterion, per body:
  //   slews: ≥ 95 % of the times inside the two-sided 99 % band of χ²(60), none outside the
  //          99.9 % band;
  //   whole run: mean NEES/dof in [0.8, 1.2].
  // Why these: a consistent filter is outside the 99 % band at 1 % of the times on average, but
  // the sums at successive 1 Hz times are correlated (the filter's memory at this q_w and R is
  // ~10 s), so excursions come as a cluster of several times, not as scattered single times:
  // 5 % (3-4 of the 68-83 slew times) allows one cluster, and a cluster that also leaves the
  // 99.9 % band is ten times rarer. Measured over 12 sets of 10 seeds (100-109, ..., 1200-1209)
  // × 2 bodies: 23 of the 24 batches pass both; the other (seeds 600-609, CubeSat) has a 13 s
  // stretch just below the band (70/83 inside, one time below 99.9 %) — the chance this test
  // takes, with the shipped seeds as measured (demo 68/68, CubeSat 80/83). The whole-run mean
  // over 300 times is the sharp test of Q's size: 0.90-1.10 in those 24 batches (standard
  // deviation 0.054), 0.57 and 0.62 without the disturbance (the test above).
  for (const char* name : {"demo.yaml", "cubesat_3u.yaml"}) {
    SCOPED_TRACE(name);
    const NeesFigures f = closed_loop_nees(name, true, kOpenLoopQw, kOpenLoopQw, 10, 80);
    EXPECT_GE(f.slew99.inside * 100, f.slew99.times * 95) << f.slew99.text();
    EXPECT_EQ(f.slew999.inside, f.slew999.times) << f.slew999.text();
    EXPECT_GT(f.run99.mean_per_dof, 0.8) << f.run99.text();
    EXPECT_LT(f.run99.mean_per_dof, 1.2) << f.run99.text();
    RecordProperty(std::string(name) + "_known_inputs_disturbed", f.run99.text() + "; slews " + f.slew99.text());
  }
}

}  // namespace
}  // namespace qvsim::services
