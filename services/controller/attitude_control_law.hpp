#pragma once
// The controller's laws, free of the bus (controller_service.hpp runs them on a schedule).
//
// Detumble (rate damping):  u = −K_d ω.
//   With wheels only the inertial momentum H is conserved, and d/dt ½ωᵀIω = ωᵀu − ωᵀ(ω × (Iω + ρ))
//   = −K_d |ω|²: body rate decays while the wheels take up H.
//
// Inertial pointing / slew, in the manner of Basilisk's MRP feedback (mrpFeedback, ω_RN = 0),
// with the rate reference saturated so a large slew keeps within the wheels' momentum budget:
//   q_BR = q_RN† ⊗ q_BN,  σ = MRP(q_BR) = q_v / (1 + q_w)  (shadow set: q_w ≥ 0, so |σ| ≤ 1)
//   ω_ref = −(K/P) σ, scaled down to |ω_ref| ≤ ω_max
//   u = −P (ω − ω_ref) + ω × (I ω + ρ)
// Unsaturated this is u = −Kσ − Pω + ω × (Iω + ρ): the gyroscopic term (wheel momentum ρ
// included) cancels the body's ω × (Iω + ρ), leaving I ω̇ = −Kσ − Pω, which for small errors is
// I θ̈ = −(K/4) θ − P θ̇ (σ ≈ θ/4).
//
// Allocation: the body feels −G τ_w from wheel motor torques τ_w (G = spin axes as columns), so
//   τ_w = −G⁺ u,  G⁺ = Gᵀ (G Gᵀ)⁻¹ (least-norm),
// then scaled by one common factor so every |τ_w,i| ≤ max_torque_i: the torque keeps its
// direction when it saturates (clipping each wheel alone would turn it).
#include <vector>

#include <Eigen/Core>

#include "core/sim_scenario.hpp"
#include "physics/quaternion.hpp"
#include "physics/reaction_wheels.hpp"

namespace qvsim::services {

/// MRP of the attitude error q_BR = q_RN† ⊗ q_BN, shadow set (|σ| ≤ 1).
Eigen::Vector3d mrp_error(const physics::Quat& q_BN, const physics::Quat& q_RN);

class AttitudeControlLaw final {
 public:
  /// Throws std::invalid_argument if the wheel axes do not span space.
  AttitudeControlLaw(const core::ControllerConfig& config, const Eigen::Matrix3d& inertia_B,
                     const std::vector<physics::ReactionWheel>& wheels);

  /// u = −K_d ω (N m, body).
  Eigen::Vector3d detumble_torque(const Eigen::Vector3d& omega_BN_B) const;

  /// The pointing law above; rho_B is the wheels' momentum relative to the body.
  Eigen::Vector3d pointing_torque(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B,
                                  const Eigen::Vector3d& rho_B) const;

  struct Allocation final {
    Eigen::VectorXd wheel_torques_N_m;  ///< τ_w, within the torque limits
    Eigen::Vector3d torque_B;           ///< what they deliver to the body, −G τ_w
    double scale = 1.0;                 ///< ≤ 1: the common factor applied for saturation
  };
  Allocation allocate(const Eigen::Vector3d& torque_request_B) const;

 private:
  core::ControllerConfig config_;
  Eigen::Matrix3d inertia_B_;
  Eigen::Matrix3Xd axes_B_;
  Eigen::MatrixX3d pseudo_inverse_;
  Eigen::VectorXd max_torque_N_m_;
};

}  // namespace qvsim::services
