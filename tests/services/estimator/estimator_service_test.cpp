// The estimator service in-process on the in-process bus: the test plays the sensors (a scripted
// measurement stream) and the controller (it reads the estimates).
//
// References: the truth is integrated independently of the filter (physics::Rk4Integrator, 0.01 s
// steps, 10 per 0.1 s tick; with an external torque the filter does not know); measurements come
// from the estimation core's sensor models on that truth (the integrating gyro sees
// log(q(t−Δt)† q(t))/Δt). Late-input handling is checked against in-order processing of the same
// samples (bit-identical, mekf_spec §8), rejection against a clean run.
#include "estimator/estimator_service.hpp"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <numbers>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/run_events.hpp"
#include "common/service_main.hpp"
#include "estimation/random_stream.hpp"
#include "estimation/rate_gyro.hpp"
#include "estimation/vector_sensor.hpp"
#include "physics/quaternion.hpp"
#include "physics/rk4_integrator.hpp"
#include "service_test_support.hpp"

namespace qvsim::services {
namespace {

using namespace std::chrono_literals;
constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kTick = 0.1;

struct Case {
  bool gyro = false;
  bool torque = false;  ///< an external torque the estimator cannot know
  double duration_s = 200.0;
  bool lockstep = true;
  double sigma = 0.03;  ///< vector sensors, per component (TRIAD alone: ≈ 100·σ deg)
};

core::SimScenario scenario(const Case& c) {
  core::SimScenario s;
  s.seed = 4;
  s.duration_s = c.duration_s;
  s.spacecraft.inertia_B = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
  s.dynamics.tick_s = kTick;
  s.dynamics.lockstep = c.lockstep;
  s.dynamics.lockstep_timeout_s = 10.0;
  core::VectorSensorConfig sun;
  sun.name = "sun";
  sun.sensor_id = 1;
  sun.r_N = Eigen::Vector3d::UnitX();
  sun.sigma = c.sigma;
  sun.period_s = 1.0;
  core::VectorSensorConfig mag = sun;
  mag.name = "mag";
  mag.sensor_id = 2;
  mag.r_N = Eigen::Vector3d(0.5, 0.5, std::sqrt(0.5));
  s.sensors.vectors = {sun, mag};
  if (c.gyro) {
    core::GyroConfig g;
    g.period_s = 0.1;
    g.sigma_v_rad_s = 1e-3;
    g.sigma_u_rad_s2 = 1e-5;
    g.initial_bias_B = Eigen::Vector3d(2e-3, -1e-3, 3e-3);
    s.sensors.gyro = g;
  }
  s.estimator.filter = estimation::FilterId::vi_s;
  s.estimator.process_noise_q_w = 1e-10;
  s.estimator.sigma_omega0_rad_s = 0.2;  // cold start: ω̂₀ = 0, truth |ω₀| = 0.15 rad/s
  s.estimator.output_period_s = 0.1;
  s.estimator.max_lag_s = 2.0;
  return s;
}

std::uint64_t last_tick(const core::SimScenario& s) {
  return static_cast<std::uint64_t>(std::llround(s.duration_s / s.dynamics.tick_s));
}

/// Truth at every tick 0..last; `commanded`: an external torque on top (what commands ask for).
std::vector<physics::AttitudeState> truth(const core::SimScenario& s, bool torque,
                                          const physics::Signal3& commanded = {}) {
  physics::SpacecraftModel body;
  body.inertia_B = s.spacecraft.inertia_B;
  body.torque_ext_B = commanded;
  if (torque) {  // of the order of a controller's: 0.02–0.05 rad/s² on this body
    body.torque_ext_B.amplitude = Eigen::Vector3d(0.05, 0.08, 0.06);
    body.torque_ext_B.angular_frequency = Eigen::Vector3d(0.05, 0.08, 0.03);
    body.torque_ext_B.phase = Eigen::Vector3d(0.0, 1.0, 2.0);
  }
  physics::Rk4Integrator rk4(body);
  physics::AttitudeState x;
  x.q_BN = physics::quat_from_xyzw(0.2, -0.1, 0.4, 0.9).normalized();
  x.omega_BN_B = Eigen::Vector3d(4.0, -5.0, 6.0) / kDeg;
  rk4.reset(x);
  std::vector<physics::AttitudeState> out{rk4.state()};
  for (std::uint64_t k = 1; k <= last_tick(s); ++k) {
    for (int i = 0; i < 10; ++i) {
      rk4.advance(kTick / 10.0);
    }
    physics::AttitudeState sample = rk4.state();
    sample.q_BN.normalize();
    out.push_back(sample);
  }
  return out;
}

struct Stream {
  std::vector<messages::VectorMeasurement> vectors;  // tick order
  std::vector<messages::GyroMeasurement> gyros;
  Eigen::Vector3d final_gyro_bias_B = Eigen::Vector3d::Zero();
};

Stream measurements(const core::SimScenario& s, const std::vector<physics::AttitudeState>& x) {
  Stream out;
  std::vector<estimation::VectorSensor> sensors;
  for (const core::VectorSensorConfig& c : s.sensors.vectors) {
    estimation::VectorSensorConfig m;
    m.sensor_id = static_cast<int>(c.sensor_id);
    m.reference_N = c.r_N;
    m.sigma = c.sigma;
    sensors.emplace_back(m, estimation::derive_seed(99, c.sensor_id));
  }
  std::optional<estimation::RateGyro> gyro;
  if (s.sensors.gyro) {
    estimation::RateGyroConfig g;
    g.sample_period_s = s.sensors.gyro->period_s;
    g.sigma_v = s.sensors.gyro->sigma_v_rad_s * std::sqrt(g.sample_period_s);
    g.sigma_u = s.sensors.gyro->sigma_u_rad_s2;
    g.initial_bias_B = s.sensors.gyro->initial_bias_B;
    gyro.emplace(g, estimation::derive_seed(99, 1000));
  }
  for (std::uint64_t k = 0; k < x.size(); ++k) {
    const double t = static_cast<double>(k) * kTick;
    if (k % 10 == 0) {
      for (estimation::VectorSensor& sensor : sensors) {
        const estimation::VectorMeasurement m = sensor.measure(t, x[k].q_BN);
        messages::VectorMeasurement msg;
        msg.header.tick = k;
        msg.header.sim_time_s = t;
        msg.sensor_id = static_cast<std::uint32_t>(m.sensor_id);
        msg.b_B = m.b_B;
        msg.r_N = m.r_N;
        msg.sigma = m.sigma;
        out.vectors.push_back(msg);
      }
    }
    if (gyro && k > 0) {
      const Eigen::Vector3d rate = physics::log_map(x[k - 1].q_BN.conjugate() * x[k].q_BN) / kTick;
      messages::GyroMeasurement msg;
      msg.header.tick = k;
      msg.header.sim_time_s = t;
      msg.omega_m_B = gyro->measure(t, rate).omega_m_B;
      out.gyros.push_back(msg);
    }
  }
  if (gyro) {
    out.final_gyro_bias_B = gyro->bias_B();
  }
  return out;
}

/// The test's side of the bus: measurement writers and an estimate collector (callback mode, so
/// nothing is dropped).
class Peer {
 public:
  explicit Peer(const bus::Bus& bus)
      : vector_out(bus.writer<messages::VectorMeasurement>()),
        gyro_out(bus.writer<messages::GyroMeasurement>()),
        bus_(bus),
        estimate_in_(bus.reader<messages::AttitudeEstimate>({.on_sample = [this](const messages::AttitudeEstimate& e) {
          const std::lock_guard l(mutex_);
          estimates_.push_back(e);
          ready_.notify_all();
        }})) {}

