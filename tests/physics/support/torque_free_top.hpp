#pragma once
// The analytic torque-free asymmetric top (Landau & Lifshitz, Mechanics §37), the exact
// reference for the free-body tests. Test-only.
//
// Principal inertias I₁ < I₂ < I₃, energy 2E = Σ Iᵢωᵢ², momentum M² = Σ Iᵢ²ωᵢ². Two regimes:
//   M² > 2E I₂: circulation about the major axis (ω₃ keeps its sign),  cn axis a = 1, dn axis c = 3
//   M² < 2E I₂: circulation about the minor axis (ω₁ keeps its sign),  cn axis a = 3, dn axis c = 1
// In both,  ω_a = A cn(u),  ω₂ = σ B sn(u),  ω_c = σ C dn(u),  u = λ t + u₀,  σ = sign ω_c(0):
//   major:  A² = (2EI₃ − M²)/(I₁(I₃−I₁)),  B² = (2EI₃ − M²)/(I₂(I₃−I₂)),  C² = (M² − 2EI₁)/(I₃(I₃−I₁)),
//           λ² = (I₃−I₂)(M² − 2EI₁)/(I₁I₂I₃),  m = k² = (I₂−I₁)(2EI₃ − M²)/((I₃−I₂)(M² − 2EI₁))
//   minor:  A² = (M² − 2EI₁)/(I₃(I₃−I₁)),  B² = (M² − 2EI₁)/(I₂(I₂−I₁)),  C² = (2EI₃ − M²)/(I₁(I₃−I₁)),
//           λ² = (I₂−I₁)(2EI₃ − M²)/(I₁I₂I₃),  m = (I₃−I₂)(M² − 2EI₁)/((I₂−I₁)(2EI₃ − M²))
// (substitute into Iᵢω̇ᵢ = (Iⱼ − Iₖ)ωⱼωₖ with sn' = cn dn, cn' = −sn dn, dn' = −m sn cn to check the
// signs: the product of the three signs must be +1). u₀ comes from am(u₀) = atan2(sn u₀, cn u₀).
// The differences 2EI₃ − M² etc. are formed as sums of non-negative terms, without cancellation.
//
// Attitude: Z-X-Z Euler angles about the inertial momentum. With the body axes relabelled
// cyclically (j, k, a), a = the cn axis (so that ω_j, ω_k never vanish together, the angles are
// never singular), the body → H-frame rotation is R = R_z(φ) R_x(θ) R_z(ψ) and
//   b = p_B / M = (sin θ sin ψ, sin θ cos ψ, cos θ)  in (j, k, a) components
//   φ̇ = M (I_j ω_j² + I_k ω_k²) / (I_j² ω_j² + I_k² ω_k²)
// φ̇ has the period P = 2K/λ of ω², so φ(t) = n Φ_P + ∫₀^r φ̇ (t = nP + r): one period is
// tabulated once with composite 8-point Gauss–Legendre and each call adds one panel.
// The inertial frame is fixed by q(0) = q₀, φ(0) = 0.
#include <array>

#include <Eigen/Core>

#include "physics/quaternion.hpp"

namespace qvsim::physics::testing {

class TorqueFreeTop final {
 public:
  /// principal_inertia strictly increasing; omega0_B and q0_BN at t = 0 in principal axes.
  /// Throws std::invalid_argument for equal inertias or a start on the separatrix (M² = 2E I₂).
  TorqueFreeTop(const Vector3d& principal_inertia, const Vector3d& omega0_B, const Quat& q0_BN = Quat::Identity());

  Vector3d omega_B(double t_s) const;
  Quat q_BN(double t_s) const;

  double energy() const { return energy_; }
  const Vector3d& momentum_N() const { return momentum_N_; }
  double parameter_m() const { return m_; }
  bool major_axis_circulation() const { return a_ == 0; }
  /// Period of ω(t): 4K/λ.
  double omega_period_s() const;

 private:
  double precession_rate(double t_s) const;
  double precession_angle(double t_s) const;
  Matrix3d h_frame_from_body(double t_s) const;

  static constexpr int kPanels = 64;

  Vector3d inertia_;
  double energy_ = 0.0;
  double momentum_ = 0.0;
  Vector3d momentum_N_;
  int a_ = 0;  // cn axis (0-based); the dn axis is 2 − a_, the sn axis 1
  int j_ = 1;  // Euler (j, k, a): cyclic
  int k_ = 2;
  double amp_a_ = 0.0;
  double amp_2_ = 0.0;
  double amp_c_ = 0.0;
  double sigma_ = 1.0;
  double lambda_ = 0.0;
  double m_ = 0.0;
  double u0_ = 0.0;
  double period_phi_ = 0.0;                      // P = 2K/λ
  std::array<double, kPanels + 1> phi_table_{};  // φ at panel boundaries over one period
  Matrix3d n_from_h_frame_;
};

}  // namespace qvsim::physics::testing
