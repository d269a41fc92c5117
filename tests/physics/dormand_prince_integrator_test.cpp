#include "physics/dormand_prince_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "physics/support/reference_integrator.hpp"
#include "physics/support/torque_free_top.hpp"

namespace qvsim::physics {
namespace {

const Vector3d kInertia(1.0, 2.0, 3.0);
const Vector3d kOmega0(std::numbers::pi / 4, -std::numbers::pi / 5, std::numbers::pi / 6);  // vi_spec §10

SpacecraftModel free_body() {
  SpacecraftModel m;
  m.inertia_B = kInertia.asDiagonal();
  return m;
}

AttitudeState start() {
  AttitudeState s;
  s.omega_BN_B = kOmega0;
  return s;
}

DormandPrinceOptions tolerances(double tol) {
  DormandPrinceOptions o;
  o.relative_tolerance = tol;
  o.absolute_tolerance = tol;
  return o;
}

double error_vs_top(const AttitudeState& s, const testing::TorqueFreeTop& top) {
  return std::max((s.omega_BN_B - top.omega_B(s.t_s)).lpNorm<Eigen::Infinity>(), angle_between(s.q_BN, top.q_BN(s.t_s)));
}

bool same_state(const AttitudeState& a, const AttitudeState& b) {
  return a.t_s == b.t_s && quat_to_xyzw(a.q_BN) == quat_to_xyzw(b.q_BN) && a.omega_BN_B == b.omega_BN_B &&
         a.omega_DN_B == b.omega_DN_B;
}

TEST(DormandPrinceIntegrator, FifthOrderAndToleranceProportionalOnTheFreeTop) {
  // With error-per-step control h ∝ tol^(1/5) and the 5th-order solution kept, the global error
  // scales like tol and like (T/N)⁵ in the mean step.
  const testing::TorqueFreeTop top(kInertia, kOmega0);
  const double t_end = 10.0;
  std::vector<double> log_h, log_err;
  for (const double tol : {1e-7, 1e-8, 1e-9, 1e-10, 1e-11}) {
    DormandPrinceIntegrator dp(free_body(), tolerances(tol));
    dp.reset(start());
    dp.advance(t_end);
    const double err = error_vs_top(dp.state(), top);
    EXPECT_LT(err, 10.0 * tol) << "tol " << tol;
    log_h.push_back(std::log(t_end / static_cast<double>(dp.accepted_steps())));
    log_err.push_back(std::log(err));
  }
  const double n = static_cast<double>(log_h.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < log_h.size(); ++i) {
    sx += log_h[i];
    sy += log_err[i];
    sxx += log_h[i] * log_h[i];
    sxy += log_h[i] * log_err[i];
  }
  EXPECT_NEAR((n * sxy - sx * sy) / (n * sxx - sx * sx), 5.0, 0.5);
}

TEST(DormandPrinceIntegrator, DenseOutputIsAsAccurateAsTheSteps) {
  // At tol 1e-8 the steps are ≈ 0.12 s, so most outputs every 0.1 s fall inside a step and come
  // from the 4th-order continuous extension.
  const testing::TorqueFreeTop top(kInertia, kOmega0);
  const double tol = 1e-8;
  DormandPrinceIntegrator dp(free_body(), tolerances(tol));
  dp.reset(start());
  double max_err = 0.0;
  int outputs_inside_steps = 0;
  for (int k = 1; k <= 100; ++k) {
    const StepReport rep = dp.advance(0.1);
    outputs_inside_steps += rep.substeps == 0 ? 1 : 0;
    max_err = std::max(max_err, error_vs_top(dp.state(), top));
  }
  EXPECT_GT(outputs_inside_steps, 0);
  EXPECT_LT(dp.accepted_steps(), 100);
  EXPECT_LT(max_err, 10.0 * tol);
}

TEST(DormandPrinceIntegrator, ForcedPrincipalAxisSpinMatchesTheExactSolution) {
  // Spin about the major axis with an axial torque τ₃ = a sin(μt) and axial rotor momentum
  // ρ₃ = r + b sin(νt): ω × (Iω + ρ) = 0, so I₃ ω̇₃ = τ₃ − ρ̇₃ and, with q₀ = identity,
  //   ω₃(t) = w₀ + [a (1 − cos μt)/μ − b sin νt] / I₃,
  //   θ(t)  = w₀ t + [a (t − sin(μt)/μ)/μ − b (1 − cos νt)/ν] / I₃,   q = [0, 0, sin θ/2, cos θ/2].
  // The inputs are sampled at the stage times t + c_j h, which this checks.
  const double w0 = 0.7, a = 0.3, mu = 0.9, r = 0.2, b = 0.4, nu = 1.3, i3 = 3.0;
  SpacecraftModel m = free_body();
  m.torque_ext_B.amplitude = Vector3d(0.0, 0.0, a);
  m.torque_ext_B.angular_frequency = Vector3d(0.0, 0.0, mu);
  m.rotor_momentum_B.offset = Vector3d(0.0, 0.0, r);
  m.rotor_momentum_B.amplitude = Vector3d(0.0, 0.0, b);
  m.rotor_momentum_B.angular_frequency = Vector3d(0.0, 0.0, nu);
  AttitudeState s0;
  s0.omega_BN_B = Vector3d(0.0, 0.0, w0);
  const double tol = 1e-10;
  DormandPrinceIntegrator dp(m, tolerances(tol));
  dp.reset(s0);
  double max_err = 0.0;
  for (int k = 1; k <= 40; ++k) {
    dp.advance(0.5);
    const double t = dp.state().t_s;
    const double w3 = w0 + (a * (1.0 - std::cos(mu * t)) / mu - b * std::sin(nu * t)) / i3;
    const double th = w0 * t + (a * (t - std::sin(mu * t) / mu) / mu - b * (1.0 - std::cos(nu * t)) / nu) / i3;
    const Quat q_exact = quat_from_xyzw(0.0, 0.0, std::sin(th / 2), std::cos(th / 2));
    max_err = std::max({max_err, std::abs(dp.state().omega_BN_B.z() - w3), angle_between(dp.state().q_BN, q_exact)});
    EXPECT_EQ(dp.state().omega_BN_B.x(), 0.0);
    EXPECT_EQ(dp.state().omega_BN_B.y(), 0.0);
  }
  EXPECT_LT(max_err, 10.0 * tol);
}

TEST(DormandPrinceIntegrator, OutputIntervalDoesNotChangeTheStepSequence) {
  const double t_end = 20.0;
  struct Out final {
    AttitudeState state;
    long accepted, rejected, evaluations, reported_steps, reported_evaluations;
  };
  auto run = [&](double dt) {
    DormandPrinceIntegrator dp(free_body());
    dp.reset(start());
    Out o{};
    for (int k = 0; k < static_cast<int>(std::lround(t_end / dt)); ++k) {
      const StepReport rep = dp.advance(dt);
      o.reported_steps += rep.substeps;
      o.reported_evaluations += rep.rhs_evaluations;
    }
    o.state = dp.state();
    o.accepted = dp.accepted_steps();
    o.rejected = dp.rejected_steps();
    o.evaluations = dp.rhs_evaluations();
    return o;
  };
  const Out fine = run(0.1);
  const Out coarse = run(1.0);
  const Out single = run(t_end);
  for (const Out* o : {&fine, &single}) {
    EXPECT_EQ(o->accepted, coarse.accepted);
    EXPECT_EQ(o->rejected, coarse.rejected);
    EXPECT_EQ(o->evaluations, coarse.evaluations);
  }
  for (const Out* o : {&fine, &coarse, &single}) {
    EXPECT_EQ(o->reported_steps, o->accepted);
    EXPECT_EQ(o->reported_evaluations, o->evaluations);
    // FSAL: one evaluation to start, then 6 per attempted step.
    EXPECT_EQ(o->evaluations, 1 + 6 * (o->accepted + o->rejected));
  }
  EXPECT_GT(coarse.accepted, 5);
  // t = 20 exactly for dt = 1 and 20: the same interpolation of the same step.
  EXPECT_TRUE(same_state(coarse.state, single.state));
  // Summing 0.1 two hundred times misses 20 by a few ulps; the interpolant absorbs that.
  EXPECT_NEAR(fine.state.t_s, t_end, 1e-12);
  EXPECT_LT((fine.state.omega_BN_B - coarse.state.omega_BN_B).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LT(angle_between(fine.state.q_BN, coarse.state.q_BN), 1e-12);
}

TEST(DormandPrinceIntegrator, FirstStepFollowsOde45sRule) {
  // ode45: h₀ = 0.8 RelTol^(1/5) / ‖f₀ ./ max(|y₀|, AbsTol/RelTol)‖∞. Here the largest ratio is
  // |q̇_x| / 1e-3 = (π/8)/1e-3, so h₀ ≈ 5.1e-4 s: an output just before it needs one step, one
  // just after it two.
  const double h0 = 0.8 * std::pow(1e-3, 0.2) / ((std::numbers::pi / 8) / 1e-3);
  DormandPrinceIntegrator dp(free_body());
  dp.reset(start());
  EXPECT_EQ(dp.advance(0.99 * h0).substeps, 1);
  dp.reset(start());
  EXPECT_EQ(dp.advance(1.01 * h0).substeps, 2);
  EXPECT_EQ(dp.rejected_steps(), 0);
}

TEST(DormandPrinceIntegrator, DefaultTolerancesLetTheFreeBodyEnergyGrow) {
  // vi_spec §10.3: at RelTol 1e-3 the free body's energy is not conserved and grows with time
  // (the spec's scipy run, with an RMS norm, ends at 45.8 E₀ after 2e4 s); q drifts off unit norm.
  DormandPrinceIntegrator dp(free_body());
  dp.reset(start());
  const double e0 = dp.energy();
  std::vector<double> growth;
  for (const double t_check : {200.0, 2000.0, 20000.0}) {
    dp.advance(t_check - dp.state().t_s);
    growth.push_back(dp.energy() / e0 - 1.0);
  }
  EXPECT_GT(growth[0], 1e-3);
  EXPECT_GT(growth[1], 10.0 * growth[0]);
  EXPECT_GT(growth[2], 1.0);  // E more than doubled
  EXPECT_GT(std::abs(dp.state().q_BN.norm() - 1.0), 0.1);
}

TEST(DormandPrinceIntegrator, TightTolerancesKeepTheEnergy) {
  DormandPrinceIntegrator dp(free_body(), tolerances(1e-10));
  dp.reset(start());
  const double e0 = dp.energy();
  double max_err = 0.0;
  for (int k = 0; k < 100; ++k) {
    dp.advance(1.0);
    max_err = std::max(max_err, std::abs(dp.energy() - e0) / e0);
  }
  EXPECT_LT(max_err, 1e-8);
}

TEST(DormandPrinceIntegrator, StiffKaneDamperIsStabilityLimited) {
  // vi_spec §10.4, C = 100: the damper mode λ ≈ C (1/I_D + 1/I₁) = 600 s⁻¹ decays within a
  // fraction of a second, after which the step is held at the stability boundary of DOPRI5 on
  // the negative real axis, h λ ≈ 3.3, whatever the tolerance: N ≈ λ T / 3.3 steps.
  SpacecraftModel m = free_body();
  m.damper = KaneDamper{0.2, 100.0};
  AttitudeState s0 = start();
  s0.omega_DN_B = kOmega0;
  const double t_end = 300.0;
  DormandPrinceIntegrator dp(m);
  dp.reset(s0);
  dp.advance(t_end);
  const double n_stability = 600.0 * t_end / 3.3;
  EXPECT_GT(static_cast<double>(dp.accepted_steps()), 0.9 * n_stability);
  EXPECT_LT(static_cast<double>(dp.accepted_steps()), 1.1 * n_stability);

  testing::ReferenceIntegrator ref(m, 1e-3);
  ref.reset(s0);
  ref.advance_to(t_end);
  AttitudeState s_ref;
  s_ref.omega_BN_B = ref.omega_B();
  s_ref.omega_DN_B = ref.omega_D_B();
  EXPECT_NEAR(dp.energy(), kinetic_energy(m, s_ref), 1e-5);
}

TEST(DormandPrinceIntegrator, FailedAdvanceLeavesStateAndNodeUnchanged) {
  DormandPrinceOptions o;
  o.max_steps = 5;
  DormandPrinceIntegrator dp(free_body(), o);
  dp.reset(start());
  EXPECT_THROW(dp.advance(100.0), IntegrationError);
  EXPECT_TRUE(same_state(dp.state(), start()));
  EXPECT_EQ(dp.accepted_steps(), 0);
  EXPECT_EQ(dp.rhs_evaluations(), 0);
  // The next advance starts from the untouched node, exactly like a fresh integrator.
  DormandPrinceIntegrator fresh(free_body(), o);
  fresh.reset(start());
  dp.advance(1e-3);
  fresh.advance(1e-3);
  EXPECT_TRUE(same_state(dp.state(), fresh.state()));
  EXPECT_THROW(dp.advance(0.0), IntegrationError);
}

}  // namespace
}  // namespace qvsim::physics
