#include "physics/rigid_body_ode.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

namespace qvsim::physics {
namespace {

// A model with every term of the ODE active: a full (non-diagonal) inertia, time-varying rotor
// momentum and torque, and a damper.
SpacecraftModel full_model() {
  SpacecraftModel m;
  m.inertia_B << 1.2, 0.1, -0.05,
                 0.1, 2.1, 0.15,
                 -0.05, 0.15, 3.3;
  m.rotor_momentum_B.offset = Vector3d(0.1, -0.2, 0.3);
  m.rotor_momentum_B.amplitude = Vector3d(0.2, 0.1, -0.15);
  m.rotor_momentum_B.angular_frequency = Vector3d(0.5, 0.7, 0.3);
  m.torque_ext_B.offset = Vector3d(0.01, 0.02, -0.03);
  m.torque_ext_B.amplitude = Vector3d(0.1, 0.1, 0.1);
  m.torque_ext_B.angular_frequency = Vector3d(0.5, 0.3, 0.7);
  m.damper = KaneDamper{0.2, 1.5};
  return m;
}

TEST(RigidBodyOde, JacobianMatchesCentralDifferences) {
  const RigidBodyOde ode(full_model());
  OdeVector x;
  // A non-unit q on purpose: the ODE treats its four components as free.
  x << 0.3, -0.2, 0.5, 0.8, 0.7, -0.6, 0.5, 0.9, 0.1, -0.4;
  const double t = 1.7;
  const OdeJacobian j = ode.jacobian(t, x);
  OdeJacobian fd;
  const double eps = 1e-6;
  for (int c = 0; c < 10; ++c) {
    OdeVector xp = x;
    OdeVector xm = x;
    xp[c] += eps;
    xm[c] -= eps;
    fd.col(c) = (ode.rate(t, xp) - ode.rate(t, xm)) / (2.0 * eps);
  }
  // Central differences of a quadratic map are exact up to round-off (~1e-10 here).
  EXPECT_LT((j - fd).lpNorm<Eigen::Infinity>(), 1e-8 * j.lpNorm<Eigen::Infinity>());
  // Every block is exercised: the damper, gyroscopic and kinematic couplings are all non-zero.
  EXPECT_GT((j.block<3, 3>(4, 7).norm()), 0.1);
  EXPECT_GT((j.block<3, 3>(7, 4).norm()), 0.1);
  EXPECT_GT((j.block<4, 3>(0, 4).norm()), 0.1);
}

TEST(RigidBodyOde, PrincipalAxisSpinHasConstantRateAndHalfAngleKinematics) {
  SpacecraftModel m;
  m.inertia_B = Vector3d(1.0, 2.0, 3.0).asDiagonal();
  const RigidBodyOde ode(m);
  const double w = 0.9;
  const double theta = 0.8;  // current rotation angle about z
  AttitudeState s;
  s.q_BN = quat_from_xyzw(0.0, 0.0, std::sin(theta / 2), std::cos(theta / 2));
  s.omega_BN_B = Vector3d(0.0, 0.0, w);
  const OdeVector dx = ode.rate(0.0, to_ode_vector(s));
  // q(t) = [0, 0, sin(w t/2), cos(w t/2)]  =>  q̇ = (w/2) [0, 0, cos(θ/2), −sin(θ/2)].
  EXPECT_NEAR(dx[0], 0.0, 1e-16);
  EXPECT_NEAR(dx[1], 0.0, 1e-16);
  EXPECT_NEAR(dx[2], 0.5 * w * std::cos(theta / 2), 1e-16);
  EXPECT_NEAR(dx[3], -0.5 * w * std::sin(theta / 2), 1e-16);
  EXPECT_EQ(dx.segment<3>(4), Vector3d::Zero());
  EXPECT_EQ(dx.segment<3>(7), Vector3d::Zero());  // no damper: ω_D frozen
}

TEST(RigidBodyOde, EulerEquationsForADiagonalBody) {
  SpacecraftModel m;
  m.inertia_B = Vector3d(1.0, 2.0, 3.0).asDiagonal();
  const RigidBodyOde ode(m);
  AttitudeState s;
  s.omega_BN_B = Vector3d(std::numbers::pi / 4, -std::numbers::pi / 5, std::numbers::pi / 6);
  const Vector3d w = s.omega_BN_B;
  const OdeVector dx = ode.rate(0.0, to_ode_vector(s));
  // I₁ω̇₁ = (I₂ − I₃) ω₂ω₃, cyclically.
  EXPECT_NEAR(dx[4], (2.0 - 3.0) / 1.0 * w[1] * w[2], 1e-15);
  EXPECT_NEAR(dx[5], (3.0 - 1.0) / 2.0 * w[2] * w[0], 1e-15);
  EXPECT_NEAR(dx[6], (1.0 - 2.0) / 3.0 * w[0] * w[1], 1e-15);
  // At q = identity, q̇ = ½ [ω; 0].
  EXPECT_NEAR((dx.segment<3>(0) - 0.5 * w).norm(), 0.0, 1e-16);
  EXPECT_EQ(dx[3], 0.0);
}

TEST(RigidBodyOde, RotorTorqueAndDamperTerms) {
  SpacecraftModel m;
  m.inertia_B = Vector3d(1.0, 2.0, 3.0).asDiagonal();
  m.rotor_momentum_B = Signal3::ramp(Vector3d(0.0, 0.4, 0.0), Vector3d(0.3, 0.0, 0.0), 0.0);  // ρ̇ = [0.3,0,0]
  m.torque_ext_B = Signal3::constant(Vector3d(0.0, 0.0, 0.6));
  m.damper = KaneDamper{0.2, 0.5};
  const RigidBodyOde ode(m);
  AttitudeState s;
  s.omega_BN_B = Vector3d(0.5, 0.0, 0.0);
  s.omega_DN_B = Vector3d(0.5, 0.0, 1.0);
  const OdeVector dx = ode.rate(0.0, to_ode_vector(s));
  // ω × (Iω + ρ) = [0.5,0,0] × [0.5, 0.4, 0] = [0, 0, 0.2]; C(ω_D − ω) = [0, 0, 0.5].
  // ω̇ = I⁻¹(τ − [0,0,0.2] − ρ̇ + [0,0,0.5]) = [−0.3, 0, (0.6 − 0.2 + 0.5)/3].
  EXPECT_NEAR(dx[4], -0.3, 1e-15);
  EXPECT_NEAR(dx[5], 0.0, 1e-15);
  EXPECT_NEAR(dx[6], 0.9 / 3.0, 1e-15);
  // ω̇_D = −ω × ω_D − (C/I_D)(ω_D − ω) = −[0, −0.5, 0] − 2.5 [0, 0, 1].
  EXPECT_NEAR(dx[7], 0.0, 1e-15);
  EXPECT_NEAR(dx[8], 0.5, 1e-15);
  EXPECT_NEAR(dx[9], -2.5, 1e-15);
}

TEST(RigidBodyOde, StateVectorRoundTripKeepsTheQuaternionAsIs) {
  AttitudeState s;
  s.t_s = 3.0;
  s.q_BN = quat_from_xyzw(0.1, 0.2, 0.3, 1.1);  // not unit: must not be normalised
  s.omega_BN_B = Vector3d(1.0, 2.0, 3.0);
  s.omega_DN_B = Vector3d(4.0, 5.0, 6.0);
  const OdeVector x = to_ode_vector(s);
  EXPECT_EQ(x[0], 0.1);
  EXPECT_EQ(x[3], 1.1);
  const AttitudeState back = from_ode_vector(x, 7.0);
  EXPECT_EQ(back.t_s, 7.0);
  EXPECT_EQ(quat_to_xyzw(back.q_BN), quat_to_xyzw(s.q_BN));
  EXPECT_EQ(back.omega_BN_B, s.omega_BN_B);
  EXPECT_EQ(back.omega_DN_B, s.omega_DN_B);
}

TEST(RigidBodyOde, RejectsAnInvalidModel) {
  SpacecraftModel m;
  m.inertia_B = Vector3d(1.0, -2.0, 3.0).asDiagonal();
  EXPECT_THROW(RigidBodyOde{m}, std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::physics
