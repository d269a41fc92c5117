#include "estimation/vi_propagator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <limits>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>

#include "error_state_fd.hpp"
#include "physics/propagator.hpp"
#include "physics/rk4_integrator.hpp"
#include "physics/variational_integrator.hpp"

namespace qvsim::estimation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
const Eigen::Matrix3d kInertia = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
const Eigen::Vector3d kOmega0 = Eigen::Vector3d(4.0, -5.0, 6.0) * (std::numbers::pi / 180.0);  // mekf_spec §2
const ViPropagatorOptions kSingleStep{kInf, kInf};                                 // VI-1
const ViPropagatorOptions kSubsteps{0.1, 0.5};                                     // VI-s

testing::MeanMap map_of(ErrorStatePropagator& prop, double dt) {
  return [&prop, dt](const physics::Quat& q, const Eigen::Vector3d& w) {
    const Prediction p = prop.propagate(q, w, dt);
    return std::make_pair(p.q_BN, p.omega_BN_B);
  };
}

testing::MeanMap exact_flow(double dt) {
  return [dt](const physics::Quat& q, const Eigen::Vector3d& w) {
    return testing::reference_flow(kInertia, q, w, dt, 1e-3);
  };
}

TEST(ViPropagator, TransitionMatrixMatchesFiniteDifferencesOfTheViMap) {
  // mekf_spec §6.2: exact for the VI map, FD-checked to ≤ 4e-9 for h = 0.1…7 s.
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.3, -0.2, 0.1, 0.9));
  const struct {
    double dt;
    ViPropagatorOptions options;
  } cases[] = {{0.1, kSingleStep}, {1.0, kSingleStep}, {5.0, kSingleStep}, {7.0, kSingleStep},
               {1.0, kSubsteps},   {20.0, kSubsteps}};
  for (const auto& c : cases) {
    ViPropagator prop(TorqueFreeModel(kInertia), c.options);
    const Matrix6d Phi = prop.propagate(q, kOmega0, c.dt).Phi;
    const Matrix6d fd = testing::finite_difference_transition(map_of(prop, c.dt), q, kOmega0, 1e-6);
    EXPECT_LT(testing::relative_frobenius(Phi, fd), 1e-7) << "dt " << c.dt;
  }
}

TEST(ViPropagator, SingleStepIsSplitOnlyWhereNewtonFails) {
  // h_crit ≈ 7.37 s for this state (mekf_spec §6.2): VI-1 takes 2 steps at Δt = 10 s, 4 at 20 s,
  // and its chained Φ is still the exact derivative of what it did.
  const physics::Quat q = physics::Quat::Identity();
  ViPropagator prop(TorqueFreeModel(kInertia), kSingleStep);
  EXPECT_EQ(prop.propagate(q, kOmega0, 5.0).substeps, 1);
  EXPECT_EQ(prop.propagate(q, kOmega0, 20.0).substeps, 4);
  const Prediction p = prop.propagate(q, kOmega0, 10.0);
  EXPECT_EQ(p.substeps, 2);
  const Matrix6d fd = testing::finite_difference_transition(map_of(prop, 10.0), q, kOmega0, 1e-6);
  EXPECT_LT(testing::relative_frobenius(p.Phi, fd), 1e-7);
}

TEST(ViPropagator, RotationGuardBoundsTheStep) {
  // |ω| = 20 rad/s: the 0.5 rad guard asks for h ≤ 0.025 s, i.e. 40 substeps over 1 s.
  ViPropagator prop(TorqueFreeModel(kInertia), kSubsteps);
  const Eigen::Vector3d fast = Eigen::Vector3d(12.0, 0.0, 16.0);
  EXPECT_EQ(prop.propagate(physics::Quat::Identity(), fast, 1.0).substeps, 40);
  EXPECT_EQ(prop.propagate(physics::Quat::Identity(), kOmega0, 1.0).substeps, 10);
}

TEST(ViPropagator, MeanAndMatrixAccuracyAgainstTheExactFlow) {
  // mekf_spec §6.2 (independent numpy reference, from (q₀, ω₀)): VI one-step attitude error
  // 3.1e-5° / 0.032° at h = 0.1 / 1 s (third-order local error), Φ relative error 5.0e-6 / 4.2e-3.
  const physics::Quat q = physics::Quat::Identity();
  ViPropagator prop(TorqueFreeModel(kInertia), kSingleStep);
  const struct {
    double h, attitude_lo_deg, attitude_hi_deg, phi_lo, phi_hi;
  } cases[] = {{0.1, 2.5e-5, 3.7e-5, 4e-6, 6e-6}, {1.0, 0.026, 0.038, 3.4e-3, 5e-3}};
  for (const auto& c : cases) {
    const Prediction p = prop.propagate(q, kOmega0, c.h);
    const double e = physics::angle_between(p.q_BN, exact_flow(c.h)(q, kOmega0).first) * kRadToDeg;
    EXPECT_GT(e, c.attitude_lo_deg) << "h " << c.h;
    EXPECT_LT(e, c.attitude_hi_deg) << "h " << c.h;
    const double ephi =
        testing::relative_frobenius(p.Phi, testing::finite_difference_transition(exact_flow(c.h), q, kOmega0, 1e-6));
    EXPECT_GT(ephi, c.phi_lo) << "h " << c.h;
    EXPECT_LT(ephi, c.phi_hi) << "h " << c.h;
  }
}

