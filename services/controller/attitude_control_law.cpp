#include "controller/attitude_control_law.hpp"

#include <Eigen/LU>
#include <stdexcept>

namespace qvsim::services {

Eigen::Vector3d mrp_error(const physics::Quat& q_BN, const physics::Quat& q_RN) {
  physics::Quat q_BR = physics::hamilton(physics::conjugate(q_RN), q_BN);
  if (q_BR.w() < 0.0) {
    q_BR.coeffs() = -q_BR.coeffs();  // the shadow set: the shorter way round
  }
  return q_BR.vec() / (1.0 + q_BR.w());
}

AttitudeControlLaw::AttitudeControlLaw(const core::ControllerConfig& config, const Eigen::Matrix3d& inertia_B,
                                       const std::vector<physics::ReactionWheel>& wheels)
    : config_(config),
      inertia_B_(inertia_B),
      axes_B_(3, static_cast<Eigen::Index>(wheels.size())),
      max_torque_N_m_(static_cast<Eigen::Index>(wheels.size())) {
  for (std::size_t i = 0; i < wheels.size(); ++i) {
    axes_B_.col(static_cast<Eigen::Index>(i)) = wheels[i].spin_axis_B;
    max_torque_N_m_[static_cast<Eigen::Index>(i)] = wheels[i].max_torque_N_m;
  }
  const Eigen::Matrix3d gram = axes_B_ * axes_B_.transpose();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(gram);
  if (lu.rank() < 3) {
    throw std::invalid_argument("AttitudeControlLaw: the wheel axes do not span three dimensions");
  }
  pseudo_inverse_ = axes_B_.transpose() * lu.inverse();
}

Eigen::Vector3d AttitudeControlLaw::detumble_torque(const Eigen::Vector3d& omega_BN_B) const {
  return -config_.detumble_gain_N_m_s * omega_BN_B;
}

Eigen::Vector3d AttitudeControlLaw::pointing_torque(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B,
                                                    const Eigen::Vector3d& rho_B) const {
  const Eigen::Vector3d sigma = mrp_error(q_BN, config_.target_q_RN);
  Eigen::Vector3d omega_ref = -(config_.pointing_k_N_m / config_.pointing_p_N_m_s) * sigma;
  if (omega_ref.norm() > config_.max_slew_rate_rad_s) {
    omega_ref *= config_.max_slew_rate_rad_s / omega_ref.norm();
  }
  return -config_.pointing_p_N_m_s * (omega_BN_B - omega_ref) + omega_BN_B.cross(inertia_B_ * omega_BN_B + rho_B);
}

AttitudeControlLaw::Allocation AttitudeControlLaw::allocate(const Eigen::Vector3d& torque_request_B) const {
  Allocation out;
  out.wheel_torques_N_m = -(pseudo_inverse_ * torque_request_B);
  const double worst = (out.wheel_torques_N_m.cwiseAbs().array() / max_torque_N_m_.array()).maxCoeff();
  if (worst > 1.0) {
    out.scale = 1.0 / worst;
    out.wheel_torques_N_m *= out.scale;
  }
  out.torque_B = -(axes_B_ * out.wheel_torques_N_m);
  return out;
}

}  // namespace qvsim::services
