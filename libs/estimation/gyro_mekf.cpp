#include "estimation/gyro_mekf.hpp"

#include <cmath>
#include <stdexcept>

namespace qvsim::estimation {

Matrix6d gyro_transition_matrix(const Eigen::Vector3d& omega_hat_B, double dt_s) {
  const double a = omega_hat_B.norm();
  const double x = a * dt_s;
  const Eigen::Matrix3d W = physics::skew(omega_hat_B);
  double c1;  // (1 − cos aΔt)/a²
  double c2;  // (aΔt − sin aΔt)/a³
  if (x < 0.1) {
    // Series in x = aΔt (the direct forms lose up to 6ε/x² relative); omitted terms < 1e-17.
    const double x2 = x * x;
    c1 = dt_s * dt_s * (0.5 + x2 * (-1.0 / 24.0 + x2 * (1.0 / 720.0 + x2 * (-1.0 / 40320.0 + x2 / 3628800.0))));
    c2 = dt_s * dt_s * dt_s *
         (1.0 / 6.0 + x2 * (-1.0 / 120.0 + x2 * (1.0 / 5040.0 + x2 * (-1.0 / 362880.0 + x2 / 39916800.0))));
  } else {
    const double s = std::sin(0.5 * x);
    c1 = 2.0 * s * s / (a * a);
    c2 = (x - std::sin(x)) / (a * a * a);
  }
  Matrix6d Phi = Matrix6d::Identity();
  Phi.topLeftCorner<3, 3>() = physics::dcm(physics::exp_map(omega_hat_B * dt_s)).transpose();
  Phi.topRightCorner<3, 3>() = -(dt_s * Eigen::Matrix3d::Identity() - c1 * W + c2 * W * W);
  return Phi;
}

Matrix6d gyro_process_noise(double sigma_v, double sigma_u, double dt_s) {
  const double v2 = sigma_v * sigma_v;
  const double u2 = sigma_u * sigma_u;
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
  Matrix6d Q;
  Q.topLeftCorner<3, 3>() = (v2 * dt_s + u2 * dt_s * dt_s * dt_s / 3.0) * I3;
  Q.topRightCorner<3, 3>() = -(u2 * dt_s * dt_s / 2.0) * I3;
  Q.bottomLeftCorner<3, 3>() = -(u2 * dt_s * dt_s / 2.0) * I3;
  Q.bottomRightCorner<3, 3>() = u2 * dt_s * I3;
  return Q;
}

GyroMekf::GyroMekf(const GyroMekfState& initial, const GyroMekfOptions& options)
    : options_(options), state_(initial) {
  if (!std::isfinite(options.sigma_v) || !std::isfinite(options.sigma_u) || options.sigma_v < 0.0 ||
      options.sigma_u < 0.0) {
    throw std::invalid_argument("gyro mekf: sigmas must be finite and >= 0");
  }
  if (!std::isfinite(initial.t_s) || !initial.bias_B.allFinite() || !initial.P.allFinite()) {
    throw std::invalid_argument("gyro mekf: initial state must be finite");
  }
  state_.q_BN = physics::normalized(initial.q_BN);
}

bool GyroMekf::predict(const Eigen::Vector3d& omega_m_B, double dt_s) {
  if (!(dt_s >= 0.0)) {
    throw std::invalid_argument("gyro mekf: dt must be >= 0");
  }
  if (dt_s == 0.0) {
    return true;
  }
  const Eigen::Vector3d omega_hat = rate_estimate(omega_m_B);
  const Matrix6d Phi = gyro_transition_matrix(omega_hat, dt_s);
  Matrix6d P = Phi * state_.P * Phi.transpose() + gyro_process_noise(options_.sigma_v, options_.sigma_u, dt_s);
  symmetrize(P);
  const physics::Quat q = state_.q_BN * physics::exp_map(omega_hat * dt_s);
  if (!P.allFinite() || !q.coeffs().allFinite()) {
    return false;
  }
  state_.q_BN = physics::normalized(q);
  state_.P = P;
  state_.t_s += dt_s;
  return true;
}

UpdateStatus GyroMekf::update(std::span<const VectorMeasurement> measurements, double* nis) {
  return vector_update(state_.q_BN, state_.bias_B, state_.P, measurements, options_.update, nis);
}

}  // namespace qvsim::estimation
