#pragma once
// Baseline: classical explicit fourth-order Runge–Kutta at a fixed step on the RigidBodyOde.
#include "physics/propagator.hpp"
#include "physics/rigid_body_ode.hpp"

namespace qvsim::physics {

class Rk4Integrator final : public Propagator {
 public:
  explicit Rk4Integrator(const SpacecraftModel& model);

  std::string_view name() const override { return "rk4"; }
  void reset(const AttitudeState& state) override;
  /// One RK4 step of size dt. Throws IntegrationError if the result is not finite.
  StepReport advance(double dt_s) override;
  const AttitudeState& state() const override { return state_; }
  const SpacecraftModel& model() const override { return ode_.model(); }
  /// q is not renormalised, so |q| drifts with the truncation error (2.0e-3 after 1e5 and 1.9e-2
  /// after 1e6 steps of h = 0.2, vi_spec §10.3: runs the spec compares against). Beyond 10 % the
  /// attitude is no longer a result.
  double quaternion_norm_tolerance() const override { return 0.1; }

 private:
  RigidBodyOde ode_;
  AttitudeState state_;
};

}  // namespace qvsim::physics