  void wait_for_estimate(std::uint64_t k) {
    std::unique_lock l(mutex_);
    ASSERT_TRUE(ready_.wait_for(l, 20s, [&] { return !estimates_.empty() && estimates_.back().header.tick >= k; }))
        << "no estimate of tick " << k;
  }
  std::vector<messages::AttitudeEstimate> estimates() {
    const std::lock_guard l(mutex_);
    return estimates_;
  }

  const bus::Bus& bus() const { return bus_; }

  bus::Writer<messages::VectorMeasurement> vector_out;
  bus::Writer<messages::GyroMeasurement> gyro_out;

 private:
  const bus::Bus& bus_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::vector<messages::AttitudeEstimate> estimates_;
  bus::Reader<messages::AttitudeEstimate> estimate_in_;
};

struct RunResult {
  std::vector<messages::AttitudeEstimate> estimates;
  EstimatorSummary summary;
};

/// Runs the service while `script` publishes; a null script publishes the whole stream in order.
RunResult run_estimator(const core::SimScenario& s, std::uint32_t domain, const Stream& stream,
                  const std::function<void(Peer&)>& script = {}, EstimatorOptions options = {}) {
  const bus::Bus bus = testing::make_bus(domain, "test", s.dynamics.lockstep);
  Peer peer(bus);
  EstimatorService service(s, bus, make_service_logger("estimator", spdlog::level::err), options);
  RunResult run;
  std::jthread thread([&](std::stop_token stop) { run.summary = service.run(stop); });
  if (script) {
    script(peer);
  } else {
    for (const auto& m : stream.vectors) peer.vector_out.write(m);
    for (const auto& m : stream.gyros) peer.gyro_out.write(m);
  }
  if (!s.dynamics.lockstep) {  // real time: the service ends on run_complete
    peer.wait_for_estimate(last_tick(s));
    auto event_out = bus.writer<messages::Event>();
    event_out.write(make_event(messages::EventKind::info, messages::Severity::info, EventCode::run_complete, "done",
                               last_tick(s), s.duration_s));
  }
  thread.join();
  run.estimates = peer.estimates();
  return run;
}

double error_deg(const messages::AttitudeEstimate& e, const std::vector<physics::AttitudeState>& x) {
  return physics::angle_between(e.q_BN, x[e.header.tick].q_BN) * kDeg;
}

/// The time after which every estimate's attitude error stays below the bound.
double settling_time_s(const RunResult& r, const std::vector<physics::AttitudeState>& x, double bound_deg) {
  double t = 0.0;
  for (const auto& e : r.estimates) {
    if (error_deg(e, x) >= bound_deg) {
      t = static_cast<double>(e.header.tick + 1) * kTick;
    }
  }
  return t;
}

double max_error_after(const RunResult& r, const std::vector<physics::AttitudeState>& x, double t0) {
  double m = 0.0;
  for (const auto& e : r.estimates) {
    if (static_cast<double>(e.header.tick) * kTick >= t0) {
      m = std::max(m, error_deg(e, x));
    }
  }
  return m;
}

void expect_same_filter_output(const messages::AttitudeEstimate& a, const messages::AttitudeEstimate& b) {
  EXPECT_EQ(a.header.tick, b.header.tick);
  EXPECT_EQ(a.q_BN.coeffs(), b.q_BN.coeffs()) << "tick " << a.header.tick;
  EXPECT_EQ(a.omega_BN_B, b.omega_BN_B) << "tick " << a.header.tick;
  EXPECT_EQ(a.gyro_bias_B, b.gyro_bias_B) << "tick " << a.header.tick;
  EXPECT_EQ(a.covariance, b.covariance) << "tick " << a.header.tick;
  EXPECT_EQ(a.is_prediction, b.is_prediction) << "tick " << a.header.tick;
}

const messages::AttitudeEstimate* estimate_of(const RunResult& r, std::uint64_t k) {
  for (const auto& e : r.estimates) {
    if (e.header.tick == k) {
      return &e;
    }
  }
  return nullptr;
}

TEST(EstimatorService, ConvergesFromTriadWithoutAGyro) {
  const core::SimScenario s = scenario({});
  const auto x = truth(s, false);
  const RunResult r = run_estimator(s, 31, measurements(s, x));
  ASSERT_EQ(r.estimates.size(), last_tick(s) + 1);  // every output tick, from the TRIAD at t = 0
  for (std::size_t i = 0; i < r.estimates.size(); ++i) {
    const auto& e = r.estimates[i];
    EXPECT_EQ(e.header.tick, i);
    EXPECT_EQ(e.is_prediction, i % 10 != 0) << i;  // posterior exactly at the measurement ticks
    // Stamped with the filter time: the last update, at the last measurement tick.
    EXPECT_EQ(e.header.sim_time_s, static_cast<double>(i - i % 10) * kTick) << i;
  }
  const double settle = settling_time_s(r, x, 1.0);
  const double late_max = max_error_after(r, x, 100.0);
  std::printf("[ measured ] vi-s, no gyro, cold start: error < 1 deg from t = %.1f s; max error over t >= 100 s "
              "%.3f deg; final |omega error| %.2e rad/s; mean NIS/dof %.3f over %llu updates\n",
              settle, late_max, (r.estimates.back().omega_BN_B - x.back().omega_BN_B).norm(),
              r.summary.nis_per_dof_mean, static_cast<unsigned long long>(r.summary.nis_count));
  EXPECT_LE(settle, 100.0);
  EXPECT_LT(late_max, 1.0);
  EXPECT_LT((r.estimates.back().omega_BN_B - x.back().omega_BN_B).norm(), 1e-3);
  // Consistency: E[NIS/dof] = 1 for a filter whose S is right (the standard error of the mean of
  // 200 six-dof values is ≈ 0.04).
  EXPECT_EQ(r.summary.nis_count, 200u);
  EXPECT_GT(r.summary.nis_per_dof_mean, 0.75);
  EXPECT_LT(r.summary.nis_per_dof_mean, 1.25);
  EXPECT_EQ(r.summary.counters.updates, 200u);
  EXPECT_EQ(r.summary.counters.measurements_used, 400u);
  EXPECT_EQ(r.summary.counters.before_start, 2u);  // the TRIAD pair is not used again
  EXPECT_EQ(r.estimates.back().updates, 200u);
  EXPECT_EQ(r.estimates.back().nis_dof, 6u);
  EXPECT_EQ(r.summary.barrier_timeouts, 0u);
  EXPECT_TRUE(r.summary.ok);
}

TEST(EstimatorService, ConvergesWithAGyroUnderATorqueItDoesNotKnow) {
  // σ = 0.02: the filter's steady-state attitude σ is then ≈ 0.3 deg, so the largest of 1000
  // correlated errors stays clear of 1 deg (at σ = 0.03 it reaches ≈ 0.95 deg).
  const core::SimScenario s = scenario({.gyro = true, .torque = true, .sigma = 0.02});
  const auto x = truth(s, true);
  const Stream stream = measurements(s, x);
  const RunResult r = run_estimator(s, 32, stream);
  ASSERT_EQ(r.estimates.size(), last_tick(s) + 1);
  const double settle = settling_time_s(r, x, 1.0);
  const double late_max = max_error_after(r, x, 100.0);
  const auto& last = r.estimates.back();
  const Eigen::Vector3d bias_error = last.gyro_bias_B - stream.final_gyro_bias_B;
  std::printf("[ measured ] gyro filter, unknown torque: error < 1 deg from t = %.1f s; max error over t >= 100 s "
              "%.3f deg; final bias error %.2e rad/s; mean NIS/dof %.3f\n",
              settle, late_max, bias_error.norm(), r.summary.nis_per_dof_mean);
  EXPECT_LE(settle, 100.0);
  EXPECT_LT(late_max, 1.0);
  // The bias estimate agrees with the gyro's true bias within 4σ of its own covariance, per axis.
  ASSERT_EQ(last.covariance.rows(), 6);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(bias_error(i)), 4.0 * std::sqrt(last.covariance(3 + i, 3 + i))) << "axis " << i;
  }
  // ω̂ = ω_m − β̂ is the mean rate of the last gyro interval, off by the gyro's white noise
  // (σ = 1e-3 rad/s per axis) and the bias error.
  const Eigen::Vector3d mean_rate = physics::log_map(x[x.size() - 2].q_BN.conjugate() * x.back().q_BN) / kTick;
  EXPECT_LT((last.omega_BN_B - mean_rate).norm(), 5.0 * 1e-3 * std::sqrt(3.0));
  EXPECT_EQ(r.summary.counters.gyro_used, stream.gyros.size());
  EXPECT_EQ(r.summary.filter, "gyro");
}

