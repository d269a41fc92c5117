#pragma once
// The one measurement update, reset and covariance health check shared by every MEKF in this
// library (mekf_spec §3, §7). The error state is x = [δθ; δx₂] (6), with the body-frame attitude
// error q_true = q̂ ⊗ exp(δθ) and δx₂ the additive error of the second block (ω for the
// dynamics-driven MEKF, the gyro bias β for the gyro-driven one).
//
// Vector measurement i (reference r_i, σ_i):  b̂_i = A(q̂) r_i,  y_i = b_i − b̂_i,
//   H_i = [ S(b̂_i)  0₃ ]   (from A_true r ≈ (1 − S(δθ)) b̂ = b̂ + S(b̂) δθ),   R_i = σ_i² 1₃.
//
// The vectors are processed in blocks at ONE linearisation point (the prior q̂), Murrell style:
//   y' = y_block − H_block δx,  S = H P Hᵀ + R,  Kᵀ = S⁻¹ H P (Cholesky solve, no inverse),
//   δx ← δx + K y',  P ← (1 − KH) P (1 − KH)ᵀ + K R Kᵀ (Joseph),  P ← (P + Pᵀ)/2.
// batch = blocks of up to four vectors, sequential = one vector per block; for block-diagonal R
// both give the stacked batch result to round-off. Then the reset:
//   q̂ ← normalise(q̂ ⊗ exp(δθ)),  x̂₂ ← x̂₂ + δx₂,  δx ← 0,
// optionally with the covariance reset P ← T P Tᵀ, T = blkdiag(1 − ½ S(δθ), 1) (off by default).
//
// The normalised innovation squared of the batch against the prior (q̂, P), from the same Cholesky
// factors:  NIS = Σ_blocks y'ᵀ S⁻¹ y'  (dof 3 per vector). For one block (batch mode, ≤ 4 vectors)
// that is the stacked yᵀ S⁻¹ y itself; for more blocks it is the stacked value to round-off, since
// each block's y' and S are the innovation and its covariance given the earlier blocks.
#include <cstddef>
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "estimation/vector_sensor.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::estimation {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

enum class UpdateMode {
  batch,       ///< stacked blocks (the reference)
  sequential,  ///< one vector at a time (Murrell), same linearisation point
};

struct UpdateOptions final {
  UpdateMode mode = UpdateMode::batch;
  bool covariance_reset = false;
};

enum class UpdateStatus {
  applied,
  innovation_not_positive_definite,  ///< S failed its Cholesky factorisation
  not_finite,                        ///< the correction or P⁺ came out non-finite
};

/// The correction δx and posterior covariance, before the reset, and the batch's NIS.
struct Correction final {
  UpdateStatus status = UpdateStatus::applied;
  Vector6d dx = Vector6d::Zero();
  Matrix6d P = Matrix6d::Zero();
  double nis = 0.0;  ///< yᵀ S⁻¹ y against the prior (see above); meaningful only if status is applied
};

/// Throws std::invalid_argument for a non-finite measurement or σ ≤ 0.
Correction compute_correction(const physics::Quat& q_BN, const Matrix6d& P,
                              std::span<const VectorMeasurement> measurements, UpdateMode mode);

/// q̂ ← normalise(q̂ ⊗ exp(δθ)), x̂₂ ← x̂₂ + δx₂.
void apply_reset(const Vector6d& dx, physics::Quat& q_BN, Eigen::Vector3d& x2);

/// compute_correction + reset (+ optional covariance reset). On a status other than applied,
/// nothing is modified (nor *nis); when applied, *nis (if given) is the correction's NIS.
UpdateStatus vector_update(physics::Quat& q_BN, Eigen::Vector3d& x2, Matrix6d& P,
                           std::span<const VectorMeasurement> measurements, const UpdateOptions& options,
                           double* nis = nullptr);

/// Running statistics of the NIS of a filter's updates, as the estimator reports them: the last
/// value and the mean of NIS/dof (≈ 1 for a consistent filter, E[NIS] = dof).
struct NisStatistics final {
  double last = 0.0;           ///< NIS of the last update recorded
  std::uint32_t last_dof = 0;  ///< its degrees of freedom (3 per vector); 0 before the first
  double per_dof_sum = 0.0;    ///< Σ NIS/dof over the updates that brought new information
  std::uint64_t count = 0;     ///< their number

  /// Records an update of `vectors` vectors. new_information = false (the replay of a batch already
  /// counted) refreshes `last` only; a non-finite value is ignored.
  void record(double nis, std::size_t vectors, bool new_information);
  double per_dof_mean() const { return count > 0 ? per_dof_sum / static_cast<double>(count) : 0.0; }
};

/// P ← (P + Pᵀ)/2.
void symmetrize(Matrix6d& P);

struct CovarianceHealth final {
  bool finite = false;
  bool symmetric = false;           ///< max|P − Pᵀ| ≤ 1e-12 · max|P|
  bool positive_definite = false;   ///< min eigenvalue > 0
  double min_eigenvalue = 0.0;
  bool ok() const { return finite && symmetric && positive_definite; }
};

CovarianceHealth check_covariance(const Matrix6d& P);

}  // namespace qvsim::estimation
