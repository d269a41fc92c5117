#include "estimation/torque_free_model.hpp"

#include <stdexcept>

#include <Eigen/Cholesky>

#include "physics/quaternion.hpp"

namespace qvsim::estimation {

TorqueFreeModel::TorqueFreeModel(const Eigen::Matrix3d& inertia_B) : inertia_B_(inertia_B) {
  const Eigen::LLT<Eigen::Matrix3d> llt(inertia_B);
  if (!inertia_B.allFinite() || (inertia_B - inertia_B.transpose()).norm() > 1e-12 * inertia_B.norm() ||
      llt.info() != Eigen::Success) {
    throw std::invalid_argument("torque-free model: inertia must be finite, symmetric and positive definite");
  }
  inertia_inv_B_ = llt.solve(Eigen::Matrix3d::Identity());
}

Eigen::Vector3d TorqueFreeModel::omega_dot(const Eigen::Vector3d& omega_B) const {
  return -inertia_inv_B_ * omega_B.cross(inertia_B_ * omega_B);
}

Matrix6d TorqueFreeModel::error_jacobian(const Eigen::Vector3d& omega_B) const {
  Matrix6d F = Matrix6d::Zero();
  F.topLeftCorner<3, 3>() = -physics::skew(omega_B);
  F.topRightCorner<3, 3>().setIdentity();
  F.bottomRightCorner<3, 3>() =
      inertia_inv_B_ * (physics::skew(inertia_B_ * omega_B) - physics::skew(omega_B) * inertia_B_);
  return F;
}

}  // namespace qvsim::estimation
