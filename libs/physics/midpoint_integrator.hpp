#pragma once
// Baseline: implicit midpoint rule x₁ = x₀ + h F(t + h/2, (x₀ + x₁)/2), solved by full Newton with
// the analytic Jacobian of RigidBodyOde, to ‖r‖∞ ≤ tol·max(1,‖x₁‖∞) or a negligible update
// ‖Δx‖∞ ≤ 4ε·max(1,‖x₁‖∞) (vi_spec §9; the negligible-update test matters for stiff damping, where
// the residual stalls on a round-off floor, §7 item 7). Newton starts from x₁ = x₀.
//
// The midpoint rule keeps every quadratic first integral exactly: for the free body E, |I ω| and
// |q|; with the damper |I ω + I_D ω_D| and a monotone energy (E₁ − E₀ = −h C |ω̄_D − ω̄|²).
//
// A step whose Newton iteration fails (cap reached, non-finite residual, singular matrix) is split
// into two halves recursively, at most NewtonOptions::max_subdivision_depth deep; if that fails too,
// advance() throws IntegrationError and the state is unchanged. StepReport.newton_iterations and
// rhs_evaluations include the work of failed attempts; substeps counts the steps finally taken.
#include "physics/propagator.hpp"
#include "physics/rigid_body_ode.hpp"

namespace qvsim::physics {

class MidpointIntegrator final : public Propagator {
 public:
  explicit MidpointIntegrator(const SpacecraftModel& model, NewtonOptions newton = {});

  std::string_view name() const override { return "midpoint"; }
  void reset(const AttitudeState& state) override;
  /// One midpoint step of size dt (subdivided like the VI when Newton fails).
  StepReport advance(double dt_s) override;
  const AttitudeState& state() const override { return state_; }
  const SpacecraftModel& model() const override { return ode_.model(); }
  /// |q|² is a quadratic invariant of the midpoint rule: it leaves 1 by round-off only (1.1e-10
  /// after 1e6 steps, vi_spec §10.3). 1e-6 is the bound a published TruthState must keep
  /// (messages::ValidationLimits).
  double quaternion_norm_tolerance() const override { return 1e-6; }

 private:
  RigidBodyOde ode_;
  NewtonOptions newton_;
  AttitudeState state_;
};

}  // namespace qvsim::physics
