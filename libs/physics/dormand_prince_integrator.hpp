#pragma once
// Baseline: adaptive Dormand–Prince 5(4) with FSAL, the method of MATLAB's ode45, with its
// defaults RelTol = 1e-3 and AbsTol = 1e-6 (settable). Error norm: MATLAB's max norm (scipy's
// solve_ivp uses an RMS norm instead, so its step sequence differs): a step is accepted when
//   max_i |err_i| / max(AbsTol, RelTol·max(|y_i|, |y_new_i|)) ≤ 1,
// with err = h Σ_j E_j k_j the difference of the 5th- and 4th-order solutions, which needs the
// FSAL stage k₇ = F(t + h, y_new); the 5th-order y_new is kept (local extrapolation). ode45 writes
// the same test as h·‖(Σ_j E_j k_j) ./ max(max(|y|, |y_new|), AbsTol/RelTol)‖∞ ≤ RelTol (its
// "threshold" AbsTol/RelTol); the .cpp uses that form and states the step-size controller.
//
// advance(dt) integrates to t + dt: the internal step sequence is NOT cut at output times; the
// output is obtained from the method's continuous extension (ode45's ntrp45), as ode45 does, so the
// trajectory does not depend on the output interval. The last internal step is kept for the next
// call. A failed advance (step size underflow, too many steps) throws IntegrationError and leaves
// both the output state and the internal node unchanged.
#include "physics/propagator.hpp"
#include "physics/rigid_body_ode.hpp"

namespace qvsim::physics {

struct DormandPrinceOptions final {
  double relative_tolerance = 1e-3;
  double absolute_tolerance = 1e-6;
  double initial_step_s = 0.0;   ///< 0 = pick automatically as ode45 does
  double max_step_s = 0.0;       ///< 0 = no limit (ode45's default, a tenth of the span, has no analogue here)
  long max_steps = 50'000'000;   ///< safety cap on internal steps per advance
};

class DormandPrinceIntegrator final : public Propagator {
 public:
  explicit DormandPrinceIntegrator(const SpacecraftModel& model, DormandPrinceOptions options = {});

  std::string_view name() const override { return "rk45"; }
  void reset(const AttitudeState& state) override;
  /// Integrates to t + dt. StepReport.substeps = accepted internal steps taken in this call,
  /// rhs_evaluations = evaluations in this call.
  StepReport advance(double dt_s) override;
  const AttitudeState& state() const override { return state_; }
  const SpacecraftModel& model() const override { return ode_.model(); }
  /// q is not renormalised; as for RK4, beyond 10 % the attitude is no longer a result (at
  /// ode45's default tolerances the free body gets there after a few thousand seconds:
  /// vi_spec §10.3, norm(q) ended at 0.0095).
  double quaternion_norm_tolerance() const override { return 0.1; }
  bool adaptive() const override { return true; }

  /// Totals since the last reset().
  long accepted_steps() const { return internal_.accepted_steps; }
  long rejected_steps() const { return internal_.rejected_steps; }
  long rhs_evaluations() const { return internal_.rhs_evaluations; }

 private:
  // Internal integrator state, kept across advance() calls and committed only when an advance
  // succeeds. The last accepted step [t_step_s, t_node_s] is kept whole for the dense output.
  struct Internal final {
    bool started = false;    // the first advance evaluates F(t₀, x₀) and picks the first step
    double t_node_s = 0.0;   // the last accepted node
    OdeVector x_node = OdeVector::Zero();
    OdeVector k1_node = OdeVector::Zero();  // FSAL derivative at the node
    double h_next_s = 0.0;   // |h| to try next
    double t_step_s = 0.0;   // start of the last accepted step
    double h_step_s = 0.0;   // its size (0 before the first step)
    OdeVector x_step = OdeVector::Zero();
    Eigen::Matrix<double, 10, 7> k_step = Eigen::Matrix<double, 10, 7>::Zero();  // its 7 stages
    long accepted_steps = 0;
    long rejected_steps = 0;
    long rhs_evaluations = 0;
  };

  RigidBodyOde ode_;
  DormandPrinceOptions options_;
  AttitudeState state_;  // the output state (interpolated)
  Internal internal_;
};

}  // namespace qvsim::physics
