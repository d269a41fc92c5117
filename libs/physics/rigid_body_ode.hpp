#pragma once
// The (q, ω, ω_D) ODE of SpacecraftModel, for the Runge–Kutta and midpoint baselines
// (vi_spec §9). q is integrated as four free components and NOT renormalised, so the baselines'
// drift of |q| is visible, as in the spec's reference numbers.
//
//   x = [q_x q_y q_z q_w | ω (3) | ω_D (3)]                      (10 components; ω_D ≡ 0 without damper)
//   q̇   = ½ q ⊗ [ω; 0]
//   ω̇   = I_G⁻¹ (τ(t) − ω × (I_G ω + ρ(t)) − ρ̇(t) + C (ω_D − ω))
//   ω̇_D = −ω × ω_D − (C / I_D)(ω_D − ω)
#include <Eigen/Core>

#include "physics/spacecraft_model.hpp"

namespace qvsim::physics {

using OdeVector = Eigen::Matrix<double, 10, 1>;
using OdeJacobian = Eigen::Matrix<double, 10, 10>;

OdeVector to_ode_vector(const AttitudeState& state);
/// q is copied as is (not normalised); t_s is set by the caller.
AttitudeState from_ode_vector(const OdeVector& x, double t_s);

class RigidBodyOde final {
 public:
  /// Throws std::invalid_argument for an invalid model (see validate()).
  explicit RigidBodyOde(const SpacecraftModel& model);

  OdeVector rate(double t_s, const OdeVector& x) const;
  /// ∂rate/∂x, analytic.
  OdeJacobian jacobian(double t_s, const OdeVector& x) const;

  const SpacecraftModel& model() const { return model_; }

 private:
  SpacecraftModel model_;
  Matrix3d inertia_inv_B_;
};

}  // namespace qvsim::physics
