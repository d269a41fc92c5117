#include "estimation/euler_propagator.hpp"

#include <cmath>

#include "physics/propagator.hpp"

namespace qvsim::estimation {

Prediction EulerPropagator::propagate(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw physics::IntegrationError("euler propagator: step must be finite and > 0");
  }
  Prediction out;
  out.Phi = Matrix6d::Identity() + model_.error_jacobian(omega_BN_B) * dt_s;
  out.omega_BN_B = omega_BN_B + dt_s * model_.omega_dot(omega_BN_B);
  if (!out.omega_BN_B.allFinite() || !out.Phi.allFinite()) {
    throw physics::IntegrationError("euler propagator: the prediction became non-finite");
  }
  out.q_BN = physics::normalized(q_BN * physics::exp_map(omega_BN_B * dt_s));
  return out;
}

}  // namespace qvsim::estimation