TEST(ViPropagator, ConservesInertialMomentumAndEnergy) {
  ViPropagator prop(TorqueFreeModel(kInertia), kSubsteps);
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.1, 0.2, 0.3, 0.9));
  const Prediction p = prop.propagate(q, kOmega0, 400.0);
  const Eigen::Vector3d h0 = physics::dcm(q) * kInertia * kOmega0;
  const Eigen::Vector3d h1 = physics::dcm(p.q_BN) * kInertia * p.omega_BN_B;
  // 4000 steps: exact up to accumulated round-off (RK4 at this step drifts by ~1e-9).
  EXPECT_LT((h1 - h0).norm(), 1e-12 * h0.norm());
  const double e0 = kOmega0.dot(kInertia * kOmega0);
  EXPECT_NEAR(p.omega_BN_B.dot(kInertia * p.omega_BN_B), e0, 1e-12 * e0);
}

TEST(ViPropagator, ReportsAStepItCannotTake) {
  // 1000 rad/s over 1 s: even 2⁸ subdivisions leave h|ω| ≈ 3.9, past the fold.
  ViPropagator prop(TorqueFreeModel(kInertia), kSingleStep);
  EXPECT_THROW(prop.propagate(physics::Quat::Identity(), Eigen::Vector3d(600.0, 0.0, 800.0), 1.0),
               physics::IntegrationError);
}

TEST(ViPropagator, RepeatedCallsGiveTheSameBits) {
  ViPropagator prop(TorqueFreeModel(kInertia), kSubsteps);
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.1, 0.2, 0.3, 0.9));
  const Prediction a = prop.propagate(q, kOmega0, 2.3);
  prop.propagate(q, 2.0 * kOmega0, 0.7);  // a different call in between must leave no trace
  const Prediction b = prop.propagate(q, kOmega0, 2.3);
  EXPECT_EQ(a.q_BN.coeffs(), b.q_BN.coeffs());
  EXPECT_EQ(a.omega_BN_B, b.omega_BN_B);
  EXPECT_EQ(a.Phi, b.Phi);
}

// Known inputs (issue 15): a slew-sized commanded torque and wheel momentum with a motor torque,
// for the inertia of the Fig. 9 body.
KnownInputs slew_inputs() {
  KnownInputs u;
  u.tau_ext_B = Eigen::Vector3d(2e-3, -1e-3, 1.5e-3);
  u.h_wheels_B = Eigen::Vector3d(0.05, 0.02, -0.04);
  u.h_wheels_rate_B = Eigen::Vector3d(-1e-3, 2e-3, 5e-4);
  return u;
}

testing::MeanMap known_map_of(ErrorStatePropagator& prop, double dt, const KnownInputs& u) {
  return [&prop, dt, u](const physics::Quat& q, const Eigen::Vector3d& w) {
    const Prediction p = prop.propagate_known(q, w, dt, u);
    return std::make_pair(p.q_BN, p.omega_BN_B);
  };
}

TEST(ViPropagator, KnownInputTransitionMatchesCentralDifferencesOfTheSameStep) {
  // Φ with τ and ρ(t) (vi_propagator.hpp derivation) against central differences of the very map
  // it linearises, at several states, single steps and substeps, ρ̇ = 0 and ≠ 0.
  const struct {
    physics::Quat q;
    Eigen::Vector3d w;
  } states[] = {{physics::normalized(physics::quat_from_xyzw(0.3, -0.2, 0.1, 0.9)), kOmega0},
                {physics::Quat::Identity(), Eigen::Vector3d(0.2, -0.05, 0.1)},
                {physics::normalized(physics::quat_from_xyzw(-0.5, 0.4, 0.6, 0.2)), Eigen::Vector3d(-0.01, 0.03, -0.02)}};
  KnownInputs held = slew_inputs();
  held.h_wheels_rate_B.setZero();
  const struct {
    double dt;
    ViPropagatorOptions options;
    KnownInputs u;
  } cases[] = {{0.1, kSingleStep, slew_inputs()}, {1.0, kSingleStep, slew_inputs()}, {1.0, kSingleStep, held},
               {5.0, kSingleStep, slew_inputs()}, {1.0, kSubsteps, slew_inputs()},   {10.0, kSubsteps, slew_inputs()}};
  double worst = 0.0;
  for (const auto& x : states) {
    for (const auto& c : cases) {
      ViPropagator prop(TorqueFreeModel(kInertia), c.options);
      const Prediction p = prop.propagate_known(x.q, x.w, c.dt, c.u);
      const Matrix6d fd = testing::finite_difference_transition(known_map_of(prop, c.dt, c.u), x.q, x.w, 1e-6);
      const double e = testing::relative_frobenius(p.Phi, fd);
      worst = std::max(worst, e);
      EXPECT_LT(e, 1e-8) << "dt " << c.dt << " w " << x.w.transpose();
      // The inputs matter: the torque-free Φ at the same state is measurably different.
      EXPECT_GT(testing::relative_frobenius(prop.propagate(x.q, x.w, c.dt).Phi, fd), 10.0 * e) << "dt " << c.dt;
    }
  }
  std::ostringstream worst_text;
  worst_text << worst;
  RecordProperty("worst_relative_error", worst_text.str());
}

