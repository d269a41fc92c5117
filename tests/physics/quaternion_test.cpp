// Quaternion conventions (vi_spec §1): scalar-last storage, Hamilton product, body → inertial
// rotation, right composition; and the exp/log maps at their numerically delicate ends. The
// references are the formulas written out here, long double evaluations and known rotations.
#include "physics/quaternion.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

namespace qvsim::physics {
namespace {

constexpr double kPi = std::numbers::pi;

// a ⊗ b = [s_a v_b + s_b v_a + v_a × v_b ; s_a s_b − v_a·v_b], written out from the spec.
Vector4d hamilton_reference(const Vector4d& a, const Vector4d& b) {
  const Vector3d va = a.head<3>();
  const Vector3d vb = b.head<3>();
  Vector4d r;
  r.head<3>() = a[3] * vb + b[3] * va + va.cross(vb);
  r[3] = a[3] * b[3] - va.dot(vb);
  return r;
}

Quat random_unit(int seed) {
  std::srand(static_cast<unsigned>(seed));
  return normalized(Quat(Vector4d::Random()));
}

TEST(Quaternion, StoresScalarLast) {
  const Quat q = quat_from_xyzw(0.1, 0.2, 0.3, 0.9);
  EXPECT_EQ(q.x(), 0.1);
  EXPECT_EQ(q.y(), 0.2);
  EXPECT_EQ(q.z(), 0.3);
  EXPECT_EQ(q.w(), 0.9);
  EXPECT_EQ(quat_to_xyzw(q), Vector4d(0.1, 0.2, 0.3, 0.9));
  EXPECT_EQ(quat_to_xyzw(quat_from_xyzw(Vector4d(0.1, 0.2, 0.3, 0.9))), Vector4d(0.1, 0.2, 0.3, 0.9));
}

TEST(Quaternion, HamiltonProductOfTheUnitsIsRightHanded) {
  const Quat i = quat_from_xyzw(1, 0, 0, 0);
  const Quat j = quat_from_xyzw(0, 1, 0, 0);
  const Quat k = quat_from_xyzw(0, 0, 1, 0);
  EXPECT_EQ(quat_to_xyzw(hamilton(i, j)), Vector4d(0, 0, 1, 0));  // i⊗j = k (JPL would give −k)
  EXPECT_EQ(quat_to_xyzw(hamilton(j, k)), Vector4d(1, 0, 0, 0));
  EXPECT_EQ(quat_to_xyzw(hamilton(k, i)), Vector4d(0, 1, 0, 0));
  EXPECT_EQ(quat_to_xyzw(hamilton(j, i)), Vector4d(0, 0, -1, 0));
  EXPECT_EQ(quat_to_xyzw(hamilton(i, i)), Vector4d(0, 0, 0, -1));
}

TEST(Quaternion, HamiltonMatchesTheWrittenOutFormula) {
  for (int s = 1; s <= 20; ++s) {
    const Quat a = random_unit(s);
    const Quat b = random_unit(100 + s);
    EXPECT_LT((quat_to_xyzw(hamilton(a, b)) - hamilton_reference(quat_to_xyzw(a), quat_to_xyzw(b))).norm(), 1e-15);
  }
}

TEST(Quaternion, ConjugateNegatesTheVectorPart) {
  const Quat q = quat_from_xyzw(0.1, -0.2, 0.3, 0.9);
  EXPECT_EQ(quat_to_xyzw(conjugate(q)), Vector4d(-0.1, 0.2, -0.3, 0.9));
}

TEST(Quaternion, NinetyDegreesAboutZMapsXToY) {
  const Quat qz = quat_from_xyzw(0, 0, std::sin(kPi / 4), std::cos(kPi / 4));
  EXPECT_LT((rotate(qz, Vector3d::UnitX()) - Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((dcm(qz) * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((exp_map(Vector3d(0, 0, kPi / 2)).coeffs() - qz.coeffs()).norm(), 1e-16);
}

TEST(Quaternion, RotateDcmAndSandwichProductAgree) {
  for (int s = 1; s <= 20; ++s) {
    const Quat q = random_unit(s);
    const Vector3d x(0.3 * s, -1.0, 2.0 - 0.1 * s);
    // x_N = vec(q ⊗ [x;0] ⊗ q†)
    const Vector4d qv = quat_to_xyzw(q);
    const Vector4d qc(-qv[0], -qv[1], -qv[2], qv[3]);
    const Vector3d sandwich = hamilton_reference(hamilton_reference(qv, Vector4d(x.x(), x.y(), x.z(), 0.0)), qc).head<3>();
    // R(q) = (s² − v·v) 1 + 2 v vᵀ + 2 s S(v)
    const Vector3d v = q.vec();
    const Matrix3d r = (q.w() * q.w() - v.dot(v)) * Matrix3d::Identity() + 2 * v * v.transpose() + 2 * q.w() * skew(v);
    EXPECT_LT((rotate(q, x) - sandwich).norm(), 1e-14);
    EXPECT_LT((dcm(q) - r).norm(), 4e-15);
    EXPECT_LT((dcm(q) * x - rotate(q, x)).norm(), 1e-14);
    EXPECT_LT((dcm(q).transpose() * dcm(q) - Matrix3d::Identity()).norm(), 4e-15);
    EXPECT_NEAR(dcm(q).determinant(), 1.0, 4e-15);
  }
}

TEST(Quaternion, CompositionOnTheRightIsABodyAxesRotation) {
  // R(q ⊗ f) = R(q) R(f): the increment f acts in body axes first.
  const Quat q = random_unit(3);
  const Quat f = random_unit(4);
  EXPECT_LT((dcm(hamilton(q, f)) - dcm(q) * dcm(f)).norm(), 4e-15);
}

TEST(Quaternion, KinematicsIsHalfQTimesBodyRate) {
  // For a constant body rate, q(t) = q₀ ⊗ exp(ω t); its derivative is ½ q ⊗ [ω; 0].
  const Quat q0 = random_unit(7);
  const Vector3d w(0.3, -0.5, 0.8);
  const double t = 0.7;
  const double d = 1e-4;
  const Vector4d fd = (quat_to_xyzw(hamilton(q0, exp_map(w * (t + d)))) - quat_to_xyzw(hamilton(q0, exp_map(w * (t - d))))) / (2 * d);
  const Quat q = hamilton(q0, exp_map(w * t));
  const Vector4d expected = 0.5 * hamilton_reference(quat_to_xyzw(q), Vector4d(w.x(), w.y(), w.z(), 0.0));
  EXPECT_LT((fd - expected).norm(), 1e-9);
}

TEST(Quaternion, SkewIsTheCrossProductMatrix) {
  const Vector3d a(0.3, -1.2, 2.0);
  const Vector3d b(-0.7, 0.4, 1.1);
  EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-15);
  EXPECT_EQ(skew(a).transpose(), -skew(a));
}

TEST(Quaternion, ExpAndLogRoundTrip) {
  for (int s = 1; s <= 30; ++s) {
    std::srand(static_cast<unsigned>(s));
    const Vector3d theta = Vector3d::Random() * 1.8;  // |θ| < π
    EXPECT_LT((log_map(exp_map(theta)) - theta).norm(), 1e-15 * (1 + theta.norm()));
    EXPECT_NEAR(exp_map(theta).norm(), 1.0, 1e-15);
    EXPECT_NEAR(angle_between(Quat::Identity(), exp_map(theta)), theta.norm(), 1e-15);
  }
}

TEST(Quaternion, ExpAndLogKeepRelativePrecisionForTinyAngles) {
  for (double angle : {1e-12, 1e-8, 3e-5, 0.99999e-4, 1.00001e-4}) {
    const Vector3d theta = angle * Vector3d(0.48, -0.6, 0.64);  // unit axis
    const Quat q = exp_map(theta);
    // vec(exp θ) = sin(|θ|/2)/|θ| · θ, evaluated in long double.
    const long double k = std::sin(0.5L * angle) / static_cast<long double>(angle);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(q.vec()[i], static_cast<double>(k * theta[i]), 2e-16 * std::abs(q.vec()[i]));
    }
    EXPECT_NEAR(q.w(), static_cast<double>(std::cos(0.5L * angle)), 1e-16);
    EXPECT_LT((log_map(q) - theta).norm(), 4e-16 * angle);
  }
  EXPECT_EQ(log_map(Quat::Identity()), Vector3d::Zero());
  EXPECT_EQ(quat_to_xyzw(exp_map(Vector3d::Zero())), Vector4d(0, 0, 0, 1));
}

TEST(Quaternion, LogIsAccurateNearHalfATurn) {
  const Vector3d axis = Vector3d(1, -2, 2) / 3.0;
  const double angle = kPi - 1e-9;
  const Quat q = exp_map(angle * axis);
  EXPECT_LT((log_map(q) - angle * axis).norm(), 2e-15);
  // Just past π the shortest rotation is the other way round.
  const Quat past = exp_map((kPi + 1e-9) * axis);
  EXPECT_LT((log_map(past) + (kPi - 1e-9) * axis).norm(), 2e-15);
  EXPECT_LE(log_map(past).norm(), kPi);
}

TEST(Quaternion, LogGivesTheSameRotationVectorForQAndMinusQ) {
  for (int s = 1; s <= 20; ++s) {
    const Quat q = random_unit(s);
    const Quat minus_q(-q.coeffs());
    EXPECT_EQ(log_map(q), log_map(minus_q));
    EXPECT_LE(log_map(q).norm(), kPi + 1e-15);
  }
  // A half turn, w = ±0: −0 counts as negative, so q and −q still agree bit for bit.
  const Quat plus_zero = quat_from_xyzw(1, 0, 0, 0.0);
  const Quat minus_zero = quat_from_xyzw(1, 0, 0, -0.0);
  const Quat negated = quat_from_xyzw(-1, 0, 0, 0.0);  // −(minus_zero)
  EXPECT_EQ(log_map(minus_zero), log_map(negated));
  EXPECT_EQ(log_map(minus_zero), Vector3d(-kPi, 0, 0));
  EXPECT_EQ(log_map(plus_zero), Vector3d(kPi, 0, 0));
  EXPECT_EQ(log_map(Quat(-Quat::Identity().coeffs())), Vector3d::Zero());
}

TEST(Quaternion, AngleBetweenIgnoresTheSignOfQ) {
  const Quat a = random_unit(11);
  const Quat b = hamilton(a, exp_map(Vector3d(0.0, 0.3, 0.0)));
  EXPECT_NEAR(angle_between(a, b), 0.3, 1e-15);
  EXPECT_NEAR(angle_between(a, Quat(-b.coeffs())), 0.3, 1e-15);
  EXPECT_EQ(angle_between(a, a), 0.0);
}

TEST(Quaternion, StepRotationIsUnitAndRejectsItsOutsideDomain) {
  const Vector3d phi(0.3, -0.4, 0.5);
  const Quat f = step_rotation(phi);
  EXPECT_EQ(f.vec(), phi);
  EXPECT_EQ(f.w(), std::sqrt(1.0 - 0.5));
  EXPECT_NEAR(f.norm(), 1.0, 4e-16);
  EXPECT_EQ(quat_to_xyzw(step_rotation(Vector3d(0, 0, 1))), Vector4d(0, 0, 1, 0));  // |φ| = 1 is allowed
  EXPECT_THROW(step_rotation(Vector3d(0.6, 0.6, 0.6)), std::invalid_argument);
  EXPECT_THROW(step_rotation(Vector3d(std::nan(""), 0, 0)), std::invalid_argument);
  EXPECT_THROW(step_rotation(Vector3d(std::numeric_limits<double>::infinity(), 0, 0)), std::invalid_argument);
}

TEST(Quaternion, NormalizedRejectsZeroAndNonFinite) {
  EXPECT_NEAR(normalized(quat_from_xyzw(1, 2, 3, 4)).norm(), 1.0, 4e-16);
  EXPECT_EQ(quat_to_xyzw(normalized(quat_from_xyzw(0, 0, 0, 2))), Vector4d(0, 0, 0, 1));
  EXPECT_THROW(normalized(quat_from_xyzw(0, 0, 0, 0)), std::invalid_argument);
  EXPECT_THROW(normalized(quat_from_xyzw(std::nan(""), 0, 0, 1)), std::invalid_argument);
  EXPECT_THROW(normalized(quat_from_xyzw(std::numeric_limits<double>::infinity(), 0, 0, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::physics
