#pragma once
// A three-axis exogenous input signal (rotor momentum, external torque) as a value type, so that
// integrators can sample it at any substep time without allocation:
//
//   s(t) = offset + slope·(t − t_ref) + amplitude ∘ sin(angular_frequency ∘ t + phase)   (per axis)
//
// Constant, ramp (a wheel under a held torque command over one tick) and sinusoidal inputs are
// all special cases. rate(t) is the exact time derivative, used by the ODE baselines (ρ̇).
#include <Eigen/Core>

namespace qvsim::physics {

struct Signal3 final {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::Vector3d slope = Eigen::Vector3d::Zero();          ///< units per second
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_frequency = Eigen::Vector3d::Zero();  ///< rad/s
  Eigen::Vector3d phase = Eigen::Vector3d::Zero();              ///< rad
  double t_ref_s = 0.0;                                         ///< origin of the slope term

  static Signal3 constant(const Eigen::Vector3d& value);
  /// value + rate·(t − t_ref): what a held command produces over one tick.
  static Signal3 ramp(const Eigen::Vector3d& value_at_ref, const Eigen::Vector3d& rate, double t_ref_s);

  Eigen::Vector3d value(double t_s) const;
  Eigen::Vector3d rate(double t_s) const;
  bool is_zero() const;
  bool is_finite() const;
};

}  // namespace qvsim::physics
