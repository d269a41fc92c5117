#pragma once
// A reference plant for the controller tests, independent of the dynamics service: a rigid body
// with reaction wheels integrated by RK4 (physics::Rk4Integrator, the ODE form with ρ̇), the
// wheel torques held over each call as the ramp ρ(t) = G (h + τ (t − t0)). No wheel limits: the
// controller's allocation must keep within them on its own.
#include <Eigen/Core>

#include "physics/rk4_integrator.hpp"

namespace qvsim::services::testing {

class WheelPlant final {
 public:
  WheelPlant(const Eigen::Matrix3d& inertia_B, const Eigen::Matrix3Xd& axes_B, const physics::AttitudeState& x0,
             const Eigen::VectorXd& h0)
      : inertia_B_(inertia_B), axes_B_(axes_B), x_(x0), h_(h0) {}

  /// Holds wheel torques τ_w for `duration` in steps of `step`.
  void hold(const Eigen::VectorXd& tau_w, double duration, double step) {
    physics::SpacecraftModel model;
    model.inertia_B = inertia_B_;
    model.rotor_momentum_B = physics::Signal3::ramp(axes_B_ * h_, axes_B_ * tau_w, x_.t_s);
    physics::Rk4Integrator rk4(model);
    rk4.reset(x_);
    const int n = static_cast<int>(std::lround(duration / step));
    for (int i = 0; i < n; ++i) {
      rk4.advance(step);
    }
    x_ = rk4.state();
    x_.q_BN.normalize();
    h_ += tau_w * duration;
  }

  const physics::AttitudeState& state() const { return x_; }
  const Eigen::VectorXd& wheel_momenta() const { return h_; }
  Eigen::Vector3d rho_B() const { return axes_B_ * h_; }
  Eigen::Vector3d H_N() const { return x_.q_BN.toRotationMatrix() * (inertia_B_ * x_.omega_BN_B + rho_B()); }
  double energy() const { return 0.5 * x_.omega_BN_B.dot(inertia_B_ * x_.omega_BN_B); }

 private:
  Eigen::Matrix3d inertia_B_;
  Eigen::Matrix3Xd axes_B_;
  physics::AttitudeState x_;
  Eigen::VectorXd h_;
};

}  // namespace qvsim::services::testing
