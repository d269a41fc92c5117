#pragma once
// A tight-tolerance reference for the forced, rotor-carrying and damped systems, written from the
// equations of spacecraft_model.hpp and independent of the library's integrators and of its
// RigidBodyOde. Test-only.
//
//   x = (q [x y z w], ω, ω_D),  q not renormalised
//   q̇   = ½ q ⊗ [ω; 0] = ½ [w ω + v × ω ; −v·ω]
//   ω̇   = I_G⁻¹ (τ(t) − ρ̇(t) − ω × (I_G ω + ρ(t)) + C (ω_D − ω))
//   ω̇_D = −ω × ω_D − (C / I_D)(ω_D − ω)                           (ω_D ≡ 0 without a damper)
//
// Method: classical RK4 with a small fixed step and Kahan-compensated accumulation of the state,
// so the round-off of ~1e5–1e6 steps does not build up. Its error is O(h⁴); at the default
// h = 1e-3 s it is ~1e-13 in ω over 50–100 s for |ω| ~ 1 rad/s (reference_solutions_test measures
// it against the analytic top and by step halving). It is explicit: the stiff damper (C = 100, λ ≈ 6C) needs
// h·λ < 2.8; the default step satisfies this with a wide margin.
#include <Eigen/Core>

#include "physics/quaternion.hpp"
#include "physics/spacecraft_model.hpp"

namespace qvsim::physics::testing {

using ReferenceVector = Eigen::Matrix<double, 10, 1>;

class ReferenceIntegrator final {
 public:
  explicit ReferenceIntegrator(const SpacecraftModel& model, double max_step_s = 1e-3);

  /// Sets t, q (as given, not normalised), ω and ω_D.
  void reset(const AttitudeState& state);
  /// Integrates to t (≥ the current time) with equal steps of at most max_step_s.
  void advance_to(double t_s);

  Quat q_BN() const;  ///< normalised
  Vector3d omega_B() const { return x_.segment<3>(4); }
  Vector3d omega_D_B() const { return x_.segment<3>(7); }

  /// The right-hand side above.
  ReferenceVector rate(double t_s, const ReferenceVector& x) const;

 private:
  SpacecraftModel model_;
  Matrix3d inertia_inv_;
  double max_step_s_;
  double t_s_ = 0.0;
  ReferenceVector x_ = ReferenceVector::Zero();
  ReferenceVector carry_ = ReferenceVector::Zero();  // Kahan compensation of x_
};

}  // namespace qvsim::physics::testing
