// physics::unusable_state / unusable_step on every integrator: what a run must refuse (issue 15)
// and what it must let through.
#include "physics/result_guard.hpp"

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "physics/dormand_prince_integrator.hpp"
#include "physics/midpoint_integrator.hpp"
#include "physics/rk4_integrator.hpp"
#include "physics/variational_integrator.hpp"

namespace qvsim::physics {
namespace {

SpacecraftModel body() {
  SpacecraftModel m;
  m.inertia_B = Vector3d(1, 2, 3).asDiagonal();
  return m;
}

AttitudeState spinning(const Vector3d& omega, const Quat& q = Quat::Identity()) {
  AttitudeState s;
  s.q_BN = q;
  s.omega_BN_B = omega;
  return s;
}

std::vector<std::unique_ptr<Propagator>> every_integrator() {
  std::vector<std::unique_ptr<Propagator>> all;
  all.push_back(std::make_unique<VariationalIntegrator>(body()));
  all.push_back(std::make_unique<Rk4Integrator>(body()));
  all.push_back(std::make_unique<MidpointIntegrator>(body()));
  all.push_back(std::make_unique<DormandPrinceIntegrator>(body()));
  return all;
}

bool contains(const std::optional<std::string>& reason, const std::string& part) {
  return reason && reason->find(part) != std::string::npos;
}

TEST(ResultGuard, OrdinaryStatesAndStepsPass) {
  for (const std::unique_ptr<Propagator>& p : every_integrator()) {
    SCOPED_TRACE(std::string(p->name()));
    p->reset(spinning(Vector3d(0.3, -0.2, 0.1)));
    EXPECT_EQ(unusable_state(*p), std::nullopt);
    for (int k = 0; k < 100; ++k) {
      const AttitudeState before = p->state();
      const StepReport report = p->advance(0.2);
      ASSERT_EQ(unusable_step(before, *p, report), std::nullopt) << k;
    }
  }
}

TEST(ResultGuard, EachMethodStatesItsQuaternionNormTolerance) {
  // Round-off for the methods that keep |q| exactly, truncation for those that do not.
  EXPECT_EQ(VariationalIntegrator(body()).quaternion_norm_tolerance(), 1e-6);
  EXPECT_EQ(MidpointIntegrator(body()).quaternion_norm_tolerance(), 1e-6);
  EXPECT_EQ(Rk4Integrator(body()).quaternion_norm_tolerance(), 0.1);
  EXPECT_EQ(DormandPrinceIntegrator(body()).quaternion_norm_tolerance(), 0.1);
}

TEST(ResultGuard, AQuaternionOffUnitByMoreThanTheToleranceIsRefused) {
  // RK4 keeps q as given (it integrates four free components); the VI resumes a state as saved.
  Rk4Integrator rk4(body());
  rk4.reset(spinning(Vector3d(0.1, 0, 0), quat_from_xyzw(0, 0, 0, 1.09)));
  EXPECT_EQ(unusable_state(rk4), std::nullopt);
  rk4.reset(spinning(Vector3d(0.1, 0, 0), quat_from_xyzw(0, 0, 0, 1.11)));
  EXPECT_TRUE(contains(unusable_state(rk4), "rk4: |q| = 1.1100000000000001 has left 1 by more than the method's "
                                            "tolerance 0.1"));
  VariationalIntegrator vi(body());
  vi.resume(spinning(Vector3d(0.1, 0, 0), quat_from_xyzw(0, 0, 0, 1 + 1e-8)), VariationalIntegrator::Carry{});
  EXPECT_EQ(unusable_state(vi), std::nullopt);
  vi.resume(spinning(Vector3d(0.1, 0, 0), quat_from_xyzw(0, 0, 0, 1 + 1e-5)), VariationalIntegrator::Carry{});
  EXPECT_TRUE(contains(unusable_state(vi), "vi: |q| = "));
}

TEST(ResultGuard, FiniteRatesWithInfiniteEnergyAreRefused) {
  for (const std::unique_ptr<Propagator>& p : every_integrator()) {
    SCOPED_TRACE(std::string(p->name()));
    p->reset(spinning(Vector3d(1e154, 1e154, 1e154)));
    ASSERT_TRUE(p->state().omega_BN_B.allFinite());
    EXPECT_TRUE(contains(unusable_state(*p), "the kinetic energy is not finite (inf) at |omega| = 1.73e+154 rad/s"));
  }
}

TEST(ResultGuard, AFixedStepOfMoreThanNinetyDegreesIsRefused) {
  // h|ω| = 2 rad about a principal axis, for RK4 and the midpoint rule; 0.5 rad passes.
  Rk4Integrator rk4(body());
  MidpointIntegrator mid(body());
  for (Propagator* p : std::vector<Propagator*>{&rk4, &mid}) {
    SCOPED_TRACE(std::string(p->name()));
    p->reset(spinning(Vector3d(0, 0, 2)));
    AttitudeState before = p->state();
    StepReport report = p->advance(0.25);
    EXPECT_EQ(unusable_step(before, *p, report), std::nullopt);
    before = p->state();
    report = p->advance(1.0);
    EXPECT_TRUE(contains(unusable_step(before, *p, report), "a step of h*|omega| = 2 rad"));
  }
}

TEST(ResultGuard, TheMidpointRulesAliasedTurnIsStillRefused) {
  // At h|ω| = 10 the midpoint rule turns by 4 atan(2.5) = 272.8°, which between the attitudes
  // looks like 87.2°: the test is on h|ω|, not only on the turn.
  MidpointIntegrator mid(body());
  mid.reset(spinning(Vector3d(0, 0, 10)));
  const AttitudeState before = mid.state();
  const StepReport report = mid.advance(1.0);
  EXPECT_NEAR(angle_between(before.q_BN, mid.state().q_BN), 2 * std::numbers::pi - 4 * std::atan(2.5), 1e-9);
  EXPECT_TRUE(contains(unusable_step(before, mid, report), "midpoint: a step of h*|omega| = 10 rad that turned the "
                                                           "attitude by 87.2 deg"));
}

TEST(ResultGuard, SplitAndAdaptiveStepsAreNotJudgedByTheirLength) {
  // The VI splits a step past its fold into substeps it checks itself; RK45's advance is an output
  // interval over internal steps of its own choosing. Both cover 2 rad here and pass.
  VariationalIntegrator vi(body());
  vi.reset(spinning(Vector3d(0, 0, 2)));
  AttitudeState before = vi.state();
  StepReport report = vi.advance(1.0);
  ASSERT_GT(report.substeps, 1);
  EXPECT_EQ(unusable_step(before, vi, report), std::nullopt);
  DormandPrinceIntegrator rk45(body());
  rk45.reset(spinning(Vector3d(0, 0, 2)));
  before = rk45.state();
  report = rk45.advance(1.0);
  EXPECT_TRUE(rk45.adaptive());
  EXPECT_EQ(unusable_step(before, rk45, report), std::nullopt);
}

}  // namespace
}  // namespace qvsim::physics
