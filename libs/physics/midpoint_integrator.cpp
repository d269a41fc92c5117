#include "physics/midpoint_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include <Eigen/LU>

namespace qvsim::physics {
namespace {

// A Newton update this small (relative to max(1, ‖x‖∞)) is pure round-off: the residual cannot be
// reduced further, which happens with stiff damping where h·C/I_D amplifies the rounding of F
// (vi_spec §7 item 7, §10.4).
constexpr double kNegligibleUpdate = 4.0 * std::numeric_limits<double>::epsilon();

struct Attempt final {
  int newton_iterations = 0;
  int rhs_evaluations = 0;
  std::string failure;  // empty on success
};

// One midpoint step x₁ = x₀ + h F(t + h/2, (x₀ + x₁)/2) by full Newton on
// r(x₁) = x₁ − x₀ − h F(t + h/2, x̄), ∂r/∂x₁ = 1 − (h/2) ∂F/∂x(x̄). The guess x₁ = x₀ is used
// rather than an explicit predictor, which would be far off for stiff damping.
Attempt solve_step(const RigidBodyOde& ode, const NewtonOptions& newton, double t_s, double h_s,
                   const OdeVector& x0, OdeVector& x1) {
  Attempt a;
  const double t_mid = t_s + 0.5 * h_s;
  x1 = x0;
  double residual = std::numeric_limits<double>::infinity();
  for (int it = 0;; ++it) {
    const OdeVector x_mid = 0.5 * (x0 + x1);
    const OdeVector r = x1 - x0 - h_s * ode.rate(t_mid, x_mid);
    ++a.rhs_evaluations;
    if (!r.allFinite()) {
      a.failure = "non-finite residual";
      return a;
    }
    residual = r.lpNorm<Eigen::Infinity>();
    if (residual <= newton.tolerance * std::max(1.0, x1.lpNorm<Eigen::Infinity>())) {
      return a;
    }
    if (it == newton.max_iterations) {
      break;
    }
    const OdeJacobian j = OdeJacobian::Identity() - (0.5 * h_s) * ode.jacobian(t_mid, x_mid);
    const OdeVector dx = j.partialPivLu().solve(-r);
    ++a.newton_iterations;
    if (!dx.allFinite()) {
      a.failure = "singular Newton matrix";
      return a;
    }
    x1 += dx;
    if (dx.lpNorm<Eigen::Infinity>() <= kNegligibleUpdate * std::max(1.0, x1.lpNorm<Eigen::Infinity>())) {
      return a;
    }
  }
  std::ostringstream msg;
  msg << "Newton did not converge in " << newton.max_iterations << " iterations (residual " << residual << ")";
  a.failure = msg.str();
  return a;
}

// Takes the step whole or, if Newton fails, as two halves, recursively down to the depth limit.
// On failure returns false with `failure` set; x is then partially advanced and must be discarded.
bool step_recursive(const RigidBodyOde& ode, const NewtonOptions& newton, double t_s, double h_s, int depth,
                    OdeVector& x, StepReport& report, std::string& failure) {
  OdeVector x1;
  const Attempt a = solve_step(ode, newton, t_s, h_s, x, x1);
  report.newton_iterations += a.newton_iterations;
  report.rhs_evaluations += a.rhs_evaluations;
  if (a.failure.empty()) {
    x = x1;
    ++report.substeps;
    return true;
  }
  if (depth >= newton.max_subdivision_depth) {
    std::ostringstream msg;
    msg << a.failure << " on the substep [" << t_s << ", " << t_s + h_s << "] s of size " << h_s << " s";
    failure = msg.str();
    return false;
  }
  const double h_half = 0.5 * h_s;
  return step_recursive(ode, newton, t_s, h_half, depth + 1, x, report, failure) &&
         step_recursive(ode, newton, t_s + h_half, h_half, depth + 1, x, report, failure);
}

}  // namespace

MidpointIntegrator::MidpointIntegrator(const SpacecraftModel& model, NewtonOptions newton)
    : ode_(model), newton_(newton) {}

void MidpointIntegrator::reset(const AttitudeState& state) { state_ = state; }

StepReport MidpointIntegrator::advance(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw IntegrationError("midpoint: step must be finite and > 0, got " + std::to_string(dt_s));
  }
  OdeVector x = to_ode_vector(state_);
  StepReport report;
  report.substeps = 0;
  std::string failure;
  if (!step_recursive(ode_, newton_, state_.t_s, dt_s, 0, x, report, failure)) {
    throw IntegrationError("midpoint: step from t = " + std::to_string(state_.t_s) + " s failed after subdividing " +
                           std::to_string(newton_.max_subdivision_depth) + " times: " + failure);
  }
  state_ = from_ode_vector(x, state_.t_s + dt_s);
  return report;
}

}  // namespace qvsim::physics