TEST(EstimatorService, LateMeasurementsAreReplayedTooLateOnesDroppedDuplicatesIgnored) {
  const core::SimScenario s = scenario({});
  const Stream stream = measurements(s, truth(s, false));
  EstimatorOptions options;
  options.barrier_timeout = 100ms;
  const auto is = [](const messages::VectorMeasurement& m, std::uint64_t tick, std::uint32_t id) {
    return m.header.tick == tick && m.sensor_id == id;
  };
  // Reference: in order, without sun(100) (its barrier times out in both runs).
  const RunResult reference = run_estimator(s, 33, stream, [&](Peer& p) {
    for (const auto& m : stream.vectors) {
      if (!is(m, 100, 1)) p.vector_out.write(m);
    }
  }, options);
  const RunResult scrambled = run_estimator(s, 34, stream, [&](Peer& p) {
    const auto publish = [&](std::uint64_t from, std::uint64_t to) {
      for (const auto& m : stream.vectors) {
        if (m.header.tick >= from && m.header.tick <= to && !is(m, 50, 2) && !is(m, 100, 1)) p.vector_out.write(m);
      }
    };
    publish(0, 59);
    p.wait_for_estimate(59);  // tick 50 went on without mag(50)
    for (const auto& m : stream.vectors) {
      if (is(m, 50, 2)) p.vector_out.write(m);  // 0.9 s late: replayed
    }
    publish(60, 139);
    p.wait_for_estimate(139);
    for (const auto& m : stream.vectors) {
      if (is(m, 100, 1)) p.vector_out.write(m);  // 3 s late (> max_lag): dropped
    }
    publish(140, 150);
    for (const auto& m : stream.vectors) {
      if (m.header.tick == 150) p.vector_out.write(m);  // the same (sensor, tick) again
    }
    publish(170, 170);  // out of order within the barrier: 170 before 160
    publish(160, 160);
    publish(171, last_tick(s));
  }, options);
  const EstimatorCounters& c = scrambled.summary.counters;
  EXPECT_EQ(c.late_replayed, 1u);
  EXPECT_EQ(c.dropped_late, 1u);
  EXPECT_EQ(c.duplicates, 2u);
  EXPECT_EQ(scrambled.summary.barrier_timeouts, 2u);
  EXPECT_EQ(scrambled.summary.measurements_missing, 2u);
  EXPECT_EQ(scrambled.estimates.back().measurements_late, 1u);
  EXPECT_EQ(scrambled.estimates.back().measurements_dropped, 3u);
  EXPECT_EQ(c.measurements_used, reference.summary.counters.measurements_used + 0u);
  // Tick 50 itself went out with the sun alone; from the replay on, the estimates are exactly those
  // of in-order processing.
  ASSERT_EQ(scrambled.estimates.size(), reference.estimates.size());
  EXPECT_NE(estimate_of(scrambled, 50)->q_BN.coeffs(), estimate_of(reference, 50)->q_BN.coeffs());
  for (std::uint64_t k = 60; k <= last_tick(s); ++k) {
    expect_same_filter_output(*estimate_of(scrambled, k), *estimate_of(reference, k));
  }
}

