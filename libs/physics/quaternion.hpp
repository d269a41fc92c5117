#pragma once
// Quaternion conventions for all of qvsim (stated once, used everywhere):
//
//   storage   q = [x, y, z, w] = [v; s], scalar LAST, unit norm.
//   product   Hamilton: a⊗b = [s_a v_b + s_b v_a + v_a × v_b ; s_a s_b − v_a·v_b]  (i⊗j = k).
//   meaning   q_BN maps body to inertial: x_N = R(q_BN) x_B, [x_N;0] = q⊗[x_B;0]⊗q†.
//   R(q)      (s² − v·v) 1 + 2 v vᵀ + 2 s S(v), with S(a) b = a × b.
//   rates     ω_BN_B in body axes; q̇ = ½ q ⊗ [ω; 0]; steps compose on the right, q_{k+1} = q_k ⊗ f_k.
//
// Eigen::Quaterniond matches this exactly: coeffs() is (x, y, z, w), operator* is the Hamilton
// product and toRotationMatrix() is R(q). Only its constructor takes (w, x, y, z); use
// quat_from_xyzw() to avoid that trap.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace qvsim::physics {

using Quat = Eigen::Quaterniond;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::Vector4d;

/// Build from scalar-last components; no normalisation. Inline: the VI forms f this way every
/// step, and through a call the quaternion came back by four 8-byte stores read as two 16-byte
/// loads, which stalled store forwarding (a quarter of the step's apply phase, perf annotate).
inline Quat quat_from_xyzw(double x, double y, double z, double w) { return Quat(w, x, y, z); }
Quat quat_from_xyzw(const Vector4d& xyzw);
/// Scalar-last components.
Vector4d quat_to_xyzw(const Quat& q);

/// Hamilton product a ⊗ b.
Quat hamilton(const Quat& a, const Quat& b);

/// Conjugate q† = [−v; s].
Quat conjugate(const Quat& q);

/// Unit quaternion of norm 1; throws std::invalid_argument for a zero or non-finite input.
Quat normalized(const Quat& q);

/// Rotation of a vector: R(q) x = vec(q ⊗ [x;0] ⊗ q†).
Vector3d rotate(const Quat& q, const Vector3d& x);

/// R(q) for a unit quaternion (body→inertial for q_BN).
Matrix3d dcm(const Quat& q);

/// Skew (hat) matrix, S(a) b = a × b.
Matrix3d skew(const Vector3d& a);

/// exp of a rotation vector θ (rad): [sin(|θ|/2) θ/|θ| ; cos(|θ|/2)]. Uses the Taylor series
/// below |θ| = 1e-4 so tiny angles keep full relative precision.
Quat exp_map(const Vector3d& theta);

/// Rotation vector of the shortest rotation equal to q (q and −q give the same result; w = −0
/// counts as negative). |result| ≤ π. Uses atan2, so it stays accurate near 0 and near π.
Vector3d log_map(const Quat& q);

/// Rotation angle (rad, in [0, π]) of the shortest rotation from a to b, i.e. of a† ⊗ b.
double angle_between(const Quat& a, const Quat& b);

/// The variational integrator's step rotation f(φ) = [φ; √(1 − φ·φ)]. Requires φ·φ ≤ 1.
Quat step_rotation(const Vector3d& phi);

}  // namespace qvsim::physics
