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

 private:
  RigidBodyOde ode_;
  AttitudeState state_;
};

}  // namespace qvsim::physics