TEST(EstimatorService, HandsLateGyroInputToItsFilterAndReportsWhatItDid) {
  // The gyro-driven filter's replay of late input is checked against in-order processing, bit for
  // bit, in tests/estimation/async_gyro_estimator_test.cpp (the same schedule of events). Here: late
  // samples get through the barrier to the filter, and its counters reach the summary and the
  // estimates.
  const core::SimScenario s = scenario({.gyro = true, .torque = true, .duration_s = 30.0});
  const Stream stream = measurements(s, truth(s, true));
  EstimatorOptions options;
  options.barrier_timeout = 100ms;
  const auto held = [](std::uint64_t tick) { return tick == 55 || tick == 100; };
  const RunResult r = run_estimator(s, 36, stream, [&](Peer& p) {
    const auto publish = [&](std::uint64_t from, std::uint64_t to) {
      for (const auto& m : stream.vectors) {
        if (m.header.tick >= from && m.header.tick <= to && !(m.header.tick == 50 && m.sensor_id == 2)) {
          p.vector_out.write(m);
        }
      }
      for (const auto& m : stream.gyros) {
        if (m.header.tick >= from && m.header.tick <= to && !held(m.header.tick)) p.gyro_out.write(m);
      }
    };
    publish(0, 59);
    p.wait_for_estimate(59);
    for (const auto& m : stream.gyros) {
      if (m.header.tick == 55) p.gyro_out.write(m);  // late gyro: replayed from tick 54
    }
    for (const auto& m : stream.vectors) {
      if (m.header.tick == 50 && m.sensor_id == 2) p.vector_out.write(m);  // late vector: replayed from 49
    }
    publish(60, 139);
    p.wait_for_estimate(139);
    for (const auto& m : stream.gyros) {
      if (m.header.tick == 100) p.gyro_out.write(m);  // 3.9 s late: dropped
    }
    publish(140, last_tick(s));
  }, options);
  const EstimatorCounters& c = r.summary.counters;
  EXPECT_EQ(c.gyro_late_replayed, 1u);
  EXPECT_EQ(c.late_replayed, 1u);
  EXPECT_EQ(c.dropped_late, 1u);
  EXPECT_EQ(c.gyro_used, stream.gyros.size() - 1);
  EXPECT_EQ(c.updates, 30u);
  EXPECT_EQ(r.summary.nis_count, 31u);  // tick 50 twice: with the sun alone, then grown by the magnetometer
  EXPECT_EQ(r.summary.last_nis_dof, 6u);
  ASSERT_EQ(r.estimates.size(), last_tick(s) + 1);
  EXPECT_EQ(r.estimates.back().measurements_late, 1u);
  EXPECT_EQ(r.estimates.back().measurements_dropped, 1u);
  EXPECT_EQ(r.estimates.back().updates, 30u);
  EXPECT_TRUE(r.summary.ok);
}

