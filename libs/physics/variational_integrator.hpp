#pragma once
// Quaternion variational integrator (Manchester & Peck, JGCD 39(1), 2016), as corrected in
// docs/design/vi_spec.md. Conventions: quaternion.hpp. h = step, c(x) = √(1 − x·x).
//
// State carried between steps: q_k, the body momentum p_k = I_G ω_k + ρ(t_k) and the damper
// momentum π_k = I_D ω_D,k (body axes). One step (kick–drift–kick, vi_spec §4–§5):
//
//   ρ* = ρ(t_k + h/2) (second order; ρ(t_k) optional, the paper's first-order choice)
//   y(φ) = I_G φ + (h/2) ρ*
//   g  = (h/2) [p_k + (h/2) τ(t_k)]
//   rigid / gyrostat:  solve  r(φ) = c(φ) y + φ × y − g = 0                     (corrected Eq. 49/63)
//   with damper:       solve  r_φ = c(φ) y + φ × y − hC(γ − φ) − g = 0
//                             r_γ = I_D c(γ) γ + hC(γ − φ) − (h/2) π_k = 0     (corrected Eqs. 66/67)
//   Newton Jacobian (h/2)J_L = c I_G − y φᵀ/c + S(φ) I_G − S(y)  (Eq. 50), 6×6 block form with damper.
//   q_{k+1} = q_k ⊗ f(φ),  f = [φ; c(φ)]
//   p_{k+1} = (2/h)(c y − φ × y) + (h/2) τ(t_{k+1})       (arriving momentum + end half-kick)
//   π_{k+1} = R(f)ᵀ (2/h) I_D c(γ) γ                     (damper momentum rotated into the new body frame)
//   computed as p_{k+1} = R(f)ᵀ(p_k + (h/2)τ_k + 2C(γ−φ)) + (h/2)τ_{k+1} and π_{k+1} = R(f)ᵀ(π_k − 2C(γ−φ)),
//   equal by the key identity P_A = R(f)ᵀ P_L, so momentum is exact whatever the Newton residual.
//   ω_{k+1} = I_G⁻¹(p_{k+1} − ρ(t_{k+1})),  ω_D = π / I_D
//
// Newton's stopping test (vi_spec §2.2, §7 item 7) is relative to the problem's own scale: stop when
//   ‖r‖∞ ≤ tol · S,   S = max(‖g‖∞, ‖(h/2)ρ*‖∞ [, ‖(h/2)π_k‖∞ with damper])
// (tol = NewtonOptions::tolerance, 1e-14), or at the round-off floor, when the last update is
// ≤ 8ε‖φ‖∞ (‖(φ, γ)‖∞ with damper) and ‖r‖∞ ≤ 1e-9 S. S is the largest momentum term that r is
// formed from, in r's own units ((h/2)·momentum), so the rounding of r is a few ε·S and the test
// takes the same decisions in every unit of mass: scaling I, ρ, τ, I_D and C by s leaves ω(t)
// and q(t) unchanged, and by a power of 2 bit for bit. The spec's max(1, ‖g‖∞) is absolute below
// ‖g‖∞ = 1: it stopped Newton at a relative 1e-14/‖g‖ for small bodies (a CubeSat's energy drifted
// 1000× faster than the paper's body with the same rates, and below I ~ 1e-14 Newton did not
// iterate at all; issue 15). The singularity test is relative to det I_G for the same reason.
//
// Exact properties: the inertial momentum R(q)(p + π) obeys the discrete balance
// H_{k+1} − H_k = (h/2)(R_k τ_k + R_{k+1} τ_{k+1}) (so it is conserved to round-off without torque);
// the free body also conserves ½ p·I⁻¹p exactly. Feasibility (vi_spec §7): a step is accepted only
// if Newton converged with φ·φ < 1 on every iteration, φ·φ ≤ ½ (≤ 90° per step) and det J > 0 (the
// physical branch); otherwise it is split in two recursively, and if that fails too advance()
// throws IntegrationError and leaves the state untouched.
#include <Eigen/Core>

#include "physics/propagator.hpp"

namespace qvsim::physics {

enum class RotorMomentumSample {
  midpoint,  ///< ρ* = ρ(t_k + h/2): second order (recommended, default)
  left_end,  ///< ρ* = ρ(t_k): the paper's / MATLAB code's choice, first order when ρ̇ ≠ 0
};

struct VariationalOptions final {
  NewtonOptions newton;
  RotorMomentumSample rotor_sample = RotorMomentumSample::midpoint;
  /// Also form the 6×6 error-state transition matrix of each step (no damper only).
  bool compute_transition_matrix = false;
};

using Matrix6d = Eigen::Matrix<double, 6, 6>;

class VariationalIntegrator final : public Propagator {
 public:
  explicit VariationalIntegrator(const SpacecraftModel& model, VariationalOptions options = {});

