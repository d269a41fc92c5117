#include "physics/quaternion.hpp"

#include <cmath>
#include <stdexcept>

namespace qvsim::physics {

Quat quat_from_xyzw(const Vector4d& xyzw) { return Quat(xyzw[3], xyzw[0], xyzw[1], xyzw[2]); }

Vector4d quat_to_xyzw(const Quat& q) { return q.coeffs(); }

Quat hamilton(const Quat& a, const Quat& b) { return a * b; }

Quat conjugate(const Quat& q) { return q.conjugate(); }

Quat normalized(const Quat& q) {
  const double n = q.norm();
  if (!std::isfinite(n) || n == 0.0) {
    throw std::invalid_argument("quaternion has zero or non-finite norm");
  }
  return Quat(q.coeffs() / n);
}

Vector3d rotate(const Quat& q, const Vector3d& x) { return q._transformVector(x); }

Matrix3d dcm(const Quat& q) { return q.toRotationMatrix(); }

Matrix3d skew(const Vector3d& a) {
  Matrix3d s;
  s << 0.0, -a.z(), a.y(),
       a.z(), 0.0, -a.x(),
       -a.y(), a.x(), 0.0;
  return s;
}

Quat exp_map(const Vector3d& theta) {
  const double angle = theta.norm();
  const double half = 0.5 * angle;
  double k;  // sin(|θ|/2) / |θ|
  if (angle < 1e-4) {
    // sin(x/2)/x = 1/2 − x²/48 + x⁴/3840; the next term is below 1e-22 here.
    const double a2 = angle * angle;
    k = 0.5 - a2 / 48.0 + a2 * a2 / 3840.0;
  } else {
    k = std::sin(half) / angle;
  }
  const Vector3d v = k * theta;
  return quat_from_xyzw(v.x(), v.y(), v.z(), std::cos(half));
}

Vector3d log_map(const Quat& q) {
  Vector3d v = q.vec();
  double w = q.w();
  if (std::signbit(w)) {  // shortest rotation: flip to w ≥ 0 (also for w = −0)
    v = -v;
    w = -w;
  }
  const double vn = v.norm();
  if (vn == 0.0) {
    return Vector3d::Zero();
  }
  // atan2 keeps full relative precision for tiny angles and near π alike.
  const double angle = 2.0 * std::atan2(vn, w);
  return (angle / vn) * v;
}

double angle_between(const Quat& a, const Quat& b) {
  const Quat d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

Quat step_rotation(const Vector3d& phi) {
  const double s2 = phi.squaredNorm();
  if (!(s2 <= 1.0)) {
    throw std::invalid_argument("step rotation needs |phi| <= 1");
  }
  return quat_from_xyzw(phi.x(), phi.y(), phi.z(), std::sqrt(1.0 - s2));
}

}  // namespace qvsim::physics
