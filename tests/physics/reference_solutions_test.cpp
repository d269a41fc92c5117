// Checks of the test-only references in tests/physics/support (the Jacobi elliptic functions, the
// analytic torque-free top, the RK4 reference integrator) against identities, classical values,
// the C++17 special functions and each other, so that the physics tests rest on verified oracles.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "physics/quaternion.hpp"
#include "physics/spacecraft_model.hpp"
#include "physics/support/finite_difference.hpp"
#include "physics/support/jacobi_elliptic.hpp"
#include "physics/support/reference_integrator.hpp"
#include "physics/support/torque_free_top.hpp"

namespace qvsim::physics::testing {
namespace {

constexpr double kPi = std::numbers::pi;
const std::vector<double> kParameters = {0.0, 0.1, 0.5, 0.83108, 0.99, 0.999999};

// ∂/∂u of one Jacobi function by the fourth-order central difference.
template <class F>
double derivative(F f, double u) {
  const double d = 1e-3;
  return (-f(u + 2 * d) + 8 * f(u + d) - 8 * f(u - d) + f(u - 2 * d)) / (12 * d);
}

TEST(JacobiElliptic, ReducesToCircularFunctionsAtZeroParameter) {
  for (double u : {-7.3, -1.0, 0.0, 0.4, 2.0, 31.4, 1000.5}) {
    const JacobiValues v = jacobi_elliptic(u, 0.0);
    EXPECT_NEAR(v.sn, std::sin(u), 1e-15 * (1 + std::abs(u)));
    EXPECT_NEAR(v.cn, std::cos(u), 1e-15 * (1 + std::abs(u)));
    EXPECT_EQ(v.dn, 1.0);
    EXPECT_NEAR(v.am, u, 1e-15 * (1 + std::abs(u)));
  }
  EXPECT_NEAR(complete_elliptic_k(0.0), kPi / 2, 1e-16);
}

TEST(JacobiElliptic, ApproachesHyperbolicFunctionsNearUnitParameter) {
  // sn(u|m) = tanh u + O(1 − m), cn, dn → sech u.
  const double m = 1.0 - 1e-13;
  for (double u : {-2.0, -0.3, 0.0, 0.7, 3.0}) {
    const JacobiValues v = jacobi_elliptic(u, m);
    EXPECT_NEAR(v.sn, std::tanh(u), 1e-11);
    EXPECT_NEAR(v.cn, 1.0 / std::cosh(u), 1e-11);
    EXPECT_NEAR(v.dn, 1.0 / std::cosh(u), 1e-11);
  }
}

TEST(JacobiElliptic, SatisfiesPythagoreanIdentities) {
  for (double m : kParameters) {
    for (double u = -20.0; u <= 20.0; u += 0.37) {
      const JacobiValues v = jacobi_elliptic(u, m);
      EXPECT_NEAR(v.sn * v.sn + v.cn * v.cn, 1.0, 4e-16);
      EXPECT_NEAR(v.dn * v.dn + m * v.sn * v.sn, 1.0, 4e-16);
      EXPECT_GT(v.dn, 0.0);
    }
  }
}

TEST(JacobiElliptic, DerivativesMatchFiniteDifferences) {
  // sn' = cn dn, cn' = −sn dn, dn' = −m sn cn, am' = dn. The m → 1 end steepens the functions, so
  // stop at 0.99 for a fixed difference step.
  for (double m : {0.0, 0.1, 0.5, 0.83108, 0.99}) {
    for (double u = -6.0; u <= 6.0; u += 0.23) {
      const JacobiValues v = jacobi_elliptic(u, m);
      const double tol = 1e-9;
      EXPECT_NEAR(derivative([m](double x) { return jacobi_elliptic(x, m).sn; }, u), v.cn * v.dn, tol) << m << " " << u;
      EXPECT_NEAR(derivative([m](double x) { return jacobi_elliptic(x, m).cn; }, u), -v.sn * v.dn, tol);
      EXPECT_NEAR(derivative([m](double x) { return jacobi_elliptic(x, m).dn; }, u), -m * v.sn * v.cn, tol);
      EXPECT_NEAR(derivative([m](double x) { return jacobi_elliptic(x, m).am; }, u), v.dn, tol);
    }
  }
}

TEST(JacobiElliptic, MatchesClassicalValuesAndTheStandardLibrary) {
  for (double m : kParameters) {
    const double k = complete_elliptic_k(m);
    // std::comp_ellint_1 takes k = √m: rounding k costs ~ε·m·dK/dm ≈ ε/(2(1 − m)) near m = 1.
    EXPECT_NEAR(k, std::comp_ellint_1(std::sqrt(m)), 2e-15 * k + 4e-16 / (1.0 - m)) << m;
    const double kp = std::sqrt(1.0 - m);  // complementary modulus k'
    const JacobiValues at_k = jacobi_elliptic(k, m);
    EXPECT_NEAR(at_k.sn, 1.0, 1e-15);
    EXPECT_NEAR(at_k.cn, 0.0, 1e-7 * std::sqrt(1 + k));  // cn ~ √(2(1 − sn)): halves the digits
    EXPECT_NEAR(at_k.dn, kp, 1e-15);
    EXPECT_NEAR(at_k.am, kPi / 2, 1e-14);
    const JacobiValues half = jacobi_elliptic(0.5 * k, m);
    EXPECT_NEAR(half.sn, 1.0 / std::sqrt(1.0 + kp), 2e-15);
    EXPECT_NEAR(half.cn, std::sqrt(kp / (1.0 + kp)), 2e-15);
    EXPECT_NEAR(half.dn, std::sqrt(kp), 2e-15 + 1e-16 / kp);  // dn = √(1 − m sn²) cancels
    for (double u = -3.0; u <= 3.0; u += 0.41) {
      const JacobiValues v = jacobi_elliptic(u, m);
      const JacobiValues shifted = jacobi_elliptic(u + k, m);
      EXPECT_NEAR(shifted.sn, v.cn / v.dn, 1e-14);  // quarter-period addition
      EXPECT_NEAR(jacobi_elliptic(u + 4 * k, m).sn, v.sn, 1e-14);
      EXPECT_NEAR(jacobi_elliptic(u + 2 * k, m).am, v.am + kPi, 1e-14);
    }
  }
}

TEST(JacobiElliptic, IncompleteIntegralInvertsTheAmplitude) {
  for (double m : kParameters) {
    for (double phi = -1.5; phi <= 1.5; phi += 0.1) {
      EXPECT_NEAR(elliptic_f(phi, m), std::ellint_1(std::sqrt(m), phi), 2e-14) << m << " " << phi;
    }
    for (double u : {-40.0, -3.3, 0.0, 1.1, 17.0, 250.0}) {
      EXPECT_NEAR(elliptic_f(jacobi_elliptic(u, m).am, m), u, 1e-14 * (1 + std::abs(u)));
    }
  }
  EXPECT_THROW(jacobi_elliptic(0.1, 1.0), std::invalid_argument);
  EXPECT_THROW(jacobi_elliptic(0.1, -0.1), std::invalid_argument);
}

// ---------------------------------------------------------------- analytic torque-free top

struct TopCase {
  Vector3d inertia;
  Vector3d omega0;
  bool major;
};

std::vector<TopCase> top_cases() {
  const Vector3d paper(kPi / 4, -kPi / 5, kPi / 6);
  return {
      {Vector3d(1, 2, 3), paper, true},
      {Vector3d(1, 2, 3), Vector3d(-paper[0], paper[1], -paper[2]), true},
      {Vector3d(1, 2, 3), Vector3d(1.0, 0.3, -0.2), false},
      {Vector3d(1, 2, 3), Vector3d(-1.0, -0.3, -0.2), false},
      {Vector3d(0.7, 1.3, 2.1), Vector3d(0.05, 0.4, -0.9), true},
      {Vector3d(1, 2, 3), Vector3d(0, 0, 0.8), true},  // pure major-axis spin: m = 0
      {Vector3d(1, 2, 3), Vector3d(0.8, 0, 0), false},  // pure minor-axis spin
  };
}

TEST(TorqueFreeTop, ReproducesTheSpecTestStateNumbers) {
  // vi_spec §10: k² = 0.83108, ω period 14.6586 s, major-axis circulation.
  const TorqueFreeTop top(Vector3d(1, 2, 3), Vector3d(kPi / 4, -kPi / 5, kPi / 6));
  EXPECT_TRUE(top.major_axis_circulation());
  EXPECT_NEAR(top.parameter_m(), 0.83108, 5e-6);
  EXPECT_NEAR(top.omega_period_s(), 14.6586, 5e-5);
  EXPECT_NEAR(2 * top.energy(), 2.228885660579, 1e-12);
  EXPECT_NEAR(top.momentum_N().squaredNorm(), 4.663388079515, 1e-12);
}

TEST(TorqueFreeTop, RatesSolveEulersEquations) {
  for (const TopCase& tc : top_cases()) {
    const TorqueFreeTop top(tc.inertia, tc.omega0);
    EXPECT_EQ(top.major_axis_circulation(), tc.major);
    EXPECT_NEAR((top.omega_B(0.0) - tc.omega0).norm(), 0.0, 1e-15);
    for (double t = 0.0; t <= 60.0; t += 0.77) {
      const Vector3d w = top.omega_B(t);
      const Vector3d iw = tc.inertia.cwiseProduct(w);
      const Vector3d expected = (iw.cross(w)).cwiseQuotient(tc.inertia);  // I ω̇ = (Iω) × ω
      const double d = 1e-3;
      const Vector3d fd = (-top.omega_B(t + 2 * d) + 8 * top.omega_B(t + d) - 8 * top.omega_B(t - d) +
                           top.omega_B(t - 2 * d)) / (12 * d);
      EXPECT_LT((fd - expected).norm(), 1e-10) << t;
      EXPECT_NEAR(0.5 * iw.dot(w), top.energy(), 1e-15);
      EXPECT_NEAR(iw.norm(), top.momentum_N().norm(), 1e-15);
    }
  }
}

TEST(TorqueFreeTop, AttitudeFollowsTheKinematicsAndKeepsInertialMomentum) {
  const Quat q0 = normalized(quat_from_xyzw(0.2, -0.4, 0.1, 0.8));
  for (const TopCase& tc : top_cases()) {
    const TorqueFreeTop top(tc.inertia, tc.omega0, q0);
    EXPECT_LT(angle_between(top.q_BN(0.0), q0), 1e-15);
    for (double t = 0.0; t <= 120.0; t += 1.37) {
      const Quat q = top.q_BN(t);
      const Vector3d w = top.omega_B(t);
      EXPECT_LT((dcm(q) * tc.inertia.cwiseProduct(w) - top.momentum_N()).norm(), 1e-14 * (1 + t));
      // q̇ = ½ q ⊗ [ω; 0], by central differences with signs aligned to q.
      const double d = 1e-3;
      auto aligned = [&](double s) {
        Quat p = top.q_BN(s);
        if (p.coeffs().dot(q.coeffs()) < 0) p.coeffs() *= -1;
        return Vector4d(p.coeffs());
      };
      const Vector4d fd = (-aligned(t + 2 * d) + 8 * aligned(t + d) - 8 * aligned(t - d) + aligned(t - 2 * d)) / (12 * d);
      const Vector4d expected = 0.5 * (q * quat_from_xyzw(w.x(), w.y(), w.z(), 0.0)).coeffs();
      EXPECT_LT((fd - expected).norm(), 1e-10) << t;
    }
  }
}

// ---------------------------------------------------------------- reference integrator

AttitudeState initial_state(const Vector3d& omega, const Quat& q = Quat::Identity()) {
  AttitudeState s;
  s.q_BN = q;
  s.omega_BN_B = omega;
  return s;
}

TEST(ReferenceIntegrator, MatchesTheAnalyticTopOver100Seconds) {
  for (const TopCase& tc : top_cases()) {
    SpacecraftModel model;
    model.inertia_B = tc.inertia.asDiagonal();
    const Quat q0 = normalized(quat_from_xyzw(0.1, 0.2, -0.3, 0.9));
    const TorqueFreeTop top(tc.inertia, tc.omega0, q0);
    ReferenceIntegrator ref(model);
    ref.reset(initial_state(tc.omega0, q0));
    double max_w = 0.0;
    double max_q = 0.0;
    for (double t = 1.0; t <= 100.0 + 1e-9; t += 1.0) {
      ref.advance_to(t);
      max_w = std::max(max_w, (ref.omega_B() - top.omega_B(t)).lpNorm<Eigen::Infinity>());
      max_q = std::max(max_q, angle_between(ref.q_BN(), top.q_BN(t)));
    }
    EXPECT_LT(max_w, 1e-12);
    EXPECT_LT(max_q, 1e-12);
  }
}

// Forced gyrostat of vi_spec §10.2 and the damper of §10.4, the cases the VI tests use.
SpacecraftModel forced_gyrostat() {
  SpacecraftModel m;
  m.inertia_B = Vector3d(1, 2, 3).asDiagonal();
  m.rotor_momentum_B.offset = Vector3d(0.1, -0.2, 0.3);
  m.rotor_momentum_B.amplitude = Vector3d(0.2, 0.1, -0.15);
  m.rotor_momentum_B.angular_frequency = Vector3d(0.5, 0.5, 0.5);
  m.torque_ext_B.amplitude = Vector3d(0.1, 0.1, -0.1);
  m.torque_ext_B.angular_frequency = Vector3d(0.5, 0.3, 0.7);
  m.torque_ext_B.phase = Vector3d(kPi / 2, 0.0, kPi / 2);  // cos, sin, −cos
  return m;
}

SpacecraftModel damped(double c) {
  SpacecraftModel m;
  m.inertia_B = Vector3d(1, 2, 3).asDiagonal();
  m.damper = KaneDamper{0.2, c};
  return m;
}

TEST(ReferenceIntegrator, ForcedAndDampedRunsConvergeUnderStepHalving) {
  // RK4: error(h) ≈ 16/15 |x_h − x_{h/2}|. Needed: ~1e-11 in ω at the default step over 50 s.
  const Vector3d w0(kPi / 4, -kPi / 5, kPi / 6);
  for (const SpacecraftModel& model : {forced_gyrostat(), damped(0.1), damped(1.0), damped(100.0)}) {
    AttitudeState s0 = initial_state(w0);
    s0.omega_DN_B = w0;
    ReferenceIntegrator coarse(model, 1e-3);
    ReferenceIntegrator fine(model, 0.5e-3);
    coarse.reset(s0);
    fine.reset(s0);
    double max_diff = 0.0;
    for (double t = 0.5; t <= 50.0 + 1e-9; t += 0.5) {
      coarse.advance_to(t);
      fine.advance_to(t);
      max_diff = std::max(max_diff, (coarse.omega_B() - fine.omega_B()).lpNorm<Eigen::Infinity>());
      max_diff = std::max(max_diff, (coarse.omega_D_B() - fine.omega_D_B()).lpNorm<Eigen::Infinity>());
    }
    EXPECT_LT(max_diff, 1e-12);
  }
}

TEST(ReferenceIntegrator, GyrostatKeepsInertialMomentumForAnyRotorSignal) {
  // τ = 0: H = R(q)(Iω + ρ(t)) is conserved; with ρ constant also E_G = ½ ω·Iω. This pins the
  // signs of the ρ and ρ̇ terms.
  SpacecraftModel model = forced_gyrostat();
  model.torque_ext_B = Signal3{};
  const Vector3d w0(kPi / 4, -kPi / 5, kPi / 6);
  ReferenceIntegrator ref(model);
  ref.reset(initial_state(w0));
  auto momentum = [&](double t) {
    return Vector3d(dcm(ref.q_BN()) * (model.inertia_B * ref.omega_B() + model.rotor_momentum_B.value(t)));
  };
  const Vector3d h0 = momentum(0.0);
  for (double t = 1.0; t <= 50.0; t += 1.0) {
    ref.advance_to(t);
    EXPECT_LT((momentum(t) - h0).norm(), 1e-12 * h0.norm());
  }
  SpacecraftModel constant = model;
  constant.rotor_momentum_B = Signal3::constant(Vector3d(0.1, -0.2, 0.3));
  ReferenceIntegrator ref_c(constant);
  ref_c.reset(initial_state(w0));
  const double e0 = 0.5 * w0.dot(constant.inertia_B * w0);
  ref_c.advance_to(50.0);
  EXPECT_NEAR(0.5 * ref_c.omega_B().dot(constant.inertia_B * ref_c.omega_B()), e0, 1e-12);
}

TEST(ReferenceIntegrator, TorqueChangesInertialMomentumByItsImpulse) {
  // Ḣ = R(q) τ: compare H(T) − H(0) with Simpson's rule on R(q)τ at 1 ms samples.
  SpacecraftModel model = forced_gyrostat();
  const Vector3d w0(kPi / 4, -kPi / 5, kPi / 6);
  ReferenceIntegrator ref(model);
  ref.reset(initial_state(w0));
  auto momentum = [&](double t) {
    return Vector3d(dcm(ref.q_BN()) * (model.inertia_B * ref.omega_B() + model.rotor_momentum_B.value(t)));
  };
  const Vector3d h0 = momentum(0.0);
  const int n = 10000;  // even
  const double dt = 1e-3;
  Vector3d integral = dcm(ref.q_BN()) * model.torque_ext_B.value(0.0);
  for (int i = 1; i <= n; ++i) {
    const double t = i * dt;
    ref.advance_to(t);
    const double weight = (i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    integral += weight * (dcm(ref.q_BN()) * model.torque_ext_B.value(t));
  }
  integral *= dt / 3.0;
  EXPECT_LT((momentum(n * dt) - h0 - integral).norm(), 1e-11);
  EXPECT_GT(integral.norm(), 0.1);  // the torque did something
}

TEST(ReferenceIntegrator, DamperDissipatesAndKeepsTotalMomentum) {
  const Vector3d w0(kPi / 4, -kPi / 5, kPi / 6);
  for (double c : {0.1, 1.0, 100.0}) {
    const SpacecraftModel model = damped(c);
    const double i_d = model.damper->inertia_kg_m2;
    ReferenceIntegrator ref(model);
    AttitudeState s0 = initial_state(w0);
    s0.omega_DN_B = w0 + Vector3d(0.01, 0.0, -0.02);  // some relative motion from the start
    ref.reset(s0);
    auto energy = [&] {
      return 0.5 * ref.omega_B().dot(model.inertia_B * ref.omega_B()) + 0.5 * i_d * ref.omega_D_B().squaredNorm();
    };
    auto momentum = [&] {
      return Vector3d(dcm(ref.q_BN()) * (model.inertia_B * ref.omega_B() + i_d * ref.omega_D_B()));
    };
    const Vector3d h0 = momentum();
    double e_prev = energy();
    for (double t = 0.5; t <= 100.0; t += 0.5) {
      ref.advance_to(t);
      EXPECT_LT(energy(), e_prev);
      e_prev = energy();
      EXPECT_LT((momentum() - h0).norm(), 1e-12 * h0.norm());
    }
  }
}

TEST(FiniteDifference, RecoversAnAnalyticJacobian) {
  auto f = [](const Eigen::VectorXd& x) {
    Eigen::VectorXd y(2);
    y << std::sin(x[0]) * x[1], std::exp(x[1]) + x[0] * x[0] * x[0];
    return y;
  };
  Eigen::VectorXd x(2);
  x << 0.3, -0.7;
  Eigen::MatrixXd exact(2, 2);
  exact << std::cos(x[0]) * x[1], std::sin(x[0]), 3 * x[0] * x[0], std::exp(x[1]);
  EXPECT_LT((central_difference_jacobian(f, x, 1e-5) - exact).norm(), 1e-9);
  EXPECT_LT((central_difference_jacobian_4th(f, x, 1e-3) - exact).norm(), 1e-11);
}

}  // namespace
}  // namespace qvsim::physics::testing
