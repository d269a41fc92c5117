#pragma once
// Reaction wheels as the dynamics service integrates them and the controller predicts them (one
// model, so that in lockstep the controller's wheel momenta equal the truth bit for bit).
//
// Per wheel w with spin axis a_w (body, unit): ḣ_w = τ_w, the motor torque on the wheel; the body
// feels −τ_w a_w. A commanded torque is first clipped to ±max_torque, then cut so that over the
// step the momentum stays within ±max_momentum (a wheel at its speed limit can only slow down):
//   τ_w ∈ [(−H_w − h_w)/dt, (H_w − h_w)/dt].
// Over a step with held τ the wheels' total momentum relative to the body is the ramp
//   ρ(t) = Σ_w a_w (h_w + τ_w (t − t_k)) = G h + G τ (t − t_k),  G = [a_1 … a_n],
// which is what VariationalIntegrator::set_inputs takes (Signal3::ramp), so the body feels
// exactly −G τ.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/sim_scenario.hpp"

namespace qvsim::services {

class WheelBank final {
 public:
  /// Throws std::invalid_argument if the momenta are not one per wheel.
  WheelBank(std::vector<core::WheelConfig> wheels, const Eigen::VectorXd& momenta_N_m_s);

  struct Step final {
    Eigen::VectorXd torques_N_m;         ///< what the wheels apply over the step
    std::uint32_t torque_limited = 0;    ///< wheels clipped at max_torque
    std::uint32_t momentum_limited = 0;  ///< wheels cut by max_momentum
  };
  /// The torques the wheels can apply over the next dt for `commanded` (one per wheel, finite).
  Step feasible(const Eigen::VectorXd& commanded_N_m, double dt_s) const;
  /// h ← h + τ dt, for τ from feasible() (kept within the limits against rounding).
  void advance(const Eigen::VectorXd& torques_N_m, double dt_s);

  std::size_t size() const { return wheels_.size(); }
  const std::vector<core::WheelConfig>& wheels() const { return wheels_; }
  /// G: the spin axes as columns (3 × n).
  const Eigen::Matrix3Xd& axes_B() const { return axes_B_; }
  /// h_w per wheel (N m s).
  const Eigen::VectorXd& momenta() const { return h_; }
  /// ρ = G h (N m s, body axes).
  Eigen::Vector3d momentum_B() const { return axes_B_ * h_; }

 private:
  std::vector<core::WheelConfig> wheels_;
  Eigen::Matrix3Xd axes_B_;
  Eigen::VectorXd h_;
};

}  // namespace qvsim::services
