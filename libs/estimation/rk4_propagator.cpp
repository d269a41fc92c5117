#include "estimation/rk4_propagator.hpp"

#include <stdexcept>

#include "physics/propagator.hpp"

namespace qvsim::estimation {
namespace {

// q̇ = ½ q ⊗ [ω; 0] on the four free components.
Eigen::Vector4d quat_rate(const Eigen::Vector4d& q, const Eigen::Vector3d& w) {
  const physics::Quat p = physics::quat_from_xyzw(q) * physics::quat_from_xyzw(w.x(), w.y(), w.z(), 0.0);
  return 0.5 * p.coeffs();
}

}  // namespace

Rk4Propagator::Rk4Propagator(const TorqueFreeModel& model, Rk4PropagatorOptions options)
    : model_(model), options_(options) {
  if (!(options.h_max_s > 0.0)) {
    throw std::invalid_argument("rk4 propagator: h_max must be > 0");
  }
}

Prediction Rk4Propagator::propagate(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B, double dt_s) {
  const int n = substep_count(dt_s, options_.h_max_s);
  const double h = dt_s / n;
  const bool variational = options_.transition == Rk4Transition::variational;
  const Matrix6d I6 = Matrix6d::Identity();

  Prediction out;
  out.substeps = n;
  out.Phi = variational ? I6 : Matrix6d(I6 + model_.error_jacobian(omega_BN_B) * dt_s);
  Eigen::Vector4d q = q_BN.coeffs();
  Eigen::Vector3d w = omega_BN_B;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d kw1 = model_.omega_dot(w);
    const Eigen::Vector4d kq1 = quat_rate(q, w);
    const Eigen::Vector3d w2 = w + 0.5 * h * kw1;
    const Eigen::Vector3d kw2 = model_.omega_dot(w2);
    const Eigen::Vector4d kq2 = quat_rate(q + 0.5 * h * kq1, w2);
    const Eigen::Vector3d w3 = w + 0.5 * h * kw2;
    const Eigen::Vector3d kw3 = model_.omega_dot(w3);
    const Eigen::Vector4d kq3 = quat_rate(q + 0.5 * h * kq2, w3);
    const Eigen::Vector3d w4 = w + h * kw3;
    const Eigen::Vector3d kw4 = model_.omega_dot(w4);
    const Eigen::Vector4d kq4 = quat_rate(q + h * kq3, w4);
    if (variational) {
      const Matrix6d K1 = model_.error_jacobian(w);
      const Matrix6d K2 = model_.error_jacobian(w2) * (I6 + 0.5 * h * K1);
      const Matrix6d K3 = model_.error_jacobian(w3) * (I6 + 0.5 * h * K2);
      const Matrix6d K4 = model_.error_jacobian(w4) * (I6 + h * K3);
      const Matrix6d step = I6 + (h / 6.0) * (K1 + 2.0 * K2 + 2.0 * K3 + K4);
      out.Phi = step * out.Phi;
    }
    q += (h / 6.0) * (kq1 + 2.0 * kq2 + 2.0 * kq3 + kq4);
    q.normalize();
    w += (h / 6.0) * (kw1 + 2.0 * kw2 + 2.0 * kw3 + kw4);
  }
  if (!q.allFinite() || !w.allFinite() || !out.Phi.allFinite()) {
    throw physics::IntegrationError("rk4 propagator: the prediction became non-finite");
  }
  out.q_BN = physics::quat_from_xyzw(q);
  out.omega_BN_B = w;
  return out;
}

}  // namespace qvsim::estimation
