#pragma once
// The pluggable prediction of the dynamics-driven MEKF (mekf_spec §6, §10 item 1): one call maps the
// mean (q̂, ω̂) over an interval Δt and returns the error-state transition matrix Φ of
// x = [δθ; δω] (q_true = q̂ ⊗ exp(δθ), body axes) over the same interval. Process noise is the
// filter's business, not the propagator's (it is added once per interval).
//
// Implementations: EulerPropagator (EKF-Eu), Rk4Propagator (EKF-E1, EKF-Es, EKF-D1, EKF-Ds) and
// ViPropagator (VI-1, VI-s). An instance keeps scratch state, so it must not be shared between
// threads; every call is independent of the previous ones (same inputs, same bits).
//
// Known inputs (issue 15): propagate_known() also takes what the controller commanded over the
// interval, in body axes, so that a slew is not left to the process noise to explain:
//   τ_ext_B(t) = τ                     (external torque, held over the interval)
//   ρ(t) = h_wheels_B + ḣ_wheels_B (t − t_k)   (wheel momentum: its value at the start of the
//                                       interval and the wheels' motor torque, held)
// The body obeys ω̇ = J⁻¹(τ − ω × (Jω + ρ) − ρ̇) (physics/rigid_body_ode.hpp). Only propagators that
// model these inputs accept nonzero ones (ViPropagator); the others are torque-free.
#include <string_view>

#include <Eigen/Core>

#include "estimation/mekf_update.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::estimation {

struct Prediction final {
  physics::Quat q_BN;
  Eigen::Vector3d omega_BN_B;
  Matrix6d Phi;
  int substeps = 1;  ///< integrator steps actually taken
};

struct KnownInputs final {
  Eigen::Vector3d tau_ext_B = Eigen::Vector3d::Zero();        ///< N m
  Eigen::Vector3d h_wheels_B = Eigen::Vector3d::Zero();       ///< N m s, at the start of the interval
  Eigen::Vector3d h_wheels_rate_B = Eigen::Vector3d::Zero();  ///< N m (motor torque on the wheels)

  bool is_zero() const;
  bool is_finite() const;
};

class ErrorStatePropagator {
 public:
  virtual ~ErrorStatePropagator() = default;
  ErrorStatePropagator() = default;
  ErrorStatePropagator(const ErrorStatePropagator&) = delete;
  ErrorStatePropagator& operator=(const ErrorStatePropagator&) = delete;

  virtual std::string_view name() const = 0;
  /// Mean and Φ over dt > 0 from (q̂, ω̂). Throws physics::IntegrationError if the integrator
  /// cannot take the step (the caller reports it as a propagation failure).
  virtual Prediction propagate(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B, double dt_s) = 0;
  /// The same with known inputs u over the interval. Zero inputs are propagate() itself (same
  /// bits). Throws std::invalid_argument for non-finite inputs, or nonzero ones to a propagator
  /// that does not model them (this default).
  virtual Prediction propagate_known(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B, double dt_s,
                                     const KnownInputs& u);
};

/// Number of equal substeps of at most h_max covering dt: max(1, ceil(dt/h_max)), with a 1e-9
/// relative slack so that e.g. 0.5/0.1 counts 5, not 6. h_max = ∞ means one step.
int substep_count(double dt_s, double h_max_s);

}  // namespace qvsim::estimation
