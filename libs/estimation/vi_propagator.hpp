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

 private:
  ViPropagatorOptions options_;
  physics::VariationalIntegrator integrator_;  // scratch: reset at every call
};

}  // namespace qvsim::estimation
