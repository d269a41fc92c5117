#pragma once
// The scenario's random disturbance torque (dynamics.disturbance_torque; issue 15): a zero-mean
// white external torque, held over each dynamics tick, of the kind the dynamics-driven
// estimator's process noise q_w stands for (mekf_spec §6.4). With it, a closed-loop truth has the
// noise the filter's model assumes, and the filter's NEES can be judged against its χ² band.
//
// What q_w means (mekf_spec §6.4): the filter's rate error is driven by continuous white angular
// acceleration w(t) in body axes, E[w(t) w(s)ᵀ] = q_w I₃ δ(t − s), q_w in rad²/s³. Over an interval
// Δt that noise alone gives the discrete covariance (attitude δθ, rate δω)
//   Q_d(Δt) = q_w [[Δt³/3 I, Δt²/2 I], [Δt²/2 I, Δt I]].
//
// The truth's version, for an angular-acceleration PSD q (the scenario's key, in rad²/s³): on tick
// k, [t_k, t_k + h) with h = dynamics.tick_s, the external torque
//   τ_k = J σ n_k,   n_k ~ N(0, I₃) independent per tick,   σ = √(q / h)   (rad/s²).
// The external torque enters J ω̇ = τ − ω × (Jω + ρ) − ρ̇ (vi_spec §4), so the angular acceleration
// it adds is exactly J⁻¹τ_k = σ n_k: isotropic in body axes for any inertia, as the filter's w is
// (a torque of one σ on every axis would not be, unless J ∝ I). Over N = Δt/h ticks, with the
// body's own dynamics frozen (the linearisation the filter's Q_d makes too), tick k (j = N − 1 − k
// ticks before the end) adds σ n_k h to the rate and σ n_k h² (j + ½) to the attitude, so
//   rate      Cov = N σ² h² I                 = σ² h Δt I
//   cross     Cov = σ² h³ Σ_{j<N} (j + ½) I    = σ² h Δt²/2 I
//   attitude  Cov = σ² h⁴ Σ_{j<N} (j + ½)² I   = σ² h (Δt³/3 − h² Δt/12) I.
// σ² = q/h therefore reproduces Q_d's rate and cross blocks exactly and its attitude block to
// −q h² Δt/12, a relative h²/(4 Δt²) (2.5e-5 for the shipped h = 0.01 s and Δt = 1 s): for any
// filter interval much longer than h the held torque is white noise of PSD q. q = q_w matches the
// filter's model.
//
// The two ticks differ, and need not agree: the dynamics holds the torque over its tick h, the
// filter adds Q_d once per measurement interval Δt (1 s in the shipped scenarios) and substeps its
// VI at estimator.h_max_s. The PSD is what they share: σ scales as 1/√h, so a finer dynamics tick
// draws larger, shorter torques of the same PSD, and the filter's q_w stays what it is.
//
// Determinism: tick k's draw is RandomStream(derive_seed(stream, k)).normal3() with stream =
// derive_seed(scenario seed, kDisturbanceStream) (estimation/random_stream.hpp): a function of the
// seed and k only. The same seed gives the same torques; a dynamics resumed from a checkpoint at
// tick k draws the uninterrupted run's torques with nothing added to the checkpoint. Off (q = 0,
// the default) the dynamics never calls this and every existing digest is unchanged.
#include <cstdint>

#include <Eigen/Core>

namespace qvsim::services {

/// Stream id of the disturbance's random stream, outside the vector sensors' 32-bit ids and next
/// to the gyro's (sensors_service.hpp: kGyroStream = 2³²).
inline constexpr std::uint64_t kDisturbanceStream = (std::uint64_t{1} << 32) + 1;

class DisturbanceTorque final {
 public:
  /// inertia_B SPD (the body's J), psd_rad2_s3 > 0 and finite, tick_s > 0; std::invalid_argument otherwise.
  DisturbanceTorque(const Eigen::Matrix3d& inertia_B, double psd_rad2_s3, double tick_s, std::uint64_t seed);

  /// τ_k in body axes (N m), held over tick k: J σ n_k (the header).
  Eigen::Vector3d torque_B(std::uint64_t tick) const;

  /// σ = √(q / h), the per-axis angular acceleration of one tick (rad/s²).
  double sigma_rad_s2() const { return sigma_; }

 private:
  Eigen::Matrix3d inertia_B_;
  double sigma_;
  std::uint64_t stream_;
};

}  // namespace qvsim::services
