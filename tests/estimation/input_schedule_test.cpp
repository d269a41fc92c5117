// InputSchedule: the per-tick known inputs and the segments of an interval, checked against the
// tick arithmetic by hand; and the prediction through segments against the same prediction held
// (one segment is the held prediction itself, bit for bit; segments chain as consecutive steps).
#include "estimation/input_schedule.hpp"

#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/vi_propagator.hpp"

namespace qvsim::estimation {
namespace {

KnownInputs inputs(double tau_x, double h_y, double rate_z) {
  KnownInputs u;
  u.tau_ext_B = Eigen::Vector3d(tau_x, 0.0, 0.0);
  u.h_wheels_B = Eigen::Vector3d(0.0, h_y, 0.0);
  u.h_wheels_rate_B = Eigen::Vector3d(0.0, 0.0, rate_z);
  return u;
}

TEST(InputSchedule, SplitsAnIntervalAtTheTicksItCrosses) {
  InputSchedule s(0.01);
  const std::vector<KnownInputs> u = {inputs(1, 2, 3), inputs(4, 5, 6), inputs(7, 8, 9)};
  s.assign(10, u);  // ticks 10, 11, 12: [0.10, 0.13)
  EXPECT_EQ(s.first_tick(), 10u);
  EXPECT_EQ(s.end_tick(), 13u);
  const std::vector<InputSegment> seg = s.segments(0.10, 0.12);
  ASSERT_EQ(seg.size(), 2u);
  EXPECT_DOUBLE_EQ(seg[0].t_end_s, 0.11);
  EXPECT_EQ(seg[0].inputs.tau_ext_B, u[0].tau_ext_B);
  EXPECT_EQ(seg[1].t_end_s, 0.12);  // the interval's own end, not a recomputed boundary
  EXPECT_EQ(seg[1].inputs.h_wheels_B, u[1].h_wheels_B);
  // From inside tick 11: the wheel momentum of that instant, along the tick's ramp.
  const std::vector<InputSegment> mid = s.segments(0.115, 0.13);
  ASSERT_EQ(mid.size(), 2u);
  EXPECT_NEAR(mid[0].inputs.h_wheels_B.z(), 6.0 * 0.005, 1e-15);
  EXPECT_EQ(mid[0].inputs.h_wheels_B.y(), 5.0);
  EXPECT_DOUBLE_EQ(mid[0].t_end_s, 0.12);
  EXPECT_EQ(mid[1].inputs.tau_ext_B, u[2].tau_ext_B);
  // A stamp a rounding away from a tick boundary is that boundary: no sliver segment.
  EXPECT_EQ(s.segments(0.10, 0.11 + 1e-13).size(), 1u);
  EXPECT_EQ(s.segments(0.10 + 1e-13, 0.11).size(), 1u);
  EXPECT_TRUE(s.segments(0.11, 0.11).empty());
}

TEST(InputSchedule, TicksOfOneHeldCommandAreOneSegment) {
  InputSchedule s(0.01);
  std::vector<KnownInputs> u;
  KnownInputs held = inputs(1e-3, 0.2, 0.05);
  for (int j = 0; j < 30; ++j) {  // ticks 0..29 hold one command; the wheel ramps along
    u.push_back(held);
    held.h_wheels_B.z() += 0.05 * 0.01;
  }
  u[20].h_wheels_rate_B.z() = 0.0;  // tick 20: a new command (the wheel stops)
  for (int j = 21; j < 30; ++j) {
    u[static_cast<std::size_t>(j)].h_wheels_rate_B.z() = 0.0;
    u[static_cast<std::size_t>(j)].h_wheels_B.z() = u[20].h_wheels_B.z();
  }
  s.assign(0, u);
  const std::vector<InputSegment> seg = s.segments(0.0, 0.3);
  ASSERT_EQ(seg.size(), 2u);
  EXPECT_DOUBLE_EQ(seg[0].t_end_s, 0.2);
  EXPECT_EQ(seg[0].inputs.h_wheels_B, u[0].h_wheels_B);
  EXPECT_EQ(seg[1].t_end_s, 0.3);
  EXPECT_EQ(seg[1].inputs.h_wheels_rate_B.z(), 0.0);
  // A momentum off the ramp (a wheel reaching its limit mid-command) splits the segment.
  u[10].h_wheels_B.z() += 1e-9;
  s.assign(0, u);
  EXPECT_EQ(s.segments(0.0, 0.3).size(), 4u);  // [0, 0.1), tick 10, [0.11, 0.2), [0.2, 0.3)
}

TEST(InputSchedule, HoldsTheLastTickWithItsRampAndRefusesForgottenTicks) {
  InputSchedule s(0.1);
  EXPECT_TRUE(s.at(5).is_zero());  // nothing set: zero inputs
  const std::vector<KnownInputs> u = {inputs(1, 2, 3), inputs(4, 5, 6)};
  s.assign(0, u);
  const KnownInputs held = s.at(4);  // tick 1 held three more ticks
  EXPECT_EQ(held.tau_ext_B, u[1].tau_ext_B);
  EXPECT_EQ(held.h_wheels_rate_B, u[1].h_wheels_rate_B);
  EXPECT_NEAR(held.h_wheels_B.z(), 6.0 * 0.3, 1e-15);
  s.forget_before(1);
  EXPECT_EQ(s.first_tick(), 1u);
  EXPECT_THROW((void)s.at(0), std::out_of_range);
  EXPECT_THROW((void)s.segments(0.05, 0.2), std::out_of_range);
  s.forget_before(10);  // the last tick set stays: it is what is held
  EXPECT_EQ(s.first_tick(), 1u);
}

TEST(InputSchedule, ReassignmentReplacesTheTailAndRefusesGapsAndBadInputs) {
  InputSchedule s(0.1);
  const std::vector<KnownInputs> a = {inputs(1, 0, 0), inputs(2, 0, 0), inputs(3, 0, 0)};
  s.assign(0, a);
  const std::vector<KnownInputs> b = {inputs(9, 0, 0)};
  s.assign(1, b);  // a late command from tick 1: ticks 2.. are dropped (held from 1)
  EXPECT_EQ(s.end_tick(), 2u);
  EXPECT_EQ(s.at(2).tau_ext_B.x(), 9.0);
  EXPECT_THROW(s.assign(5, b), std::invalid_argument);
  KnownInputs nan = inputs(1, 0, 0);
  nan.h_wheels_B.x() = std::numeric_limits<double>::quiet_NaN();
  const std::vector<KnownInputs> bad = {nan};
  EXPECT_THROW(s.assign(2, bad), std::invalid_argument);
  EXPECT_THROW((void)s.segments(0.2, 0.1), std::invalid_argument);
  EXPECT_THROW(InputSchedule(0.0), std::invalid_argument);
}

MekfState moving_state() {
  MekfState s;
  s.q_BN = physics::normalized(physics::quat_from_xyzw(0.1, -0.2, 0.3, 0.9));
  s.omega_BN_B = Eigen::Vector3d(0.02, -0.01, 0.03);
  s.P = 1e-4 * Matrix6d::Identity();
  return s;
}

TEST(InputSchedule, ThePredictionThroughSegmentsChainsTheHeldSteps) {
  const Eigen::Matrix3d J = Eigen::Vector3d(10.0, 12.0, 8.0).asDiagonal();
  const Mekf filter(std::make_unique<ViPropagator>(TorqueFreeModel(J), ViPropagatorOptions{0.1, 0.5}), moving_state());
  const KnownInputs u1 = inputs(0.01, 0.2, -0.03);
  KnownInputs u2 = inputs(-0.02, 0.0, 0.05);
  u2.h_wheels_B = u1.h_wheels_B + u1.h_wheels_rate_B * 0.3;
  // One segment: the held prediction, bit for bit.
  MekfState held, one;
  const std::vector<InputSegment> whole = {{0.3, u1}};
  ASSERT_EQ(filter.predicted(moving_state(), 0.3, u1, held), PredictStatus::ok);
  ASSERT_EQ(filter.predicted(moving_state(), whole, one), PredictStatus::ok);
  EXPECT_EQ(one.q_BN.coeffs(), held.q_BN.coeffs());
  EXPECT_EQ(one.P, held.P);
  // Two segments: the mean of the two held steps in a row, Φ = Φ₂Φ₁ and Q_d once for the whole
  // interval (so P = Φ₂(Φ₁P₀Φ₁ᵀ)Φ₂ᵀ + Q_d(0.5), i.e. the steps' P without their own Q_d).
  MekfOptions no_noise;
  no_noise.process_noise_psd = 0.0;
  const Mekf quiet(std::make_unique<ViPropagator>(TorqueFreeModel(J), ViPropagatorOptions{0.1, 0.5}), moving_state(),
                   no_noise);
  MekfState a, b, two;
  ASSERT_EQ(quiet.predicted(moving_state(), 0.3, u1, a), PredictStatus::ok);
  ASSERT_EQ(quiet.predicted(a, 0.5, u2, b), PredictStatus::ok);
  const std::vector<InputSegment> segments = {{0.3, u1}, {0.5, u2}};
  ASSERT_EQ(filter.predicted(moving_state(), segments, two), PredictStatus::ok);
  EXPECT_EQ(two.t_s, 0.5);
  EXPECT_EQ(two.q_BN.coeffs(), b.q_BN.coeffs());
  EXPECT_EQ(two.omega_BN_B, b.omega_BN_B);
  const Matrix6d expected = b.P + process_noise(filter.options().process_noise_psd, 0.5);
  EXPECT_LT((two.P - expected).norm(), 1e-14 * expected.norm());
  const std::vector<InputSegment> backwards = {{0.3, u1}, {0.2, u2}};
  EXPECT_THROW((void)filter.predicted(moving_state(), backwards, two), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::estimation
