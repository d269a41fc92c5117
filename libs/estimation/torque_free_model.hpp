#pragma once
// The filter's dynamics model (mekf_spec §5 A, §6.1): a torque-free rigid body with known inertia J,
// and its linearisation for the body-frame error state x = [δθ; δω], q_true = q̂ ⊗ exp(δθ):
//
//   ω̇ = f(ω) = −J⁻¹ (ω × Jω)
//   δθ̇ = −S(ω̂) δθ + δω
//   δω̇ = J⁻¹ (S(Jω̂) − S(ω̂) J) δω
//   F(ω̂) = [ −S(ω̂)  1 ;  0  J⁻¹(S(Jω̂) − S(ω̂)J) ]
#include <Eigen/Core>

#include "estimation/mekf_update.hpp"

namespace qvsim::estimation {

class TorqueFreeModel final {
 public:
  /// Throws std::invalid_argument unless J is finite, symmetric and positive definite.
  explicit TorqueFreeModel(const Eigen::Matrix3d& inertia_B);

  Eigen::Vector3d omega_dot(const Eigen::Vector3d& omega_B) const;
  /// F(ω̂) above.
  Matrix6d error_jacobian(const Eigen::Vector3d& omega_B) const;

  const Eigen::Matrix3d& inertia_B() const { return inertia_B_; }
  const Eigen::Matrix3d& inertia_inv_B() const { return inertia_inv_B_; }

 private:
  Eigen::Matrix3d inertia_B_;
  Eigen::Matrix3d inertia_inv_B_;
};

}  // namespace qvsim::estimation