TEST(EstimatorService, BadSamplesAreRejectedCountedAndNeverReachTheFilter) {
  const core::SimScenario s = scenario({.gyro = true, .duration_s = 30.0});
  const Stream stream = measurements(s, truth(s, false));
  const RunResult clean = run_estimator(s, 37, stream);
  std::uint64_t seq = 5000;
  const auto raw = [&](messages::VectorMeasurement m, Peer& p) {
    testing::stamp(m.header, ++seq);
    p.vector_out.write_raw(m);
  };
  const RunResult dirty = run_estimator(s, 38, stream, [&](Peer& p) {
    for (const auto& m : stream.vectors) {
      p.vector_out.write(m);
      if (m.header.tick != 100 || m.sensor_id != 1) {
        continue;
      }
      messages::VectorMeasurement bad = m;
      bad.b_B.y() = std::nan("");
      raw(bad, p);  // non_finite (bus)
      bad = m;
      bad.header.sim_time_s = -1.0;
      raw(bad, p);  // bad_timestamp (bus)
      bad = m;
      bad.header.sim_time_s += 0.03;
      raw(bad, p);  // bad_timestamp: not tick·h (service)
      bad = m;
      bad.header.tick = 105;
      bad.header.sim_time_s = 10.5;
      raw(bad, p);  // bad_timestamp: off the 1 s schedule (service)
      bad = m;
      bad.header.tick = 100000;
      bad.header.sim_time_s = 10000.0;
      raw(bad, p);  // bad_timestamp: beyond the run (service)
      bad = m;
      bad.sensor_id = 9;
      raw(bad, p);  // unknown_code (service)
      bad = m;
      bad.r_N = Eigen::Vector3d::UnitY();
      raw(bad, p);  // inconsistent: not the scenario's reference (service)
    }
    for (const auto& g : stream.gyros) {
      p.gyro_out.write(g);
      if (g.header.tick == 120) {
        messages::GyroMeasurement bad = g;
        bad.omega_m_B.z() = std::numeric_limits<double>::infinity();
        testing::stamp(bad.header, ++seq);
        p.gyro_out.write_raw(bad);  // non_finite (bus)
        bad = g;
        bad.header.tick = 121;  // right time for 121, but a tick whose sample already came
        bad.header.sim_time_s = 12.0;
        testing::stamp(bad.header, ++seq);
        p.gyro_out.write_raw(bad);  // bad_timestamp: sim time is not tick·h (service)
      }
    }
  });
  const auto n = [](const messages::ReasonCounts& c, messages::Reason r) { return c[static_cast<std::size_t>(r)]; };
  using messages::Reason;
  EXPECT_EQ(n(dirty.summary.vector_in.rejected, Reason::non_finite), 1u);
  EXPECT_EQ(n(dirty.summary.vector_in.rejected, Reason::bad_timestamp), 1u);
  EXPECT_EQ(n(dirty.summary.vector_rejected, Reason::bad_timestamp), 3u);
  EXPECT_EQ(n(dirty.summary.vector_rejected, Reason::unknown_code), 1u);
  EXPECT_EQ(n(dirty.summary.vector_rejected, Reason::inconsistent), 1u);
  EXPECT_EQ(n(dirty.summary.gyro_in.rejected, Reason::non_finite), 1u);
  EXPECT_EQ(n(dirty.summary.gyro_rejected, Reason::bad_timestamp), 1u);
  EXPECT_EQ(dirty.estimates.back().measurements_dropped, 9u);
  const std::string json = to_json(dirty.summary).dump();  // what estimator.json reports
  EXPECT_NE(json.find(R"("vector_rejected":{"bad_timestamp":3,"unknown_code":1,"inconsistent":1})"),
            std::string::npos)
      << json;
  EXPECT_EQ(dirty.summary.counters.measurements_used, clean.summary.counters.measurements_used);
  EXPECT_EQ(dirty.summary.counters.gyro_used, clean.summary.counters.gyro_used);
  ASSERT_EQ(dirty.estimates.size(), clean.estimates.size());
  for (std::size_t i = 0; i < clean.estimates.size(); ++i) {
    expect_same_filter_output(dirty.estimates[i], clean.estimates[i]);
  }
}

