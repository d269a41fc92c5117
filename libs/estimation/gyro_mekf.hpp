#pragma once
// Gyro-driven MEKF (Lefferts–Markley–Shuster; mekf_spec §5 C) for spacecraft that carry a rate
// gyro: no dynamics model, error state x = [δθ; δβ] with q_true = q̂ ⊗ exp(δθ) (body axes) and
// gyro bias β (ω_m = ω + β + η_v, β̇ = η_u; rate_gyro.hpp).
//
// Predict over Δt with the gyro sample ω_m held:
//   ω̂ = ω_m − β̂,   q̂⁺ = q̂ ⊗ exp(ω̂ Δt),   β̂⁺ = β̂
//   Φ = [ Θ  Ψ ; 0  1 ],   Θ = R(exp(ω̂Δt))ᵀ,   a = |ω̂|, W = S(ω̂),
//   Ψ = −( Δt 1 − (1 − cos aΔt)/a² W + (aΔt − sin aΔt)/a³ W² )      (series for small a)
//   Q_d = [ (σ_v²Δt + σ_u²Δt³/3) 1   −(σ_u²Δt²/2) 1 ;  −(σ_u²Δt²/2) 1   σ_u²Δt 1 ]
//   P ← Φ P Φᵀ + Q_d, symmetrised.
// Update and reset: mekf_update.hpp, with β̂ ← β̂ + δβ.
#include <span>

#include <Eigen/Core>

#include "estimation/mekf_update.hpp"

namespace qvsim::estimation {

struct GyroMekfState final {
  double t_s = 0.0;
  physics::Quat q_BN = physics::Quat::Identity();
  Eigen::Vector3d bias_B = Eigen::Vector3d::Zero();  ///< β̂ (rad/s)
  Matrix6d P = Matrix6d::Identity();
};

struct GyroMekfOptions final {
  double sigma_v = 0.0;  ///< gyro ARW (rad/√s), ≥ 0
  double sigma_u = 0.0;  ///< gyro RRW (rad/s^{3/2}), ≥ 0
  UpdateOptions update;
};

/// Φ above for the bias-corrected rate ω̂ over Δt.
Matrix6d gyro_transition_matrix(const Eigen::Vector3d& omega_hat_B, double dt_s);
/// Q_d above.
Matrix6d gyro_process_noise(double sigma_v, double sigma_u, double dt_s);

class GyroMekf final {
 public:
  /// Throws std::invalid_argument for negative or non-finite sigmas or a non-finite state.
  GyroMekf(const GyroMekfState& initial, const GyroMekfOptions& options);

  /// Propagates by dt ≥ 0 with the measured rate ω_m held over the interval.
  /// Returns false (state untouched) if the result is not finite.
  bool predict(const Eigen::Vector3d& omega_m_B, double dt_s);
  /// The vector update (mekf_update.hpp); when applied, *nis (if given) is the batch's NIS.
  UpdateStatus update(std::span<const VectorMeasurement> measurements, double* nis = nullptr);

  /// The bias-corrected rate ω̂ = ω_m − β̂.
  Eigen::Vector3d rate_estimate(const Eigen::Vector3d& omega_m_B) const { return omega_m_B - state_.bias_B; }
  const GyroMekfState& state() const { return state_; }
  CovarianceHealth health() const { return check_covariance(state_.P); }

 private:
  GyroMekfOptions options_;
  GyroMekfState state_;
};

}  // namespace qvsim::estimation
