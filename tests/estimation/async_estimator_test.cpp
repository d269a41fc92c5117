#include "estimation/async_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/random_stream.hpp"
#include "estimation/rk4_propagator.hpp"
#include "estimation/vector_sensor.hpp"
#include "estimation/vi_propagator.hpp"
#include "physics/rk4_integrator.hpp"

namespace qvsim::estimation {
namespace {

const Eigen::Matrix3d kInertia = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
const Eigen::Vector3d kOmega0 = Eigen::Vector3d(4.0, -5.0, 6.0) * (std::numbers::pi / 180.0);
constexpr double kPeriod = 1.0;
constexpr int kSamples = 40;

// Sun and magnetometer packets at t = 1, 2, …, 40 s of the Fig. 9 truth, in key order.
std::vector<VectorMeasurement> packets() {
  physics::SpacecraftModel body;
  body.inertia_B = kInertia;
  physics::Rk4Integrator truth(body);
  physics::AttitudeState x;
  x.omega_BN_B = kOmega0;
  truth.reset(x);
  VectorSensorConfig c;
  c.sigma = 0.01;
  VectorSensor sun(c, 1);
  c.sensor_id = 1;
  c.reference_N = Eigen::Vector3d(0.5, 0.5, std::sqrt(0.5));
  VectorSensor mag(c, 2);
  std::vector<VectorMeasurement> out;
  for (int k = 1; k <= kSamples; ++k) {
    for (int i = 0; i < 100; ++i) {
      truth.advance(kPeriod / 100);
    }
    const physics::Quat q = physics::normalized(truth.state().q_BN);
    out.push_back(sun.measure(k * kPeriod, q));
    out.push_back(mag.measure(k * kPeriod, q));
  }
  return out;
}

MekfState initial_state() {
  MekfState s;
  s.q_BN = physics::exp_map(Eigen::Vector3d(0.01, -0.01, 0.005));
  s.omega_BN_B = kOmega0 + Eigen::Vector3d(1e-3, -2e-3, 1e-3);
  s.P.setZero();
  s.P.topLeftCorner<3, 3>() = std::pow(0.02, 2) * Eigen::Matrix3d::Identity();
  s.P.bottomRightCorner<3, 3>() = std::pow(0.01, 2) * Eigen::Matrix3d::Identity();
  return s;
}

enum class Kind { rk4, vi };

std::unique_ptr<ErrorStatePropagator> propagator(Kind kind) {
  if (kind == Kind::rk4) {
    return std::make_unique<Rk4Propagator>(TorqueFreeModel(kInertia), Rk4PropagatorOptions{0.1, Rk4Transition::variational});
  }
  return std::make_unique<ViPropagator>(TorqueFreeModel(kInertia), ViPropagatorOptions{0.1, 0.5});
}

AsyncEstimator estimator(Kind kind, double max_lag = 2.5) {
  AsyncEstimatorOptions options;
  options.max_lag_s = max_lag;
  return AsyncEstimator(Mekf(propagator(kind), initial_state()), options);
}

void expect_identical(const MekfState& a, const MekfState& b) {
  EXPECT_EQ(a.t_s, b.t_s);
  EXPECT_EQ(a.q_BN.coeffs(), b.q_BN.coeffs());
  EXPECT_EQ(a.omega_BN_B, b.omega_BN_B);
  EXPECT_EQ(a.P, b.P);
}

class AsyncEstimatorTest : public ::testing::TestWithParam<Kind> {};

TEST_P(AsyncEstimatorTest, InOrderIsThePlainFilterWithOneBatchPerStamp) {
  const std::vector<VectorMeasurement> z = packets();
  AsyncEstimator async = estimator(GetParam());
  for (const VectorMeasurement& m : z) {
    const SubmitResult r = async.submit(m);
    // The second vector of a stamp joins the first one's batch: a rollback of one checkpoint.
    EXPECT_EQ(r, m.sensor_id == 0 ? SubmitResult::applied : SubmitResult::replayed);
  }
  // Reference: the filter driven by hand, predict + one batch update of both vectors per stamp.
  Mekf direct(propagator(GetParam()), initial_state());
  for (std::size_t i = 0; i < z.size(); i += 2) {
    ASSERT_EQ(direct.predict_to(z[i].t_s), PredictStatus::ok);
    const std::vector<VectorMeasurement> batch = {z[i], z[i + 1]};
    ASSERT_EQ(direct.update(batch), UpdateStatus::applied);
  }
  expect_identical(async.state(), direct.state());
  EXPECT_EQ(async.counters().dropped_late, 0u);
  EXPECT_EQ(async.counters().filter_failures, 0u);
}

TEST_P(AsyncEstimatorTest, LateMeasurementsWithinMaxLagGiveTheInOrderResultExactly) {
  const std::vector<VectorMeasurement> z = packets();
  AsyncEstimator in_order = estimator(GetParam());
  for (const VectorMeasurement& m : z) {
    in_order.submit(m);
  }
  // Arrival = stamp + a random delay of up to 2 s (< max_lag = 2.5 s), packets sorted by arrival.
  RandomStream rng(77);
  std::vector<std::pair<double, VectorMeasurement>> arrivals;
  for (const VectorMeasurement& m : z) {
    arrivals.emplace_back(m.t_s + 2.0 * rng.uniform(), m);
  }
  std::sort(arrivals.begin(), arrivals.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  AsyncEstimator shuffled = estimator(GetParam());
  for (const auto& [arrival, m] : arrivals) {
    const SubmitResult r = shuffled.submit(m, arrival);
    EXPECT_TRUE(r == SubmitResult::applied || r == SubmitResult::replayed);
  }
  expect_identical(shuffled.state(), in_order.state());
  EXPECT_GT(shuffled.counters().replayed, in_order.counters().replayed);
  EXPECT_EQ(shuffled.counters().applied + shuffled.counters().replayed, z.size());
  EXPECT_EQ(shuffled.counters().dropped_late, 0u);
}

TEST_P(AsyncEstimatorTest, TooLateIsDroppedAndCountedWithoutEffect) {
  const std::vector<VectorMeasurement> z = packets();
  AsyncEstimator reference = estimator(GetParam());
  AsyncEstimator with_late = estimator(GetParam());
  std::vector<VectorMeasurement> held;  // the packets of t = 5 s, delivered 3 s late
  for (const VectorMeasurement& m : z) {
    reference.submit(m);
    if (m.t_s == 5.0) {
      held.push_back(m);
      continue;
    }
    with_late.submit(m);
    if (m.t_s == 8.0 && m.sensor_id == 1) {
      for (const VectorMeasurement& late : held) {
        EXPECT_EQ(with_late.submit(late), SubmitResult::dropped_late);
      }
    }
  }
  EXPECT_EQ(with_late.counters().dropped_late, 2u);
  // Dropping changed the filter's input, not its arithmetic: same as never sending them.
  AsyncEstimator without = estimator(GetParam());
  for (const VectorMeasurement& m : z) {
    if (m.t_s != 5.0) {
      without.submit(m);
    }
  }
  expect_identical(with_late.state(), without.state());
  EXPECT_NE(with_late.state().P, reference.state().P);
}

TEST_P(AsyncEstimatorTest, DuplicatesAreIgnored) {
  const std::vector<VectorMeasurement> z = packets();
  AsyncEstimator once = estimator(GetParam());
  AsyncEstimator twice = estimator(GetParam());
  for (std::size_t i = 0; i < z.size(); ++i) {
    once.submit(z[i]);
    twice.submit(z[i]);
    EXPECT_EQ(twice.submit(z[i]), SubmitResult::duplicate);         // at once
    if (i >= 2) {
      EXPECT_EQ(twice.submit(z[i - 2]), SubmitResult::duplicate);   // a stamp back
    }
  }
  expect_identical(twice.state(), once.state());
  EXPECT_EQ(twice.counters().duplicates, 2 * z.size() - 2);
}

TEST_P(AsyncEstimatorTest, PredictOnlyOutputsNeverChangeTheFilter) {
  const std::vector<VectorMeasurement> z = packets();
  AsyncEstimator with_outputs = estimator(GetParam());
  AsyncEstimator plain = estimator(GetParam());
  MekfState out;
  for (const VectorMeasurement& m : z) {
    plain.submit(m);
    with_outputs.submit(m);
    // 10 Hz telemetry, also at ticks before the latest stamp (answered from a checkpoint).
    for (double t = m.t_s - 1.0; t < m.t_s + 1.0; t += 0.1) {
      if (t >= 0.0) {
        ASSERT_EQ(with_outputs.predict_at(t, out), PredictStatus::ok);
        EXPECT_EQ(out.t_s, t);
      }
    }
  }
  expect_identical(with_outputs.state(), plain.state());
  // A prediction is the filter's own prediction from the latest posterior.
  Mekf reference(propagator(GetParam()), plain.state());
  ASSERT_EQ(reference.predict_to(plain.state().t_s + 0.37), PredictStatus::ok);
  ASSERT_EQ(plain.predict_at(plain.state().t_s + 0.37, out), PredictStatus::ok);
  expect_identical(out, reference.state());
}

INSTANTIATE_TEST_SUITE_P(Propagators, AsyncEstimatorTest, ::testing::Values(Kind::rk4, Kind::vi));

TEST(AsyncEstimator, RejectsFutureAndInvalidPackets) {
  const std::vector<VectorMeasurement> z = packets();
  AsyncEstimator async = estimator(Kind::rk4);
  EXPECT_EQ(async.submit(z[0], z[0].t_s - 0.2), SubmitResult::rejected_future);  // 0.2 s ahead > 0.1 s
  EXPECT_EQ(async.submit(z[0], z[0].t_s - 0.05), SubmitResult::applied);
  VectorMeasurement bad = z[2];
  bad.sigma = 0.0;
  EXPECT_EQ(async.submit(bad), SubmitResult::rejected_invalid);
  bad = z[2];
  bad.b_B.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(async.submit(bad), SubmitResult::rejected_invalid);
  EXPECT_EQ(async.counters().rejected_future, 1u);
  EXPECT_EQ(async.counters().rejected_invalid, 2u);
  // A packet at the initial state's own time cannot be inserted before it.
  VectorMeasurement at_start = z[0];
  at_start.t_s = 0.0;
  EXPECT_EQ(async.submit(at_start), SubmitResult::dropped_late);
}

TEST(AsyncEstimator, KeepsOnlyTheCheckpointsMaxLagNeeds) {
  const std::vector<VectorMeasurement> z = packets();
  AsyncEstimator async = estimator(Kind::rk4, 2.5);
  for (const VectorMeasurement& m : z) {
    async.submit(m);
  }
  // Stamps 1 s apart and 2.5 s of lag: the base plus the checkpoints at t_f − 2, t_f − 1, t_f.
  EXPECT_EQ(async.checkpoint_count(), 4u);
  MekfState out;
  EXPECT_THROW(async.predict_at(async.state().t_s - 10.0, out), std::out_of_range);
}

// Known inputs per 0.1 s tick (a wheel ramp and a torque that change every tick): a command that
// arrives after the measurements it affects replays them, and the result is bit for bit the one
// with that command known from the start; one older than the oldest checkpoint cannot change it.
constexpr double kInputTick = 0.1;

// In key order the second packet of a stamp joins its batch (replayed); both are taken.
bool accepted(SubmitResult r) { return r == SubmitResult::applied || r == SubmitResult::replayed; }

std::vector<KnownInputs> tick_inputs(std::uint64_t first, std::size_t n, double scale) {
  std::vector<KnownInputs> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(first + i) * kInputTick;
    KnownInputs u;
    u.tau_ext_B = scale * Eigen::Vector3d(1e-3 * std::sin(t), -2e-3, 5e-4);
    u.h_wheels_rate_B = scale * Eigen::Vector3d(0.0, 1e-3, -1e-3 * std::cos(t));
    u.h_wheels_B = scale * Eigen::Vector3d(0.0, 1e-3 * t, -1e-3 * std::sin(t));
    out.push_back(u);
  }
  return out;
}

AsyncEstimator known_input_estimator(double max_lag = 2.5) {
  AsyncEstimatorOptions options;
  options.max_lag_s = max_lag;
  return AsyncEstimator(Mekf(propagator(Kind::vi), initial_state()), options, InputSchedule(kInputTick));
}

TEST(AsyncEstimator, ALateCommandReplaysToTheResultOfKnowingItFromTheStart) {
  const std::vector<VectorMeasurement> z = packets();
  const std::size_t ticks = kSamples * 10 + 1;
  // Reference: every tick's inputs known before the first measurement.
  AsyncEstimator reference = known_input_estimator();
  std::vector<KnownInputs> u = tick_inputs(0, ticks, 1.0);
  const std::vector<KnownInputs> late = tick_inputs(95, ticks - 95, -0.5);  // from t = 9.5 s on
  std::copy(late.begin(), late.end(), u.begin() + 95);
  EXPECT_EQ(reference.set_inputs(0, u), SubmitResult::applied);
  for (const VectorMeasurement& m : z) {
    ASSERT_TRUE(accepted(reference.submit(m)));
  }
  // Late: the first inputs known in time, the change from tick 95 only after the 11 s batch.
  AsyncEstimator async = known_input_estimator();
  const std::vector<KnownInputs> early = tick_inputs(0, ticks, 1.0);
  ASSERT_EQ(async.set_inputs(0, early), SubmitResult::applied);
  std::size_t i = 0;
  for (; z[i].t_s <= 11.0; ++i) {
    ASSERT_TRUE(accepted(async.submit(z[i])));
  }
  EXPECT_EQ(async.set_inputs(95, late), SubmitResult::replayed);
  EXPECT_EQ(async.counters().input_replays, 1u);
  EXPECT_EQ(async.set_inputs(95, late), SubmitResult::applied);  // the same again changes nothing
  EXPECT_EQ(async.counters().input_replays, 1u);
  for (; i < z.size(); ++i) {
    ASSERT_TRUE(accepted(async.submit(z[i])));
  }
  expect_identical(async.state(), reference.state());
  // The inputs matter: without the change the state differs.
  AsyncEstimator unchanged = known_input_estimator();
  ASSERT_EQ(unchanged.set_inputs(0, early), SubmitResult::applied);
  for (const VectorMeasurement& m : z) {
    ASSERT_TRUE(accepted(unchanged.submit(m)));
  }
  EXPECT_GT((unchanged.state().omega_BN_B - reference.state().omega_BN_B).norm(), 1e-6);
}

TEST(AsyncEstimator, AnInputChangeBeforeTheOldestCheckpointIsCountedAndReplaysFromIt) {
  const std::vector<VectorMeasurement> z = packets();
  AsyncEstimator async = known_input_estimator(2.5);
  ASSERT_EQ(async.set_inputs(0, tick_inputs(0, 201, 1.0)), SubmitResult::applied);
  for (const VectorMeasurement& m : z) {
    if (m.t_s <= 20.0) {
      ASSERT_TRUE(accepted(async.submit(m)));
    }
  }
  const MekfState before = async.state();
  ASSERT_GT(async.inputs()->first_tick(), 50u);  // the schedule forgets with the checkpoints
  const std::uint64_t first = async.inputs()->first_tick();
  EXPECT_EQ(async.set_inputs(first - 5, tick_inputs(first - 5, 206 - first, -1.0)), SubmitResult::dropped_late);
  EXPECT_EQ(async.counters().inputs_too_late, 1u);
  EXPECT_EQ(async.inputs()->first_tick(), first);
  EXPECT_EQ(async.inputs()->at(first).tau_ext_B, tick_inputs(first, 1, -1.0)[0].tau_ext_B);
  EXPECT_NE(async.state().omega_BN_B, before.omega_BN_B);  // the batches after the base did replay
  EXPECT_EQ(async.set_inputs(0, tick_inputs(0, 3, 1.0)), SubmitResult::dropped_late);  // all forgotten
  EXPECT_EQ(async.counters().inputs_too_late, 2u);
  AsyncEstimator without = estimator(Kind::vi);
  EXPECT_THROW((void)without.set_inputs(0, tick_inputs(0, 1, 1.0)), std::logic_error);
}

TEST(AsyncEstimator, ZeroKnownInputsAreTheTorqueFreeFilterExactly) {
  const std::vector<VectorMeasurement> z = packets();
  AsyncEstimator free = estimator(Kind::vi);
  AsyncEstimator known = known_input_estimator();
  ASSERT_EQ(known.set_inputs(0, std::vector<KnownInputs>(401)), SubmitResult::applied);
  for (const VectorMeasurement& m : z) {
    ASSERT_TRUE(accepted(free.submit(m)));
    ASSERT_TRUE(accepted(known.submit(m)));
  }
  // Per-tick segments chain 10 VI steps of 0.1 s where the torque-free filter takes 10 substeps
  // of the same 0.1 s: the same mean; Φ chained in the same order.
  EXPECT_LT(physics::angle_between(free.state().q_BN, known.state().q_BN), 1e-12);
  EXPECT_LT((free.state().omega_BN_B - known.state().omega_BN_B).norm(), 1e-14);
  EXPECT_LT((free.state().P - known.state().P).norm(), 1e-12 * free.state().P.norm());
}

}  // namespace
}  // namespace qvsim::estimation
