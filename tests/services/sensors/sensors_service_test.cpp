// The sensors service in-process on the in-process bus: the test plays the dynamics (a scripted
// TruthState stream) and the estimator (it reads the measurements).
//
// References: the truth is a body spinning at a constant body rate ω, q(t) = q₀ ⊗ exp(ω t) (exact
// kinematics), so the true vector is A(q(t)) r and the integrating gyro's true rate is ω itself;
// noise statistics are checked against the configured σ with sampling-error bounds.
#include "sensors/sensors_service.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/run_events.hpp"
#include "common/service_main.hpp"
#include "physics/quaternion.hpp"
#include "service_test_support.hpp"

namespace qvsim::services {
namespace {

using namespace std::chrono_literals;

const Eigen::Vector3d kOmega_B(0.02, -0.03, 0.05);  // rad/s, constant
const physics::Quat kQ0 = physics::quat_from_xyzw(0.1, -0.2, 0.3, 0.9).normalized();

physics::Quat truth_q(double t) { return kQ0 * physics::exp_map(kOmega_B * t); }

core::SimScenario scenario(std::uint64_t seed, double duration_s = 20.0) {
  core::SimScenario s;
  s.seed = seed;
  s.duration_s = duration_s;
  s.dynamics.tick_s = 0.1;
  s.dynamics.lockstep = true;
  s.dynamics.lockstep_timeout_s = 5.0;
  core::VectorSensorConfig sun;
  sun.name = "sun";
  sun.sensor_id = 1;
  sun.r_N = Eigen::Vector3d::UnitX();
  sun.sigma = 0.01;
  sun.period_s = 0.5;
  core::VectorSensorConfig mag;
  mag.name = "mag";
  mag.sensor_id = 2;
  mag.r_N = Eigen::Vector3d(0.5, 0.5, std::sqrt(0.5)) * 3.0e-5;  // tesla-scale, not unit
  mag.sigma = 2.0e-7;
  mag.period_s = 0.1;
  s.sensors.vectors = {sun, mag};
  core::GyroConfig gyro;
  gyro.period_s = 0.2;
  gyro.sigma_v_rad_s = 1e-3;
  gyro.sigma_u_rad_s2 = 0.0;
  gyro.initial_bias_B = Eigen::Vector3d(1e-3, -2e-3, 5e-4);
  s.sensors.gyro = gyro;
  return s;
}

messages::TruthState truth_at(std::uint64_t k, double h) {
  messages::TruthState s;
  s.header.tick = k;
  s.header.sim_time_s = static_cast<double>(k) * h;
  s.q_BN = truth_q(s.header.sim_time_s);
  s.omega_BN_B = kOmega_B;
  return s;
}

struct Collected {
  std::vector<messages::VectorMeasurement> vectors;
  std::vector<messages::GyroMeasurement> gyros;
  SensorsSummary summary;
};

/// Callback readers, so nothing is ever dropped from a bounded queue.
class Collector {
 public:
  explicit Collector(const bus::Bus& bus)
      : vector_in_(bus.reader<messages::VectorMeasurement>({.on_sample = [this](const messages::VectorMeasurement& m) {
          const std::lock_guard l(mutex_);
          out_.vectors.push_back(m);
          ready_.notify_all();
        }})),
        gyro_in_(bus.reader<messages::GyroMeasurement>({.on_sample = [this](const messages::GyroMeasurement& m) {
          const std::lock_guard l(mutex_);
          out_.gyros.push_back(m);
        }})) {}

  /// Until a vector measurement of tick ≥ k arrived.
  void wait_for_vector_tick(std::uint64_t k) {
    std::unique_lock l(mutex_);
    ASSERT_TRUE(ready_.wait_for(l, 10s, [&] { return !out_.vectors.empty() && out_.vectors.back().header.tick >= k; }));
  }