TEST(EstimatorService, ASourceThatStopsCostsOneBarrierTimeoutAndTheFilterGoesOn) {
  const core::SimScenario s = scenario({.gyro = true, .duration_s = 30.0});
  const Stream stream = measurements(s, truth(s, false));
  EstimatorOptions options;
  options.barrier_timeout = 100ms;
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = run_estimator(s, 42, stream, [&](Peer& p) {
    for (const auto& m : stream.vectors) {
      if (m.sensor_id == 1 || m.header.tick <= 150) p.vector_out.write(m);  // the magnetometer dies after 15 s
    }
    for (const auto& m : stream.gyros) {
      if (m.header.tick <= 100) p.gyro_out.write(m);  // the gyro after 10 s
    }
  }, options);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.estimates.size(), last_tick(s) + 1);
  EXPECT_EQ(r.summary.barrier_timeouts, 2u);  // not one per missing sample (200 gyro, 15 magnetometer)
  EXPECT_LT(wall_s, 5.0);
  // Without a gyro sample after them, batches older than max_lag (2 s) are applied with the last
  // rate held: every vector stamp up to t = 28 s (one update per second from t = 1 s), none after.
  EXPECT_EQ(r.summary.counters.updates, 27u);
  EXPECT_EQ(r.estimates.back().updates, 27u);
}

TEST(EstimatorService, RealTimeModeGivesTheCanonicalResultFromWhatArrives) {
  // Real time: no barrier, the output clock follows the newest measurement, so a pair may be split
  // across two output ticks; the second half is then a same-stamp replay and the posterior is
  // still that of in-order processing.
  const core::SimScenario lockstep = scenario({.duration_s = 60.0});
  const core::SimScenario realtime = scenario({.duration_s = 60.0, .lockstep = false});
  const Stream stream = measurements(lockstep, truth(lockstep, false));
  const RunResult a = run_estimator(lockstep, 39, stream);
  const RunResult b = run_estimator(realtime, 40, stream);
  ASSERT_EQ(b.estimates.back().header.tick, last_tick(realtime));
  // Output tick 10j + 9 is processed once a sample of tick 10(j+1) has arrived, which the sensors
  // published after both samples of tick 10j: those estimates are always the canonical ones.
  std::size_t compared = 0;
  for (std::uint64_t k = 9; k < last_tick(realtime); k += 10) {
    const auto* e = estimate_of(b, k);
    ASSERT_NE(e, nullptr) << k;
    expect_same_filter_output(*e, *estimate_of(a, k));
    ++compared;
  }
  EXPECT_EQ(compared, 60u);
  EXPECT_EQ(b.summary.barrier_timeouts, 0u);
}

