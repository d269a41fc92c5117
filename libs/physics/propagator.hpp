#pragma once
// The one interface every attitude integrator implements (the VI and its baselines), so the CLI,
// the services, the tests and the benchmarks can swap them.
#include <stdexcept>
#include <string>
#include <string_view>

#include "physics/spacecraft_model.hpp"

namespace qvsim::physics {

/// A step that cannot be taken (Newton failed even after subdivision, the step is past the
/// integrator's feasibility limit, or the result would not be finite). The propagator's state is
/// left exactly as it was before the call: a failed step never produces a NaN state.
class IntegrationError final : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Newton settings shared by the implicit methods.
struct NewtonOptions final {
  /// Relative residual: VI ‖r‖∞ ≤ tolerance · S with S the momentum scale of its residual (no
  /// absolute floor, so that the result does not depend on the unit of mass:
  /// variational_integrator.hpp); midpoint ‖r‖∞ ≤ tolerance · max(1, ‖x‖∞), x = [q; ω; ω_D], in
  /// which no mass appears.
  double tolerance = 1e-14;
  int max_iterations = 20;
  int max_subdivision_depth = 8;  ///< a failed step is split in 2 recursively, at most this deep
};

/// What one advance() did.
struct StepReport final {
  int newton_iterations = 0;  ///< summed over substeps; 0 for explicit methods
  int substeps = 1;           ///< > 1 when a step was subdivided (or, for RK45, internal steps taken)
  int rhs_evaluations = 0;    ///< ODE right-hand-side evaluations (baselines)
};

class Propagator {
 public:
  virtual ~Propagator() = default;
  Propagator() = default;
  Propagator(const Propagator&) = default;
  Propagator& operator=(const Propagator&) = default;

  virtual std::string_view name() const = 0;
  /// Sets the state; the next advance starts from it.
  virtual void reset(const AttitudeState& state) = 0;
  /// Advances by dt > 0 (one fixed step, or for adaptive methods up to t + dt).
  /// Throws IntegrationError with the reason; the state is then unchanged.
  virtual StepReport advance(double dt_s) = 0;
  virtual const AttitudeState& state() const = 0;
  virtual const SpacecraftModel& model() const = 0;

  /// How far |q| may leave 1 before a result is nonsense (physics/result_guard.hpp): a bound on
  /// round-off for the methods that keep |q| (VI, midpoint), on truncation error for those that
  /// integrate q as four free components (RK4, RK45).
  virtual double quaternion_norm_tolerance() const = 0;
  /// True when advance(dt) covers an output interval with internal steps of the method's own
  /// choice (RK45); false when it is one step of size dt (split only if that step fails).
  virtual bool adaptive() const { return false; }

  /// Diagnostics; the VI overrides the momentum with its exact internal momenta.
  virtual double energy() const { return kinetic_energy(model(), state()); }
  virtual Vector3d angular_momentum_N() const { return physics::angular_momentum_N(model(), state()); }
};

}  // namespace qvsim::physics