  std::string_view name() const override { return "vi"; }
  void reset(const AttitudeState& state) override;
  StepReport advance(double dt_s) override;
  const AttitudeState& state() const override { return state_; }
  const SpacecraftModel& model() const override { return model_; }
  /// f is unit by construction: |q| leaves 1 by round-off only (6.5e-14 after 1e6 steps, vi_spec
  /// §2.2). 1e-6 is the bound a published TruthState must keep (messages::ValidationLimits).
  double quaternion_norm_tolerance() const override { return 1e-6; }

  /// R(q)(p + π) from the carried momenta (no round trip through ω).
  Vector3d angular_momentum_N() const override;

  /// Replaces ρ(t) and τ(t) from now on (a service does this every tick with held commands).
  /// p is kept, so a change of ρ exchanges momentum between wheels and body, as it must.
  void set_inputs(const Signal3& rotor_momentum_B, const Signal3& torque_ext_B);

  /// Body momentum p = I_G ω + ρ and damper momentum π = I_D ω_D, body axes.
  const Vector3d& body_momentum_B() const { return p_B_; }
  const Vector3d& damper_momentum_B() const { return pi_B_; }

  /// The last (sub)step's increments φ (body) and γ (damper).
  const Vector3d& last_phi() const { return phi_; }
  const Vector3d& last_gamma() const { return gamma_; }
  double last_step_s() const { return h_last_s_; }

  /// What a step carries to the next besides state(): the momenta p and π themselves (reset()
  /// re-forms them from ω, which need not give back the same bits) and Newton's warm start.
  struct Carry final {
    Vector3d p_B = Vector3d::Zero();
    Vector3d pi_B = Vector3d::Zero();
    Vector3d phi = Vector3d::Zero();
    Vector3d gamma = Vector3d::Zero();
    double h_last_s = 0.0;
  };
  Carry carry() const { return {p_B_, pi_B_, phi_, gamma_, h_last_s_}; }
  /// Continues from `state` and `carry` as saved by state() and carry() (a checkpoint): the steps
  /// that follow are bit for bit those the saved integrator would have taken, given the same
  /// inputs (set_inputs before or after). Throws std::invalid_argument for non-finite values.
  void resume(const AttitudeState& state, const Carry& carry);

  /// Increment energy E_d = (2/h²)(φ·I_G φ + I_D γ·γ) of the last (sub)step: decreases every
  /// step with a damper; constant for the free body (vi_spec §6).
  double increment_energy() const;

  /// Error-state transition matrix of the last advance(), chained over its substeps, for the
  /// MEKF's body-frame error x = [δθ; δω], q_true = q̂ ⊗ exp(δθ) (vi_spec §8):
  ///   Φ = [ R(f)ᵀ   h M(φ) J_G⁻¹ I_G ;  0   I_G⁻¹ J_H J_G⁻¹ I_G ],  M = c 1 + φφᵀ/c − S(φ)
  /// with J_G = (h/2)J_L, J_H = (h/2)J_A. Requires compute_transition_matrix and no damper.
  const Matrix6d& transition_matrix() const;

 private:
  struct Increment;  // one solved (sub)step, see the .cpp
  bool solve_step(double h, Increment& out) const;
  bool solve_damped_step(double h, const Vector3d& g, const Vector3d& rho_term, Increment& inc) const;
  void apply_step(double h, const Increment& inc);
  void advance_recursive(double h, int depth, StepReport& report);
  std::string failure_message(double h, int depth, const char* reason) const;
  // Zero inputs are common (free body, no torque) and skip their evaluation on the hot path.
  void update_active_inputs();
  Vector3d rotor_momentum_at(double t_s) const;
  Vector3d torque_at(double t_s) const;

  SpacecraftModel model_;
  VariationalOptions options_;
  Matrix3d inertia_inv_B_;
  double singular_det_ = 0.0;  // |det J| below this is a singular Newton Jacobian
  bool inertia_diagonal_ = false;  // every off-diagonal entry exactly 0: the rigid solve skips them
  bool rotors_active_ = false;
  bool torque_active_ = false;
  AttitudeState state_;
  Vector3d p_B_ = Vector3d::Zero();
  Vector3d pi_B_ = Vector3d::Zero();
  Vector3d phi_ = Vector3d::Zero();    // warm start and last increment
  Vector3d gamma_ = Vector3d::Zero();
  double h_last_s_ = 0.0;             // step the warm start belongs to; 0 = none yet
  Matrix6d stm_ = Matrix6d::Identity();
};

}  // namespace qvsim::physics
