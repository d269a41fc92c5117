#pragma once
// Baseline: implicit midpoint rule x₁ = x₀ + h F(t + h/2, (x₀ + x₁)/2), solved by full Newton with
// the analytic Jacobian of RigidBodyOde, to ‖r‖∞ ≤ tol·max(1,‖x‖∞) or a negligible update
// (vi_spec §9; the negligible-update test matters for stiff damping, §7 item 7).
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

 private:
  RigidBodyOde ode_;
  NewtonOptions newton_;
  AttitudeState state_;
};

}  // namespace qvsim::physics