  Collected result() {
    const std::lock_guard l(mutex_);
    return out_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  Collected out_;
  bus::Reader<messages::VectorMeasurement> vector_in_;
  bus::Reader<messages::GyroMeasurement> gyro_in_;
};

std::uint64_t ticks_of(const core::SimScenario& s) {
  return static_cast<std::uint64_t>(std::llround(s.duration_s / s.dynamics.tick_s));
}

/// Runs the service over ticks 0..last of the scenario. `burst` ticks are published at a time
/// before waiting for their measurements (1 = lockstep-like, larger = the service sees batches).
/// `inject(k, writer)` may add raw samples after tick k.
template <class Inject>
Collected run_sensors(const core::SimScenario& s, std::uint32_t domain, std::uint64_t burst, Inject inject) {
  const bus::Bus bus = testing::make_bus(domain, "test", true);
  Collector collector(bus);
  SensorsService service(s, bus, make_service_logger("sensors", spdlog::level::err));
  auto truth_out = bus.writer<messages::TruthState>();
  auto event_out = bus.writer<messages::Event>();
  SensorsSummary summary;
  std::jthread thread([&](std::stop_token stop) { summary = service.run(stop); });
  const std::uint64_t last = ticks_of(s);
  for (std::uint64_t k = 0; k <= last; ++k) {
    EXPECT_TRUE(truth_out.write(truth_at(k, s.dynamics.tick_s)));
    inject(k, truth_out);
    if ((k + 1) % burst == 0 || k == last) {
      collector.wait_for_vector_tick(k);  // the magnetometer samples every tick
    }
  }
  thread.join();
  Collected out = collector.result();
  out.summary = summary;
  return out;
}

Collected run_sensors(const core::SimScenario& s, std::uint32_t domain, std::uint64_t burst = 1) {
  return run_sensors(s, domain, burst, [](std::uint64_t, bus::Writer<messages::TruthState>&) {});
}

std::vector<Eigen::Vector3d> values(const Collected& c) {
  std::vector<Eigen::Vector3d> v;
  for (const auto& m : c.vectors) {
    v.push_back(m.b_B);
  }
  for (const auto& m : c.gyros) {
    v.push_back(m.omega_m_B);
  }
  return v;
}

TEST(SensorsService, SameSeedGivesTheSameNumbersWhateverThePacing) {
  const Collected a = run_sensors(scenario(7), 11, 1);
  const Collected b = run_sensors(scenario(7), 12, 50);  // the service takes 50 ticks at once
  const Collected c = run_sensors(scenario(8), 13, 1);
  ASSERT_EQ(values(a).size(), values(b).size());
  ASSERT_EQ(values(a).size(), values(c).size());
  EXPECT_EQ(values(a), values(b));  // bit-identical
  std::size_t differing = 0;
  for (std::size_t i = 0; i < values(a).size(); ++i) {
    differing += values(a)[i] != values(c)[i] ? 1 : 0;
  }
  EXPECT_EQ(differing, values(a).size());  // another seed: every sample differs
  // Two sensors of one run draw from different streams: the sun's and the magnetometer's noise
  // (normalised by σ) at the same tick are not the same numbers.
  const auto& v = a.vectors;
  ASSERT_EQ(v[0].sensor_id, 1u);
  ASSERT_EQ(v[1].sensor_id, 2u);
  const Eigen::Vector3d n_sun = (v[0].b_B - physics::dcm(truth_q(0)).transpose() * v[0].r_N) / v[0].sigma;
  const Eigen::Vector3d n_mag = (v[1].b_B - physics::dcm(truth_q(0)).transpose() * v[1].r_N) / v[1].sigma;
  EXPECT_GT((n_sun - n_mag).norm(), 1e-6);
}

TEST(SensorsService, StampsAreTheTruthTicksOnEachSensorsSchedule) {
  const core::SimScenario s = scenario(3);
  const Collected c = run_sensors(s, 14);
  const std::uint64_t last = ticks_of(s);
  std::vector<std::uint64_t> sun_ticks, mag_ticks, gyro_ticks;
  for (const auto& m : c.vectors) {
    EXPECT_EQ(m.header.sim_time_s, static_cast<double>(m.header.tick) * s.dynamics.tick_s);  // the truth's stamp
    EXPECT_EQ(m.header.source, "test");  // one bus, one service name in this test
    (m.sensor_id == 1 ? sun_ticks : mag_ticks).push_back(m.header.tick);
  }
  for (const auto& m : c.gyros) {
    EXPECT_EQ(m.header.sim_time_s, static_cast<double>(m.header.tick) * s.dynamics.tick_s);
    gyro_ticks.push_back(m.header.tick);
  }
  std::vector<std::uint64_t> want_sun, want_mag, want_gyro;
  for (std::uint64_t k = 0; k <= last; ++k) {
    if (k % 5 == 0) want_sun.push_back(k);
    want_mag.push_back(k);
    if (k > 0 && k % 2 == 0) want_gyro.push_back(k);  // first gyro sample one period in
  }
  EXPECT_EQ(sun_ticks, want_sun);
  EXPECT_EQ(mag_ticks, want_mag);
  EXPECT_EQ(gyro_ticks, want_gyro);
  EXPECT_EQ(c.summary.truth_taken, last + 1);
  EXPECT_EQ(c.summary.gyro_rate_fallbacks, 0u);
  EXPECT_TRUE(c.summary.ok);
}

TEST(SensorsService, NoiseHasTheConfiguredMeanAndCovariance) {
  core::SimScenario s = scenario(21, 400.0);  // 4001 magnetometer samples, 2000 gyro samples
  s.sensors.vectors[1].bias_B = Eigen::Vector3d(1e-7, -3e-7, 0.0);
  const Collected c = run_sensors(s, 15, 200);
  const auto stats = [](const std::vector<Eigen::Vector3d>& r) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : r) mean += x;
    mean /= static_cast<double>(r.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& x : r) cov += (x - mean) * (x - mean).transpose();
    cov /= static_cast<double>(r.size() - 1);
    return std::pair{mean, cov};
  };
  std::vector<Eigen::Vector3d> mag_residual;
  for (const auto& m : c.vectors) {
    if (m.sensor_id == 2) {
      mag_residual.push_back(m.b_B - physics::dcm(truth_q(m.header.sim_time_s)).transpose() * m.r_N);
    }
  }
  std::vector<Eigen::Vector3d> gyro_residual;
  for (const auto& m : c.gyros) {
    gyro_residual.push_back(m.omega_m_B - kOmega_B - s.sensors.gyro->initial_bias_B);  // σ_u = 0: constant bias
  }
  // Mean within 4 standard errors of the bias; variances within 10 % of σ² (their standard error
  // is √(2/N) ≈ 2.2 % at N = 4000, 3.2 % at 2000); covariances within 4 σ²/√N of zero.
  const auto check = [&stats](const std::vector<Eigen::Vector3d>& r, const Eigen::Vector3d& bias, double sigma) {
    const auto [mean, cov] = stats(r);
    const double n = static_cast<double>(r.size());
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(mean(i), bias(i), 4.0 * sigma / std::sqrt(n)) << "axis " << i;
      EXPECT_NEAR(cov(i, i), sigma * sigma, 0.10 * sigma * sigma) << "axis " << i;
      for (int j = 0; j < i; ++j) {
        EXPECT_NEAR(cov(i, j), 0.0, 4.0 * sigma * sigma / std::sqrt(n)) << i << "," << j;
      }
    }
  };
  ASSERT_EQ(mag_residual.size(), 4001u);
  ASSERT_EQ(gyro_residual.size(), 2000u);
  check(mag_residual, s.sensors.vectors[1].bias_B, s.sensors.vectors[1].sigma);
  check(gyro_residual, Eigen::Vector3d::Zero(), s.sensors.gyro->sigma_v_rad_s);  // per-sample σ as configured
  // The gyro reports its noise in rate_gyro.hpp's units: ARW σ_v = σ_w √Δt.
  EXPECT_DOUBLE_EQ(c.gyros.front().sigma_v, s.sensors.gyro->sigma_v_rad_s * std::sqrt(0.2));
}

