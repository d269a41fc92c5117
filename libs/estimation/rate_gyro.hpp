#pragma once
// Rate gyro with white rate noise and a random-walk bias (Farrenkopf's model, the one the
// gyro-driven MEKF of mekf_spec §5 C assumes):
//
//   continuous   ω_m = ω + β + η_v,   β̇ = η_u,   E[η_v η_vᵀ] = σ_v² δ(t) 1,  E[η_u η_uᵀ] = σ_u² δ(t) 1
//   discrete, sample period Δt (exact for the rate averaged over the sample; Crassidis & Junkins):
//     β_{k+1} = β_k + σ_u √Δt · N₁
//     ω_m,k+1 = ω_{k+1} + ½ (β_{k+1} + β_k) + √(σ_v²/Δt + σ_u² Δt/12) · N₂
//
// σ_v is the angle random walk (rad/√s), σ_u the rate random walk (rad/s^{3/2}). One seeded
// random stream per gyro.
#include <cstdint>

#include <Eigen/Core>

#include "estimation/random_stream.hpp"

namespace qvsim::estimation {

struct GyroMeasurement final {
  double t_s = 0.0;
  std::uint64_t seq = 0;
  Eigen::Vector3d omega_m_B = Eigen::Vector3d::Zero();  ///< measured body rate (rad/s)
};

struct RateGyroConfig final {
  double sample_period_s = 0.1;                           ///< Δt > 0
  double sigma_v = 0.0;                                   ///< ARW, rad/√s
  double sigma_u = 0.0;                                   ///< RRW, rad/s^{3/2}
  Eigen::Vector3d initial_bias_B = Eigen::Vector3d::Zero();  ///< β₀ (rad/s)
};

class RateGyro final {
 public:
  /// Throws std::invalid_argument for non-finite entries, Δt ≤ 0 or negative sigmas.
  RateGyro(const RateGyroConfig& config, std::uint64_t seed);

  /// The measurement one sample period after the previous one (the first call is one period
  /// after t₀, with the bias starting at β₀). ω is the true rate the gyro senses: for an
  /// integrating gyro (what the gyro-driven MEKF assumes) the mean rate of the sample interval,
  /// log(q(t − Δt)† ⊗ q(t))/Δt; for a sampling one the rate at t.
  GyroMeasurement measure(double t_s, const Eigen::Vector3d& omega_true_B);

  /// The true bias β at the last measurement (truth side, for tests and diagnostics).
  const Eigen::Vector3d& bias_B() const { return bias_B_; }
  const RateGyroConfig& config() const { return config_; }

 private:
  RateGyroConfig config_;
  RandomStream noise_;
  Eigen::Vector3d bias_B_;
  std::uint64_t next_seq_ = 0;
};

}  // namespace qvsim::estimation