TEST(ViPropagator, KnownInputMeanConvergesToTheForcedFlow) {
  // Independent reference: physics::Rk4Integrator at 1 ms on ω̇ = J⁻¹(τ − ω × (Jω + ρ) − ρ̇)
  // with the same ρ(t) and τ. The VI is second order: halving h divides the error by ≈ 4, so a
  // wrong sign or a missing ρ̇ (an O(1) error) cannot pass.
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.1, 0.2, -0.3, 0.9));
  const KnownInputs u = slew_inputs();
  const double dt = 10.0;
  physics::SpacecraftModel body;
  body.inertia_B = kInertia;
  body.rotor_momentum_B = physics::Signal3::ramp(u.h_wheels_B, u.h_wheels_rate_B, 0.0);
  body.torque_ext_B = physics::Signal3::constant(u.tau_ext_B);
  physics::Rk4Integrator rk4(body);
  physics::AttitudeState x0;
  x0.q_BN = q;
  x0.omega_BN_B = kOmega0;
  rk4.reset(x0);
  for (int i = 0; i < 10000; ++i) {
    rk4.advance(dt / 10000);
  }
  const physics::Quat q_ref = physics::normalized(rk4.state().q_BN);
  const auto errors = [&](double h) {
    ViPropagator prop(TorqueFreeModel(kInertia), ViPropagatorOptions{h, 0.5});
    const Prediction p = prop.propagate_known(q, kOmega0, dt, u);
    return std::make_pair(physics::angle_between(p.q_BN, q_ref), (p.omega_BN_B - rk4.state().omega_BN_B).norm());
  };
  const auto [att_1, rate_1] = errors(0.1);
  const auto [att_2, rate_2] = errors(0.05);
  EXPECT_LT(att_1, 2e-4);
  EXPECT_LT(rate_1, 2e-5);
  EXPECT_NEAR(att_1 / att_2, 4.0, 0.2);
  EXPECT_NEAR(rate_1 / rate_2, 4.0, 0.2);
  RecordProperty("attitude_error_rad_h0.1", std::to_string(att_1));
  RecordProperty("attitude_error_ratio", std::to_string(att_1 / att_2));
  // The torque-free prediction is orders of magnitude further off: what the inputs are for.
  ViPropagator prop(TorqueFreeModel(kInertia), kSubsteps);
  EXPECT_GT(physics::angle_between(prop.propagate(q, kOmega0, dt).q_BN, q_ref), 100.0 * att_1);
}

TEST(ViPropagator, ZeroKnownInputsAreTheTorqueFreeStepBitForBit) {
  // The pre-issue-15 ViPropagator, written out: the free physics::VariationalIntegrator reset
  // from (q, ω) and stepped n times. The §9C reproduction depends on these bits.
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.1, 0.2, 0.3, 0.9));
  physics::SpacecraftModel body;
  body.inertia_B = kInertia;
  physics::VariationalOptions options;
  options.compute_transition_matrix = true;
  physics::VariationalIntegrator vi(body, options);
  physics::AttitudeState x0;
  x0.q_BN = q;
  x0.omega_BN_B = kOmega0;
  vi.reset(x0);
  Matrix6d Phi = Matrix6d::Identity();
  for (int i = 0; i < 23; ++i) {
    vi.advance(2.3 / 23);  // as ViPropagator splits 2.3 s
    Phi = vi.transition_matrix() * Phi;
  }
  ViPropagator prop(TorqueFreeModel(kInertia), kSubsteps);
  prop.propagate_known(q, kOmega0, 2.3, slew_inputs());  // a forced call first must leave no trace
  for (const Prediction& p : {prop.propagate(q, kOmega0, 2.3), prop.propagate_known(q, kOmega0, 2.3, KnownInputs{})}) {
    EXPECT_EQ(p.q_BN.coeffs(), vi.state().q_BN.coeffs());
    EXPECT_EQ(p.omega_BN_B, vi.state().omega_BN_B);
    EXPECT_EQ(p.Phi, Phi);
  }
}

TEST(ViPropagator, RefusesNonFiniteKnownInputs) {
  ViPropagator prop(TorqueFreeModel(kInertia), kSubsteps);
  KnownInputs u = slew_inputs();
  u.h_wheels_rate_B.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(prop.propagate_known(physics::Quat::Identity(), kOmega0, 1.0, u), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::estimation
