#pragma once
// TRIAD (Black 1964) with its first-order covariance (mekf_spec §4).
//
//   frame(u, v) = [t₁ t₂ t₃],  t₁ = u/|u|,  t₂ = u×v/|u×v|,  t₃ = t₁×t₂
//   A = frame(b₁, b₂) frame(r₁, r₂)ᵀ   (inertial → body),   q_BN = quat(Aᵀ), w ≥ 0
//
// Vector 1 is the anchor. The inputs need not be unit vectors (TRIAD is scale-invariant), so it
// is exact on noise-free input whatever the lengths. Covariance of the body-frame error δθ
// (q_true = q̂ ⊗ exp(δθ)), with unit b₁, b₂ and per-axis angular sigmas s_i = σ_i / |b_i|:
//
//   P = s₁² 1 + [ (s₂² − s₁²) b₁b₁ᵀ + s₁² (b₁·b₂)(b₁b₂ᵀ + b₂b₁ᵀ) ] / |b₁×b₂|²
//
// (derived to first order for isotropic additive noise of σ_i per component on b_i; the
// spec checked it against a 200 000-sample Monte Carlo).
#include <Eigen/Core>

#include "physics/quaternion.hpp"

namespace qvsim::estimation {

struct TriadSolution final {
  physics::Quat q_BN;               ///< body → inertial
  Eigen::Matrix3d covariance_B;     ///< of δθ (rad²), body axes
};

/// Throws std::invalid_argument if a vector is zero or non-finite, or if either pair is
/// collinear (sin of the angle below 1e-9): TRIAD has no solution then.
TriadSolution triad(const Eigen::Vector3d& b1_B, const Eigen::Vector3d& b2_B, const Eigen::Vector3d& r1_N,
                    const Eigen::Vector3d& r2_N, double sigma1, double sigma2);

}  // namespace qvsim::estimation