// Known inputs (estimator.known_inputs): the test plays the controller as well, commanding an
// external torque that the truth feels: a constant one, or one that turns (sinusoids; each tick's
// command is the torque's mean over the tick, so the held commands give the truth's impulse).
const Eigen::Vector3d kCommandedTorque(1e-3, -2e-3, 1.5e-3);  // N m: 1e-3 rad/s² on diag(1, 2, 3)

physics::Signal3 turning_torque() {
  physics::Signal3 t;
  t.amplitude = Eigen::Vector3d(2e-3, 3e-3, 2e-3);
  t.angular_frequency = Eigen::Vector3d(0.3, 0.2, 0.25);
  t.phase = Eigen::Vector3d(0.0, 1.0, 2.0);
  return t;
}

/// The commands of every tick (controller.period_s = tick): `torque`'s mean over each tick.
std::vector<messages::ActuatorCommand> commands(const core::SimScenario& s,
                                                const physics::Signal3& torque = physics::Signal3::constant(kCommandedTorque)) {
  std::vector<messages::ActuatorCommand> out;
  for (std::uint64_t k = 0; k < last_tick(s); ++k) {
    messages::ActuatorCommand c;
    c.header.tick = k;
    c.header.sim_time_s = static_cast<double>(k) * kTick;
    c.apply_tick = k;
    const double t0 = c.header.sim_time_s, t1 = t0 + kTick;
    c.torque_B = torque.offset;
    for (int i = 0; i < 3; ++i) {
      const double w = torque.angular_frequency[i];
      if (w != 0.0) {
        c.torque_B[i] += torque.amplitude[i] * (std::cos(w * t0 + torque.phase[i]) - std::cos(w * t1 + torque.phase[i])) /
                         (w * kTick);
      }
    }
    out.push_back(c);
  }
  return out;
}

/// Known inputs, a command every tick (controller.period_s = the tick).
core::SimScenario known_input_scenario(double duration_s) {
  core::SimScenario s = scenario({.duration_s = duration_s});
  s.controller.period_s = kTick;
  s.estimator.known_inputs = true;
  return s;
}

TEST(EstimatorService, KnownInputsExplainACommandedTorqueTheTorqueFreeFilterCannot) {
  // Reference: the torque-free filter on a torque-free truth with the same sensor noise. With the
  // torque commanded and known, the filter does as well as that; without it, it does not.
  core::SimScenario s = known_input_scenario(60.0);
  s.estimator.known_inputs = false;  // the reference and the torque-free filter first
  const auto x0 = truth(s, false);
  const RunResult reference = run_estimator(s, 46, measurements(s, x0));
  const auto x = truth(s, false, physics::Signal3::constant(kCommandedTorque));
  const Stream stream = measurements(s, x);
  const RunResult free = run_estimator(s, 43, stream);
  s.estimator.known_inputs = true;
  const RunResult known = run_estimator(s, 44, stream, [&](Peer& p) {
    auto command_out = p.bus().writer<messages::ActuatorCommand>();
    for (const auto& c : commands(s)) command_out.write(c);
    for (const auto& m : stream.vectors) p.vector_out.write(m);
  });
  ASSERT_EQ(known.estimates.size(), last_tick(s) + 1);
  EXPECT_EQ(known.summary.barrier_timeouts, 0u);
  const double reference_error = max_error_after(reference, x0, 20.0);
  const double known_error = max_error_after(known, x, 20.0), free_error = max_error_after(free, x, 20.0);
  std::printf("[ measured ] commanded torque, q_w = 1e-10: max error after 20 s %.3f deg with known inputs, %.3f deg "
              "torque-free (no torque, torque-free: %.3f deg); mean NIS/dof %.3f, %.3f\n",
              known_error, free_error, reference_error, known.summary.nis_per_dof_mean, free.summary.nis_per_dof_mean);
  EXPECT_LT(known_error, 1.5 * reference_error);
  EXPECT_GT(free_error, 5.0 * known_error);
  EXPECT_GT(known.summary.nis_per_dof_mean, 0.7);  // 60 updates: standard error ≈ 0.07
  EXPECT_LT(known.summary.nis_per_dof_mean, 1.3);
  EXPECT_GT(free.summary.nis_per_dof_mean, 3.0);
  EXPECT_TRUE(known.summary.known_inputs);
  EXPECT_EQ(known.summary.commands_taken, last_tick(s));
  EXPECT_EQ(known.summary.commands_refused, 0u);
  EXPECT_EQ(known.summary.input_replays, 0u);  // lockstep: every command before the ticks it acts on
  EXPECT_FALSE(free.summary.known_inputs);
}

