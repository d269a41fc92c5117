#pragma once
// The attitude model every integrator shares: a carrier body with rotors (a gyrostat whose rotor
// momentum ρ(t) is an input), an external body-axes torque τ(t), and an optional Kane damper.
//
// Continuous equations (vi_spec §3–§5, corrected seed Eqs. 46/64):
//   I_G ω̇ + ρ̇ + ω × (I_G ω + ρ) = τ_ext + C (ω_D − ω)
//   I_D (ω̇_D + ω × ω_D)         = −C (ω_D − ω)
//   q̇ = ½ q ⊗ [ω; 0]
// I_G is the rotor-mass-corrected inertia (seed Eq. 44): I_G = I_B + Σ_r (I_r − m_r S(x_r)²).
// The damper's mass belongs in I_G through its parallel-axis term; its own I_D does not.
#include <optional>
#include <span>

#include <Eigen/Core>

#include "physics/quaternion.hpp"
#include "physics/signal.hpp"

namespace qvsim::physics {

/// A spherical Kane damper: scalar inertia and viscous coupling to the body.
struct KaneDamper final {
  double inertia_kg_m2 = 0.0;   ///< I_D > 0
  double damping_N_m_s = 0.0;   ///< C ≥ 0
};

/// One rotor (reaction wheel), for the gyrostat inertia of seed Eq. 44.
struct Rotor final {
  Matrix3d inertia_B = Matrix3d::Zero();  ///< about its own centre of mass, body axes
  double mass_kg = 0.0;
  Vector3d position_B = Vector3d::Zero();  ///< centre of mass relative to the system's
};

/// I_G = I_B + Σ_r (I_r − m_r S(x_r)²).
Matrix3d gyrostat_inertia(const Matrix3d& inertia_body_B, std::span<const Rotor> rotors);

struct SpacecraftModel final {
  Matrix3d inertia_B = Matrix3d::Identity();  ///< I_G, symmetric positive definite (kg m²)
  Signal3 rotor_momentum_B;                   ///< ρ(t): rotor momentum relative to the body (N m s)
  Signal3 torque_ext_B;                       ///< τ_ext(t), body axes (N m)
  std::optional<KaneDamper> damper;
};

/// Throws std::invalid_argument naming the reason: non-finite entries, an asymmetric or
/// non-positive-definite inertia, a damper with I_D ≤ 0 or C < 0.
void validate(const SpacecraftModel& model);

/// The state every integrator exposes.
struct AttitudeState final {
  double t_s = 0.0;
  Quat q_BN = Quat::Identity();          ///< body → inertial
  Vector3d omega_BN_B = Vector3d::Zero();  ///< body rate, body axes (rad/s)
  Vector3d omega_DN_B = Vector3d::Zero();  ///< damper absolute rate, body axes (rad/s); unused without damper
};

/// E = ½ ω·I_G ω + ½ I_D |ω_D|². The rotors' own spin energy is not included: ρ(t) is an input,
/// and the rotor inertias it would need are not part of the attitude model.
double kinetic_energy(const SpacecraftModel& model, const AttitudeState& state);

/// Body-axes total momentum p + π = I_G ω + ρ(t) + I_D ω_D.
Vector3d angular_momentum_B(const SpacecraftModel& model, const AttitudeState& state);

/// Inertial total momentum H_N = R(q_BN) (I_G ω + ρ + I_D ω_D), with q normalised first.
Vector3d angular_momentum_N(const SpacecraftModel& model, const AttitudeState& state);

}  // namespace qvsim::physics
