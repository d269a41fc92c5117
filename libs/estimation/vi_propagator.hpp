#pragma once
// Variational-integrator prediction of the dynamics-driven MEKF (mekf_spec §6.2, ω-state): the
// mean is physics::VariationalIntegrator (torque-free, inertia J) restarted from (q̂, ω̂) at every
// call, the transition matrix its exact linearisation (vi_spec §8), chained over the substeps:
//
//   Φ_sub = [ R(f)ᵀ   h M(φ) J_G⁻¹ J ;  0   J⁻¹ J_H J_G⁻¹ J ],   Φ = Φ_n ⋯ Φ₁
//
// Substeps h = Δt/n with n = max(substep_count(Δt, h_max), substep_count(Δt, θ_max/|ω̂|)): the
// θ_max guard keeps the rotation per step ≤ θ_max (default 0.5 rad ≈ 30°), well inside the fold
// of the discrete Legendre map (h|ω| ≈ 1.13 for J = diag(1,2,3)). VI-s = defaults; VI-1 (the
// paper's one VI step per sample) = h_max = θ_max = ∞. In both cases a step that Newton cannot
// solve is split in two recursively by the integrator itself (this is what VI-1 does at 10 s
// and 20 s for the Fig. 9 body); beyond its subdivision depth propagate() throws.
// Note that Φ is exact for the VI map, not for the physical flow: the VI's O(h²) phase error is
// what degrades VI-1 at long sample periods.
//
// Known inputs (propagate_known, error_state_propagator.hpp): the integrator is given
// ρ(t) = h_wheels_B + ḣ_wheels_B·(t − t_k) and τ(t) = τ_ext_B (physics::Signal3), i.e. the gyrostat
// with torque of vi_spec §4–§5. Linearising one substep about the solved (φ, y), with the inputs
// known (not states) and in body axes:
//   p_k = J ω_k + ρ(t_k)                      ⇒ δp_k = J δω   (ρ is an input: no δ)
//   g = (h/2)(p_k + (h/2)τ)                   ⇒ δg = (h/2) J δω
//   r(φ) = c y + φ × y − g,  y = Jφ + (h/2)ρ* ⇒ J_G δφ = δg ⇒ δφ = (h/2) J_G⁻¹ J δω
//   p_{k+1} = (2/h)(c y − φ × y) + (h/2)τ     ⇒ δp_{k+1} = (2/h) J_H δφ
//   ω_{k+1} = J⁻¹(p_{k+1} − ρ(t_{k+1}))         ⇒ δω⁺ = J⁻¹ J_H J_G⁻¹ J δω
//   q_{k+1} = q_k ⊗ f(φ)                       ⇒ δθ⁺ = R(f)ᵀ δθ + h M(φ) J_G⁻¹ J δω
// Nothing in the step depends on q (τ and ρ are body-fixed), so the lower-left block stays 0: Φ has
// the torque-free closed form above, evaluated at the input-driven (φ, y) — the inputs enter
// through y ∋ (h/2)ρ* and through the φ solved with g ∋ (h/2)²τ. (An inertial torque such as
// gravity gradient would add a δθ column; it is not a known input here.) Zero inputs take
// exactly the torque-free path, so propagate() and the §9C reproduction keep their bits.
#include "estimation/error_state_propagator.hpp"
#include "estimation/torque_free_model.hpp"
#include "physics/variational_integrator.hpp"

namespace qvsim::estimation {

struct ViPropagatorOptions final {
  double h_max_s = 0.1;                ///< > 0; ∞ = one step per interval
  double max_step_rotation_rad = 0.5;  ///< > 0; ∞ = no guard
};

class ViPropagator final : public ErrorStatePropagator {
 public:
  /// Throws std::invalid_argument for h_max ≤ 0 or θ_max ≤ 0.
  ViPropagator(const TorqueFreeModel& model, ViPropagatorOptions options);

  std::string_view name() const override { return "vi"; }
  Prediction propagate(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B, double dt_s) override;
  /// Accepts any finite inputs (header comment); throws std::invalid_argument otherwise.
  Prediction propagate_known(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B, double dt_s,
                             const KnownInputs& u) override;

 private:
  ViPropagatorOptions options_;
  physics::VariationalIntegrator integrator_;  // scratch: reset at every call
};

}  // namespace qvsim::estimation
