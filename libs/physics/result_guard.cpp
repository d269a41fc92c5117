#include "physics/result_guard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace qvsim::physics {

namespace {

constexpr double kMaxStepRotationRad = 0.5 * std::numbers::pi;

std::string format_g(const char* format, double a, double b = 0.0) {
  char text[320];  // the longest format below is ~150 characters
  std::snprintf(text, sizeof text, format, a, b);
  return text;
}

}  // namespace

std::optional<std::string> unusable_state(const Propagator& propagator) {
  const AttitudeState& s = propagator.state();
  // The method's name is made into text only for a refusal: this runs on every dynamics tick.
  const auto name = [&] { return std::string(propagator.name()); };
  if (!std::isfinite(s.t_s) || !s.q_BN.coeffs().allFinite()) {
    return name() + ": the time or the attitude is not finite";
  }
  if (!s.omega_BN_B.allFinite() || !s.omega_DN_B.allFinite()) {
    return name() + ": a body or damper rate is not finite";
  }
  const double norm = s.q_BN.norm();
  if (!(std::abs(norm - 1.0) <= propagator.quaternion_norm_tolerance())) {
    return name() + format_g(": |q| = %.17g has left 1 by more than the method's tolerance %.3g", norm,
                           propagator.quaternion_norm_tolerance());
  }
  const double energy = propagator.energy();
  if (!std::isfinite(energy)) {
    return name() + format_g(": the kinetic energy is not finite (%g) at |omega| = %.3g rad/s", energy,
                           s.omega_BN_B.stableNorm());
  }
  if (!propagator.angular_momentum_N().allFinite()) {
    return name() + ": the angular momentum is not finite";
  }
  return std::nullopt;
}

std::optional<std::string> unusable_step(const AttitudeState& before, const Propagator& propagator,
                                         const StepReport& report) {
  if (std::optional<std::string> reason = unusable_state(propagator)) {
    return reason;
  }
  if (propagator.adaptive() || report.substeps > 1) {
    return std::nullopt;
  }
  // Checked on every step of a run, so without atan2: a turn of more than 90° is
  // |q_a·q_b| < cos 45° |q_a||q_b| (the angle is computed only for the message).
  const AttitudeState& after = propagator.state();
  const double h_omega = (after.t_s - before.t_s) * std::max(before.omega_BN_B.norm(), after.omega_BN_B.norm());
  const bool turned_too_far = std::abs(before.q_BN.dot(after.q_BN)) <
                              std::cos(0.5 * kMaxStepRotationRad) * before.q_BN.norm() * after.q_BN.norm();
  if (h_omega > kMaxStepRotationRad || turned_too_far) {
    const double turn = angle_between(before.q_BN.normalized(), after.q_BN.normalized());
    return std::string(propagator.name()) +
           format_g(": a step of h*|omega| = %.3g rad that turned the attitude by %.1f deg; more than 90 deg per step "
                    "is past the method's accuracy: use a smaller step",
                    h_omega, turn * 180.0 / std::numbers::pi);
  }
  return std::nullopt;
}

}  // namespace qvsim::physics
