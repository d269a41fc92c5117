#pragma once
// Reaction wheels as the dynamics service integrates them and the controller predicts them (one
// model, so that in lockstep the controller's wheel momenta equal the truth bit for bit).
//
// The model is in momenta: wheel w, spin axis ĝ_w (body axes, unit; Basilisk's gsHat_B), stores
// h_w, its angular momentum about ĝ_w relative to the body (for spin inertia J_s and speed Ω_w
// relative to the body, h_w = J_s Ω_w; neither is needed here). The command sets ḣ_w = τ_w and the
// body feels −τ_w ĝ_w (the motor torque that does so is τ_w + J_s ĝ_w·ω̇). A commanded torque is
// first clipped to ±max_torque, then cut so that over the step the momentum stays within
// ±max_momentum (a wheel at its limit can only slow down):
//   τ_w ∈ [(−H_w − h_w)/dt, (H_w − h_w)/dt].
// Over a step with held τ the wheels' momentum relative to the body is the ramp
//   h_wheels_B(t) = Σ_w ĝ_w (h_w + τ_w (t − t_k)) = G h + G τ (t − t_k),  G = [ĝ_1 … ĝ_n],
// which is SpacecraftModel's ρ(t) (VariationalIntegrator::set_inputs, Signal3::ramp), so the body
// feels exactly −G τ.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace qvsim::physics {

/// One reaction wheel: spin axis and limits.
struct ReactionWheel final {
  Eigen::Vector3d spin_axis_B = Eigen::Vector3d::UnitX();  ///< ĝ, body axes, unit
  double max_torque_N_m = 0.0;                             ///< > 0: commands beyond it saturate
  double max_momentum_N_m_s = 0.0;                         ///< > 0: the wheel cannot store more
};

class ReactionWheels final {
 public:
  /// Throws std::invalid_argument if the momenta are not one per wheel.
  ReactionWheels(std::vector<ReactionWheel> wheels, const Eigen::VectorXd& momenta_N_m_s);

  struct Step final {
    Eigen::VectorXd torques_N_m;         ///< τ_w: what the wheels apply over the step, one per wheel
    std::uint32_t torque_limited = 0;    ///< wheels clipped at max_torque
    std::uint32_t momentum_limited = 0;  ///< wheels cut by max_momentum
  };
  /// The torques the wheels can apply over the next dt for `commanded` (one per wheel, finite).
  Step feasible(const Eigen::VectorXd& commanded_N_m, double dt_s) const;
  /// h ← h + τ dt, for τ from feasible() (kept within the limits against rounding).
  void advance(const Eigen::VectorXd& torques_N_m, double dt_s);

  std::size_t size() const { return wheels_.size(); }
  const std::vector<ReactionWheel>& wheels() const { return wheels_; }
  /// G: the spin axes as columns (3 × n).
  const Eigen::Matrix3Xd& spin_axes_B() const { return spin_axes_B_; }
  /// h_w per wheel (N m s).
  const Eigen::VectorXd& momenta() const { return h_; }
  /// G h: the wheels' momentum relative to the body, body axes (N m s); SpacecraftModel's ρ.
  /// (No wheels: zero. Eigen's 3×0 product reads rows of a null block, which UBSan refuses.)
  Eigen::Vector3d h_wheels_B() const {
    return h_.size() == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(spin_axes_B_ * h_);
  }
  /// G τ: its rate under wheel torques τ (N m); the body feels the opposite.
  Eigen::Vector3d h_dot_wheels_B(const Eigen::VectorXd& torques_N_m) const {
    return torques_N_m.size() == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(spin_axes_B_ * torques_N_m);
  }

 private:
  std::vector<ReactionWheel> wheels_;
  Eigen::Matrix3Xd spin_axes_B_;
  Eigen::VectorXd h_;
};

}  // namespace qvsim::physics
