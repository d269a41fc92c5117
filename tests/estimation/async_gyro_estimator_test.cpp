// The gyro-driven MEKF fed late and out of order (async_gyro_estimator.hpp, mekf_spec §8): the
// reference is the same estimator fed the same samples in tick order, which late input must
// reproduce bit for bit once it is replayed.
//
// Inputs: a truth integrated independently of the filter (physics::Rk4Integrator, 10 steps per
// 0.1 s tick, with an external torque the filter does not know), an integrating gyro every tick
// or every 3 ticks (it sees log(q(t−Δt)† q(t))/Δt) and a sun sensor and a magnetometer every 10
// ticks, from the estimation core's sensor models. With the 3-tick gyro most vector ticks fall
// inside a gyro interval, whose sample then covers them from a later tick.
#include "estimation/async_gyro_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/random_stream.hpp"
#include "estimation/rate_gyro.hpp"
#include "estimation/vector_sensor.hpp"
#include "physics/quaternion.hpp"
#include "physics/rk4_integrator.hpp"

namespace qvsim::estimation {
namespace {

constexpr double kTick = 0.1;
constexpr std::uint64_t kVectorEvery = 10;

struct Inputs {
  std::map<std::uint64_t, std::vector<VectorMeasurement>> vectors;  // by tick
  std::map<std::uint64_t, GyroMeasurement> gyros;                   // by tick, from gyro_every
  std::uint64_t last_tick = 0;
  std::uint64_t gyro_every = 1;
};

Inputs make_inputs(std::uint64_t last_tick, std::uint64_t gyro_every = 1) {
  physics::SpacecraftModel body;
  body.inertia_B = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
  body.torque_ext_B.amplitude = Eigen::Vector3d(0.05, 0.08, 0.06);
  body.torque_ext_B.angular_frequency = Eigen::Vector3d(0.05, 0.08, 0.03);
  body.torque_ext_B.phase = Eigen::Vector3d(0.0, 1.0, 2.0);
  physics::Rk4Integrator rk4(body);
  physics::AttitudeState x;
  x.q_BN = physics::normalized(physics::quat_from_xyzw(0.2, -0.1, 0.4, 0.9));
  x.omega_BN_B = Eigen::Vector3d(4.0, -5.0, 6.0) * (std::numbers::pi / 180.0);
  rk4.reset(x);

  VectorSensorConfig sun_config;
  sun_config.sensor_id = 1;
  sun_config.reference_N = Eigen::Vector3d::UnitX();
  sun_config.sigma = 0.02;
  VectorSensorConfig mag_config = sun_config;
  mag_config.sensor_id = 2;
  mag_config.reference_N = Eigen::Vector3d(0.5, 0.5, std::sqrt(0.5));
  VectorSensor sun(sun_config, derive_seed(7, 1));
  VectorSensor mag(mag_config, derive_seed(7, 2));
  const double gyro_period = static_cast<double>(gyro_every) * kTick;
  RateGyroConfig gyro_config;
  gyro_config.sample_period_s = gyro_period;
  gyro_config.sigma_v = 1e-3 * std::sqrt(gyro_period);
  gyro_config.sigma_u = 1e-5;
  gyro_config.initial_bias_B = Eigen::Vector3d(2e-3, -1e-3, 3e-3);
  RateGyro gyro(gyro_config, derive_seed(7, 3));

  Inputs in;
  in.last_tick = last_tick;
  in.gyro_every = gyro_every;
  physics::Quat previous = x.q_BN;  // at the previous gyro sample
  for (std::uint64_t k = 0; k <= last_tick; ++k) {
    if (k > 0) {
      for (int i = 0; i < 10; ++i) {
        rk4.advance(kTick / 10.0);
      }
    }
    const physics::Quat q = physics::normalized(rk4.state().q_BN);
    const double t = static_cast<double>(k) * kTick;
    if (k % kVectorEvery == 0) {
      in.vectors[k] = {sun.measure(t, q), mag.measure(t, q)};
    }
    if (k > 0 && k % gyro_every == 0) {
      in.gyros[k] = gyro.measure(t, physics::log_map(previous.conjugate() * q) / gyro_period);
      previous = q;
    }
  }
  return in;
}

AsyncGyroEstimatorOptions options(std::uint64_t gyro_every = 1) {
  AsyncGyroEstimatorOptions o;
  o.tick_s = kTick;
  o.max_lag_s = 2.0;
  o.gyro_period_s = static_cast<double>(gyro_every) * kTick;
  return o;
}

/// The filter at tick 0: 1° off the truth, bias unknown (β̂₀ = 0).
AsyncGyroEstimator make_estimator(std::uint64_t gyro_every = 1) {
  GyroMekfState s0;
  s0.q_BN = physics::normalized(physics::quat_from_xyzw(0.2, -0.1, 0.4, 0.9)) *
            physics::exp_map(Eigen::Vector3d(0.01, -0.01, 0.01));
  s0.P.setZero();
  s0.P.topLeftCorner<3, 3>() = std::pow(0.02, 2) * Eigen::Matrix3d::Identity();
  s0.P.bottomRightCorner<3, 3>() = std::pow(0.01, 2) * Eigen::Matrix3d::Identity();
  GyroMekfOptions o;
  o.sigma_v = 1e-3 * std::sqrt(static_cast<double>(gyro_every) * kTick);
  o.sigma_u = 1e-5;
  return AsyncGyroEstimator(GyroMekf(s0, o), 0, options(gyro_every));
}

void expect_same_state(const GyroMekfState& a, const GyroMekfState& b, const std::string& where) {
  EXPECT_EQ(a.t_s, b.t_s) << where;
  EXPECT_EQ(a.q_BN.coeffs(), b.q_BN.coeffs()) << where;
  EXPECT_EQ(a.bias_B, b.bias_B) << where;
  EXPECT_EQ(a.P, b.P) << where;
}

void expect_same_estimate(const GyroEstimate& a, const GyroEstimate& b, std::uint64_t tick) {
  EXPECT_EQ(a.filter_time_s, b.filter_time_s) << "tick " << tick;
  EXPECT_EQ(a.q_BN.coeffs(), b.q_BN.coeffs()) << "tick " << tick;
  EXPECT_EQ(a.omega_BN_B, b.omega_BN_B) << "tick " << tick;
  EXPECT_EQ(a.bias_B, b.bias_B) << "tick " << tick;
  EXPECT_EQ(a.P, b.P) << "tick " << tick;
  EXPECT_EQ(a.is_prediction, b.is_prediction) << "tick " << tick;
}

/// Feeds every input of the ticks `from..to` in tick order (vectors, then the gyro, as the
/// estimator service does), skipping those `skip` names, and records the output of every tick.
/// skip(tick, sensor id): sensor id 0 is the gyro.
using Skip = std::function<bool(std::uint64_t tick, int sensor_id)>;
void feed_in_order(AsyncGyroEstimator& f, const Inputs& in, std::uint64_t from, std::uint64_t to, const Skip& skip,
                   std::map<std::uint64_t, GyroEstimate>& outputs) {
  for (std::uint64_t k = from; k <= to; ++k) {
    if (const auto v = in.vectors.find(k); v != in.vectors.end() && k > 0) {
      std::vector<VectorMeasurement> batch;
      for (const VectorMeasurement& m : v->second) {
        if (!skip || !skip(k, m.sensor_id)) {
          batch.push_back(m);
        }
      }
      f.submit(batch, k);
    }
    if (const auto g = in.gyros.find(k); g != in.gyros.end() && (!skip || !skip(k, 0))) {
      f.submit_gyro(k, g->second);
    }
    f.advance_to(k);
    const std::optional<GyroEstimate> e = f.output(k);
    ASSERT_TRUE(e.has_value()) << "tick " << k;
    outputs.insert_or_assign(k, *e);
  }
}

TEST(AsyncGyroEstimator, LateInputIsReplayedLikeInOrderProcessingTooLateInputDropped) {
  // The estimator service's schedule of events, without the service: a gyro sample 0.4 s late and
  // a magnetometer sample 0.9 s late (both replayed), a gyro sample 3.9 s late (beyond max_lag:
  // dropped). From the replay on, every estimate is that of in-order processing of the same
  // samples (without the dropped one), bit for bit.
  const Inputs in = make_inputs(300);
  const auto dropped = [](std::uint64_t k, int id) { return id == 0 && k == 100; };
  AsyncGyroEstimator reference = make_estimator();
  std::map<std::uint64_t, GyroEstimate> expected;
  feed_in_order(reference, in, 0, in.last_tick, dropped, expected);

  AsyncGyroEstimator late = make_estimator();
  std::map<std::uint64_t, GyroEstimate> got;
  const auto held = [](std::uint64_t k, int id) { return (id == 0 && (k == 55 || k == 100)) || (k == 50 && id == 2); };
  feed_in_order(late, in, 0, 59, held, got);
  EXPECT_NE(got.at(50).q_BN.coeffs(), expected.at(50).q_BN.coeffs()) << "tick 50 went out with the sun alone";
  late.submit_gyro(55, in.gyros.at(55));                     // replayed from tick 54
  late.submit(std::span(&in.vectors.at(50)[1], 1), 50);      // replayed from tick 49
  feed_in_order(late, in, 60, 139, held, got);
  late.submit_gyro(100, in.gyros.at(100));                   // 3.9 s late: dropped
  feed_in_order(late, in, 140, in.last_tick, held, got);

  const AsyncGyroCounters& c = late.counters();
  EXPECT_EQ(c.gyro_late_replayed, 1u);
  EXPECT_EQ(c.late_replayed, 1u);
  EXPECT_EQ(c.dropped_late, 1u);
  EXPECT_EQ(c.duplicates, 0u);
  EXPECT_EQ(c.filter_failures, 0u);
  EXPECT_EQ(c.gyro_used, reference.counters().gyro_used);
  EXPECT_EQ(c.measurements_used, reference.counters().measurements_used);
  EXPECT_EQ(c.updates, reference.counters().updates);
  for (std::uint64_t k = 60; k <= in.last_tick; ++k) {
    expect_same_estimate(got.at(k), expected.at(k), k);
  }
  expect_same_state(late.state(), reference.state(), "final state");
}

TEST(AsyncGyroEstimator, AnyArrivalOrderWithinTheLagReplaysToTheInOrderStateBitForBit) {
  // Every sample arrives 0–1.5 s after its tick (max_lag 2 s), in a random order within each
  // arrival tick, some twice; the caller's clock follows the arrival tick. A gyro every tick and
  // one every 3 ticks (a late sample then also replays the vector ticks inside its interval).
  for (const std::uint64_t gyro_every : {1u, 3u}) {
    const Inputs in = make_inputs(402, gyro_every);  // the gyro sample of tick 402 covers the batch of 400
    AsyncGyroEstimator reference = make_estimator(gyro_every);
    std::map<std::uint64_t, GyroEstimate> expected;
    feed_in_order(reference, in, 0, in.last_tick, {}, expected);
    ASSERT_EQ(reference.counters().updates, 40u);
    ASSERT_EQ(reference.nis().count, 40u);
    EXPECT_EQ(reference.nis().last_dof, 6u);

    for (std::uint64_t seed : {1u, 2u, 3u}) {
      RandomStream rng(seed);
      struct Arrival {
        std::uint64_t at;
        double order;
        std::uint64_t tick;
        int sensor_id;  // 0: the gyro
      };
      std::vector<Arrival> arrivals;
      const auto delay = [&] { return static_cast<std::uint64_t>(std::floor(16.0 * rng.uniform())); };
      for (const auto& [k, batch] : in.vectors) {
        if (k > 0) {
          for (const VectorMeasurement& m : batch) {
            arrivals.push_back({k + delay(), rng.uniform(), k, m.sensor_id});
          }
        }
      }
      for (const auto& [k, g] : in.gyros) {
        arrivals.push_back({k + delay(), rng.uniform(), k, 0});
        if (rng.uniform() < 0.05) {
          arrivals.push_back({k + delay(), rng.uniform(), k, 0});  // again: a duplicate
        }
      }
      std::sort(arrivals.begin(), arrivals.end(),
                [](const Arrival& a, const Arrival& b) { return std::tie(a.at, a.order) < std::tie(b.at, b.order); });
      AsyncGyroEstimator f = make_estimator(gyro_every);
      std::size_t next = 0;
      for (std::uint64_t clock = 0; next < arrivals.size(); ++clock) {
        for (; next < arrivals.size() && arrivals[next].at == clock; ++next) {
          const Arrival& a = arrivals[next];
          if (a.sensor_id == 0) {
            f.submit_gyro(a.tick, in.gyros.at(a.tick));
          } else {
            const std::vector<VectorMeasurement>& batch = in.vectors.at(a.tick);
            const auto m = std::find_if(batch.begin(), batch.end(),
                                        [&](const VectorMeasurement& x) { return x.sensor_id == a.sensor_id; });
            f.submit(std::span(&*m, 1), a.tick);
          }
        }
        f.advance_to(clock);
      }
      const std::string where = "gyro every " + std::to_string(gyro_every) + " ticks, seed " + std::to_string(seed);
      expect_same_state(f.state(), reference.state(), where);
      const std::optional<GyroEstimate> e = f.output(in.last_tick);
      ASSERT_TRUE(e.has_value());
      expect_same_estimate(*e, expected.at(in.last_tick), in.last_tick);
      EXPECT_EQ(f.nis().last, reference.nis().last) << where;
      const AsyncGyroCounters& c = f.counters();
      const std::size_t inputs = in.gyros.size() + 2 * (in.vectors.size() - 1);
      EXPECT_GT(4 * (c.late_replayed + c.gyro_late_replayed), inputs) << where << ": most input is late";
      EXPECT_GT(c.duplicates, 0u) << where;
      EXPECT_EQ(c.dropped_late, 0u) << where;
      EXPECT_EQ(c.gyro_used, reference.counters().gyro_used) << where;
      EXPECT_EQ(c.measurements_used, reference.counters().measurements_used) << where;
      EXPECT_EQ(c.updates, reference.counters().updates) << where;
    }
  }
}

TEST(AsyncGyroEstimator, DuplicatesAndInputAtOrBeforeTheStartAreIgnored) {
  const Inputs in = make_inputs(40);
  AsyncGyroEstimator reference = make_estimator();
  std::map<std::uint64_t, GyroEstimate> expected;
  feed_in_order(reference, in, 0, in.last_tick, {}, expected);

  AsyncGyroEstimator f = make_estimator();
  f.submit(in.vectors.at(0), 0);  // the start tick itself (the TRIAD pair): dropped
  f.submit({}, 5);                // empty: ignored
  for (std::uint64_t k = 1; k <= in.last_tick; ++k) {
    if (in.vectors.contains(k)) {
      f.submit(in.vectors.at(k), k);
      f.submit(in.vectors.at(k), k);  // the same (sensor, tick) twice
    }
    f.submit_gyro(k, in.gyros.at(k));
    f.submit_gyro(k, in.gyros.at(k));
    f.advance_to(k);
  }
  expect_same_state(f.state(), reference.state(), "final state");
  EXPECT_EQ(f.counters().dropped_late, 2u);
  EXPECT_EQ(f.counters().duplicates, 2u * 4u + in.last_tick);
  EXPECT_EQ(f.counters().updates, 4u);
  EXPECT_EQ(f.counters().measurements_used, 8u);
}

TEST(AsyncGyroEstimator, WaitsForTheCoveringGyroSampleAndGoesOnWithoutOneOnceBeyondTheLag) {
  const Inputs in = make_inputs(300);
  AsyncGyroEstimator f = make_estimator();
  // Vector batches alone: each waits for the gyro sample whose interval covers it ...
  for (std::uint64_t k = 10; k <= 100; k += kVectorEvery) {
    f.submit(in.vectors.at(k), k);
  }
  f.advance_to(10);
  EXPECT_EQ(f.counters().updates, 0u);
  EXPECT_EQ(f.current_tick(), 0u);
  // ... which comes with the gyro up to 10 s.
  for (std::uint64_t k = 1; k <= 100; ++k) {
    f.submit_gyro(k, in.gyros.at(k));
  }
  EXPECT_EQ(f.counters().updates, 10u);
  EXPECT_EQ(f.current_tick(), 100u);
  // Then the gyro stops and vectors go on up to 30 s: a gyro that stops cannot stall the filter.
  // Batches more than max_lag (2 s) behind the clock go on with the last rate held: every vector
  // tick up to 27 s (28 s is not yet older than 30 − 2 s).
  for (std::uint64_t k = 110; k <= 300; k += kVectorEvery) {
    f.submit(in.vectors.at(k), k);
  }
  f.advance_to(300);
  EXPECT_EQ(f.counters().updates, 27u);
  EXPECT_EQ(f.current_tick(), 270u);
  // The estimate at 29 s: a prediction from the last update (27 s), the last rate held.
  const std::optional<GyroEstimate> e = f.output(290);
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(e->is_prediction);
  EXPECT_EQ(e->filter_time_s, 270 * kTick);
  const std::optional<GyroEstimate> at_update = f.output(270);
  ASSERT_TRUE(at_update.has_value());
  EXPECT_FALSE(at_update->is_prediction);
  EXPECT_EQ(at_update->P, f.state().P);
}

TEST(AsyncGyroEstimator, RefusesBadOptions) {
  const GyroMekf start(GyroMekfState{}, GyroMekfOptions{});
  AsyncGyroEstimatorOptions o = options();
  o.tick_s = 0.0;
  EXPECT_THROW(AsyncGyroEstimator(start, 0, o), std::invalid_argument);
  o = options();
  o.max_lag_s = -1.0;
  EXPECT_THROW(AsyncGyroEstimator(start, 0, o), std::invalid_argument);
  o = options();
  o.gyro_period_s = std::nan("");
  EXPECT_THROW(AsyncGyroEstimator(start, 0, o), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::estimation