TEST(SensorsService, BadTruthIsRejectedCountedAndNeverSampled) {
  const core::SimScenario s = scenario(5);
  const Collected clean = run_sensors(s, 16);
  std::uint64_t seq = 1000;
  const auto inject = [&](std::uint64_t k, bus::Writer<messages::TruthState>& out) {
    if (k == 10) {  // a non-unit quaternion for the next tick (the bus rejects it)
      messages::TruthState bad = truth_at(11, s.dynamics.tick_s);
      bad.q_BN.coeffs() *= 1.01;
      testing::stamp(bad.header, ++seq);
      out.write_raw(bad);
    }
    if (k == 20) {  // NaN in the rate (the bus rejects it)
      messages::TruthState bad = truth_at(21, s.dynamics.tick_s);
      bad.omega_BN_B.x() = std::nan("");
      testing::stamp(bad.header, ++seq);
      out.write_raw(bad);
    }
    if (k == 30) {  // sim time not tick·h (this service rejects it)
      messages::TruthState bad = truth_at(31, s.dynamics.tick_s);
      bad.header.sim_time_s += 0.05;
      testing::stamp(bad.header, ++seq);
      out.write_raw(bad);
    }
    if (k == 40) {  // tick 40 again, disturbed: stale, rejected
      messages::TruthState bad = truth_at(40, s.dynamics.tick_s);
      bad.q_BN = truth_q(99.0);
      testing::stamp(bad.header, ++seq);
      out.write_raw(bad);
    }
    if (k == 50) {  // negative sim time (the bus rejects it)
      messages::TruthState bad = truth_at(51, s.dynamics.tick_s);
      bad.header.sim_time_s = -1.0;
      testing::stamp(bad.header, ++seq);
      out.write_raw(bad);
    }
  };
  const Collected dirty = run_sensors(s, 17, 1, inject);
  EXPECT_EQ(values(dirty), values(clean));  // no bad sample was sampled or advanced a stream
  const auto& bus_rejected = dirty.summary.truth_in.rejected;
  EXPECT_EQ(bus_rejected[static_cast<std::size_t>(messages::Reason::not_unit_quaternion)], 1u);
  EXPECT_EQ(bus_rejected[static_cast<std::size_t>(messages::Reason::non_finite)], 1u);
  EXPECT_EQ(bus_rejected[static_cast<std::size_t>(messages::Reason::bad_timestamp)], 1u);
  EXPECT_EQ(dirty.summary.truth_rejected[static_cast<std::size_t>(messages::Reason::bad_timestamp)], 2u);
  EXPECT_EQ(dirty.summary.truth_taken, clean.summary.truth_taken);
  const std::string json = to_json(dirty.summary).dump();  // what sensors.json reports
  EXPECT_NE(json.find(R"("truth_rejected":{"bad_timestamp":2})"), std::string::npos) << json;
}

