#include "physics/rk4_integrator.hpp"

#include <string>

namespace qvsim::physics {

Rk4Integrator::Rk4Integrator(const SpacecraftModel& model) : ode_(model) {}

void Rk4Integrator::reset(const AttitudeState& state) { state_ = state; }

StepReport Rk4Integrator::advance(double dt_s) {
  if (!(dt_s > 0.0)) {
    throw IntegrationError("rk4: step must be > 0, got " + std::to_string(dt_s));
  }
  const double t = state_.t_s;
  const double h = dt_s;
  const OdeVector x = to_ode_vector(state_);
  const OdeVector k1 = ode_.rate(t, x);
  const OdeVector k2 = ode_.rate(t + 0.5 * h, x + (0.5 * h) * k1);
  const OdeVector k3 = ode_.rate(t + 0.5 * h, x + (0.5 * h) * k2);
  const OdeVector k4 = ode_.rate(t + h, x + h * k3);
  const OdeVector x_new = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  if (!x_new.allFinite()) {
    throw IntegrationError("rk4: state became non-finite at t = " + std::to_string(t + h) +
                           " s (step " + std::to_string(h) + " s beyond the stability limit?)");
  }
  state_ = from_ode_vector(x_new, t + h);
  StepReport report;
  report.rhs_evaluations = 4;
  return report;
}

}  // namespace qvsim::physics
