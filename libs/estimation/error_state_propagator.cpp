#include "estimation/error_state_propagator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace qvsim::estimation {

bool KnownInputs::is_zero() const {
  return tau_ext_B.isZero(0.0) && h_wheels_B.isZero(0.0) && h_wheels_rate_B.isZero(0.0);
}

bool KnownInputs::is_finite() const {
  return tau_ext_B.allFinite() && h_wheels_B.allFinite() && h_wheels_rate_B.allFinite();
}

Prediction ErrorStatePropagator::propagate_known(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B,
                                                 double dt_s, const KnownInputs& u) {
  if (!u.is_finite()) {
    throw std::invalid_argument("known inputs (tau_ext_B, h_wheels_B, h_wheels_rate_B) must be finite");
  }
  if (!u.is_zero()) {
    throw std::invalid_argument("propagator '" + std::string(name()) +
                                "' is torque-free: it takes no external torque or wheel momentum");
  }
  return propagate(q_BN, omega_BN_B, dt_s);
}

int substep_count(double dt_s, double h_max_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s) || !(h_max_s > 0.0)) {
    throw std::invalid_argument("substep_count: need finite dt > 0 and h_max > 0");
  }
  const double ratio = dt_s / h_max_s;
  return std::max(1, static_cast<int>(std::ceil(ratio * (1.0 - 1e-9))));
}

}  // namespace qvsim::estimation