TEST(SensorsService, EndsOnRunCompleteOrStop) {
  const core::SimScenario s = scenario(9, 1000.0);
  const bus::Bus bus = testing::make_bus(18, "test", true);
  Collector collector(bus);
  SensorsOptions options;
  options.end_grace = 50ms;
  SensorsService service(s, bus, make_service_logger("sensors", spdlog::level::err), options);
  auto truth_out = bus.writer<messages::TruthState>();
  auto event_out = bus.writer<messages::Event>();
  SensorsSummary summary;
  std::jthread thread([&](std::stop_token stop) { summary = service.run(stop); });
  for (std::uint64_t k = 0; k <= 10; ++k) {
    truth_out.write(truth_at(k, s.dynamics.tick_s));
  }
  collector.wait_for_vector_tick(10);
  event_out.write(make_event(messages::EventKind::info, messages::Severity::info, EventCode::run_complete, "done",
                             10, 1.0));
  thread.join();  // returns after the grace period although the scenario's last tick never came
  EXPECT_TRUE(summary.run_complete);
  EXPECT_EQ(summary.last_tick, 10u);

  SensorsService second(s, bus, make_service_logger("sensors", spdlog::level::err));
  std::jthread stopped([&](std::stop_token stop) { summary = second.run(stop); });
  stopped.request_stop();
  stopped.join();
  EXPECT_FALSE(summary.run_complete);
}

}  // namespace
}  // namespace qvsim::services