TEST(EstimatorService, KnownInputsInRealTimeReplayCommandsThatComeLate) {
  // Real time: each command comes a second after the measurements at the end of its tick, so the
  // filter has already predicted over it with the last command held; within max_lag (2 s) the
  // late inputs replay the batches, and the estimate is as good as the torque-free reference's.
  core::SimScenario s = known_input_scenario(60.0);
  s.dynamics.lockstep = false;
  s.estimator.known_inputs = false;
  const auto x0 = truth(s, false);
  const RunResult reference = run_estimator(s, 48, measurements(s, x0));
  s.estimator.known_inputs = true;
  const auto x = truth(s, false, turning_torque());
  const Stream stream = measurements(s, x);
  const std::vector<messages::ActuatorCommand> c = commands(s, turning_torque());
  const RunResult known = run_estimator(s, 49, stream, [&](Peer& p) {
    auto command_out = p.bus().writer<messages::ActuatorCommand>();
    std::size_t next = 0;
    for (const auto& m : stream.vectors) {
      p.vector_out.write(m);
      if (m.sensor_id != 2) {
        continue;  // the pair of the tick is complete with the magnetometer's
      }
      // The filter has predicted up to here: the commands are late. Not at the first pair: in real
      // time the output of its tick may run between its two measurements, before TRIAD can start
      // the filter, and then no estimate of that tick ever comes (a loaded CI machine did that).
      if (m.header.tick > stream.vectors.front().header.tick) {
        p.wait_for_estimate(m.header.tick);
      }
      for (; next < c.size() && c[next].apply_tick + 10 <= m.header.tick; ++next) command_out.write(c[next]);
    }
    for (; next < c.size(); ++next) command_out.write(c[next]);
  });
  const double reference_error = max_error_after(reference, x0, 20.0), known_error = max_error_after(known, x, 20.0);
  std::printf("[ measured ] real time, commands 1 s late: max error after 20 s %.3f deg (torque-free reference %.3f "
              "deg), %llu input replays\n",
              known_error, reference_error, static_cast<unsigned long long>(known.summary.input_replays));
  EXPECT_TRUE(known.summary.known_inputs);
  EXPECT_GT(known.summary.input_replays, 40u);
  EXPECT_EQ(known.summary.inputs_too_late, 0u);
  EXPECT_LT(known_error, 1.5 * reference_error);
}

TEST(EstimatorService, KnownInputsInLockstepWaitForTheCommandsBeforeEachOutputTick) {
  // No controller: the first output tick after t = 0 waits for the command of tick 0, gives up
  // once (the barrier's bound) and goes on, commands no longer waited for.
  const core::SimScenario s = known_input_scenario(10.0);
  const Stream stream = measurements(s, truth(s, false));
  EstimatorOptions options;
  options.barrier_timeout = 100ms;
  const RunResult r = run_estimator(s, 45, stream, {}, options);
  EXPECT_EQ(r.estimates.size(), last_tick(s) + 1);
  EXPECT_EQ(r.summary.barrier_timeouts, 1u);
  EXPECT_EQ(r.summary.measurements_missing, 1u);  // the command of tick 0
}

TEST(EstimatorService, KnownInputsTurnOffWhenTheCommandHistoryDoesNotStartAtTickZero) {
  // The wheel momenta are the sum of every command from the first: commands from tick 5 on (a
  // writer's history pruned before a rejoin) leave them unknown, and the filter goes on torque-free.
  const core::SimScenario s = known_input_scenario(10.0);
  const Stream stream = measurements(s, truth(s, false));
  EstimatorOptions options;
  options.barrier_timeout = 5s;  // a wait for the missing ones would show as a timeout
  const RunResult r = run_estimator(s, 47, stream, [&](Peer& p) {
    auto command_out = p.bus().writer<messages::ActuatorCommand>();
    std::vector<messages::ActuatorCommand> c = commands(s);
    c.front().wheel_torques = Eigen::VectorXd::Zero(2);  // no wheels in this scenario: refused
    command_out.write(c.front());
    for (std::size_t i = 5; i < c.size(); ++i) command_out.write(c[i]);
    for (const auto& m : stream.vectors) p.vector_out.write(m);
  }, options);
  EXPECT_EQ(r.estimates.size(), last_tick(s) + 1);
  EXPECT_EQ(r.summary.barrier_timeouts, 0u);
  EXPECT_FALSE(r.summary.known_inputs);
  EXPECT_EQ(r.summary.commands_refused, 1u);
  EXPECT_EQ(r.summary.commands_taken, 0u);
}

TEST(EstimatorService, RefusesAScenarioItCannotRun) {
  const bus::Bus bus = testing::make_bus(41, "test", true);
  core::SimScenario s = scenario({});
  s.sensors.vectors.pop_back();
  EXPECT_THROW(EstimatorService(s, bus, make_service_logger("estimator", spdlog::level::off)), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::services
