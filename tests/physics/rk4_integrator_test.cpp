#include "physics/rk4_integrator.hpp"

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

// vi_spec §10.4: I_D = 0.2, co-rotating damper start.
SpacecraftModel damped_body(double c) {
  SpacecraftModel m = free_body();
  m.damper = KaneDamper{0.2, c};
  return m;
}

AttitudeState start(bool with_damper = false) {
  AttitudeState s;
  s.omega_BN_B = kOmega0;
  if (with_damper) {
    s.omega_DN_B = kOmega0;
  }
  return s;
}

// Least-squares slope of log(err) against log(h).
double fitted_order(const std::vector<double>& h, const std::vector<double>& err) {
  const double n = static_cast<double>(h.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const double x = std::log(h[i]);
    const double y = std::log(err[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

AttitudeState run(const SpacecraftModel& model, const AttitudeState& s0, double h, int steps) {
  Rk4Integrator rk4(model);
  rk4.reset(s0);
  for (int i = 0; i < steps; ++i) {
    EXPECT_EQ(rk4.advance(h).rhs_evaluations, 4);
  }
  return rk4.state();
}

TEST(Rk4Integrator, OneStepOfPrincipalAxisSpinIsTheQuarticTaylorPolynomial) {
  // With constant ω = [0,0,w], q̇ = ½ q ⊗ [ω;0] is linear and acts on (q_w, q_z) like
  // multiplication by i w/2, so one RK4 step applies the quartic Taylor polynomial of exp(iθ),
  // θ = w h/2: from the identity, q₁ = [0, 0, θ − θ³/6, 1 − θ²/2 + θ⁴/24] (exact rotation: sin θ, cos θ).
  AttitudeState s;
  s.omega_BN_B = Vector3d(0.0, 0.0, 1.3);
  const double h = 0.25;
  const AttitudeState s1 = run(free_body(), s, h, 1);
  const double th = 0.5 * 1.3 * h;
  EXPECT_NEAR(s1.q_BN.z(), th - th * th * th / 6.0, 4e-16);
  EXPECT_NEAR(s1.q_BN.w(), 1.0 - th * th / 2.0 + th * th * th * th / 24.0, 4e-16);
  EXPECT_EQ(s1.q_BN.x(), 0.0);
  EXPECT_EQ(s1.q_BN.y(), 0.0);
  EXPECT_EQ(s1.omega_BN_B, s.omega_BN_B);
  EXPECT_DOUBLE_EQ(s1.t_s, h);
}

TEST(Rk4Integrator, FourthOrderOnTheFreeAsymmetricTop) {
  const testing::TorqueFreeTop top(kInertia, kOmega0);
  const double t_end = 10.0;
  const Quat q_ref = top.q_BN(t_end);
  const Vector3d w_ref = top.omega_B(t_end);
  std::vector<double> hs, errs;
  for (const double h : {0.2, 0.1, 0.05, 0.025}) {
    const AttitudeState s = run(free_body(), start(), h, static_cast<int>(std::lround(t_end / h)));
    EXPECT_NEAR(s.t_s, t_end, 1e-12);
    const double err = std::max((s.omega_BN_B - w_ref).lpNorm<Eigen::Infinity>(), angle_between(s.q_BN, q_ref));
    hs.push_back(h);
    errs.push_back(err);
  }
  EXPECT_NEAR(fitted_order(hs, errs), 4.0, 0.2);
  EXPECT_LT(errs.back(), 1e-8);
}

TEST(Rk4Integrator, FourthOrderWithTimeVaryingRotorMomentumAndTorque) {
  // vi_spec §10.2's forced gyrostat; the inputs are sampled at t, t + h/2, t + h.
  SpacecraftModel m = free_body();
  m.rotor_momentum_B.offset = Vector3d(0.1, -0.2, 0.3);
  m.rotor_momentum_B.amplitude = Vector3d(0.2, 0.1, -0.15);
  m.rotor_momentum_B.angular_frequency = Vector3d::Constant(0.5);
  m.torque_ext_B.amplitude = Vector3d(0.1, 0.1, -0.1);
  m.torque_ext_B.angular_frequency = Vector3d(0.5, 0.3, 0.7);
  m.torque_ext_B.phase = Vector3d(std::numbers::pi / 2, 0.0, std::numbers::pi / 2);  // cos, sin, −cos
  const double t_end = 10.0;
  testing::ReferenceIntegrator ref(m, 1e-3);
  ref.reset(start());
  ref.advance_to(t_end);
  std::vector<double> hs, errs;
  for (const double h : {0.2, 0.1, 0.05}) {
    const AttitudeState s = run(m, start(), h, static_cast<int>(std::lround(t_end / h)));
    hs.push_back(h);
    errs.push_back(std::max((s.omega_BN_B - ref.omega_B()).lpNorm<Eigen::Infinity>(), angle_between(s.q_BN, ref.q_BN())));
  }
  EXPECT_NEAR(fitted_order(hs, errs), 4.0, 0.2);
}

TEST(Rk4Integrator, StiffKaneDamperBlowsUpAtLargeStep) {
  // λ ≈ C (1/I_D + 1/I₁) = 600 s⁻¹ at C = 100: h λ = 180, far outside RK4's stability interval
  // (|hλ| ≲ 2.8), so the very first steps amplify the damper mode (vi_spec §10.4).
  const SpacecraftModel m = damped_body(100.0);
  Rk4Integrator rk4(m);
  rk4.reset(start(true));
  const double e0 = rk4.energy();
  int blow_up_step = -1;
  for (int k = 1; k <= 3 && blow_up_step < 0; ++k) {
    try {
      rk4.advance(0.3);
      if (!(rk4.energy() <= 10.0 * e0)) {
        blow_up_step = k;
      }
    } catch (const IntegrationError&) {
      blow_up_step = k;
    }
  }
  EXPECT_GT(blow_up_step, 0) << "RK4 at h = 0.3, C = 100 stayed bounded";

  // Continuing, the state overflows; the failing step throws and leaves the last finite state.
  bool threw = false;
  for (int k = 0; k < 100 && !threw; ++k) {
    const AttitudeState before = rk4.state();
    try {
      rk4.advance(0.3);
    } catch (const IntegrationError&) {
      threw = true;
      EXPECT_EQ(rk4.state().t_s, before.t_s);
      EXPECT_EQ(quat_to_xyzw(rk4.state().q_BN), quat_to_xyzw(before.q_BN));
      EXPECT_EQ(rk4.state().omega_BN_B, before.omega_BN_B);
      EXPECT_EQ(rk4.state().omega_DN_B, before.omega_DN_B);
      EXPECT_TRUE(rk4.state().omega_BN_B.allFinite());
    }
  }
  EXPECT_TRUE(threw);
}

TEST(Rk4Integrator, StiffKaneDamperIsStableInsideTheStabilityLimit) {
  // Same system, h λ = 0.004·600 = 2.4 < 2.8: bounded, dissipating, and on the reference.
  const SpacecraftModel m = damped_body(100.0);
  const double h = 0.004;
  const int steps = 2500;
  const AttitudeState s = run(m, start(true), h, steps);
  testing::ReferenceIntegrator ref(m, 1e-3);
  ref.reset(start(true));
  ref.advance_to(h * steps);
  AttitudeState s_ref;
  s_ref.omega_BN_B = ref.omega_B();
  s_ref.omega_DN_B = ref.omega_D_B();
  EXPECT_LT(kinetic_energy(m, s), kinetic_energy(m, start(true)));
  EXPECT_NEAR(kinetic_energy(m, s), kinetic_energy(m, s_ref), 1e-9);
}

TEST(Rk4Integrator, WeakDamperAtLargeStepReachesTheMajorAxisSpin) {
  // C = 0.1: h λ = 0.18, stable. Dissipation at constant |H| ends in rigid spin about the major
  // axis with the damper carried along: E∞ = |H|² / (2 (I₃ + I_D)).
  const SpacecraftModel m = damped_body(0.1);
  const double h_mag = angular_momentum_B(m, start(true)).norm();
  const double e_inf = h_mag * h_mag / (2.0 * (3.0 + 0.2));
  const AttitudeState s = run(m, start(true), 0.3, 1000);
  EXPECT_NEAR(kinetic_energy(m, s), e_inf, 1e-4);
}

TEST(Rk4Integrator, RejectsANonPositiveStep) {
  Rk4Integrator rk4(free_body());
  rk4.reset(start());
  EXPECT_THROW(rk4.advance(0.0), IntegrationError);
  EXPECT_THROW(rk4.advance(-0.1), IntegrationError);
  EXPECT_EQ(rk4.state().t_s, 0.0);
}

}  // namespace
}  // namespace qvsim::physics
