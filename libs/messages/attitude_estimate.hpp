#pragma once
// qvsim/estimate: the estimator's output (idl/qvsim.idl, AttitudeEstimate; mekf_spec §7–§8).
#include <cstdint>

#include <Eigen/Core>

#include "messages/header.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::messages {

struct AttitudeEstimate final {
  Header header;                                          ///< header.sim_time_s = filter time t_f
  physics::Quat q_BN = physics::Quat::Identity();         ///< estimated attitude, unit norm
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();   ///< estimated body rate (rad/s)
  Eigen::Vector3d gyro_bias_B = Eigen::Vector3d::Zero();  ///< estimated gyro bias (rad/s)
  /// Error-state covariance, n × n with n = 6 or 9: [δθ_B (rad), δω or δβ (rad/s), ...].
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Identity(6, 6);
  bool is_prediction = false;  ///< predict-only output between updates (mekf_spec §8 item 4)
  double last_nis = 0.0;       ///< normalised innovation squared of the last update
  std::uint32_t nis_dof = 0;   ///< its degrees of freedom; 0 before the first update
  std::uint64_t updates = 0;
  std::uint64_t measurements_used = 0;
  std::uint64_t measurements_late = 0;     ///< late but replayed
  std::uint64_t measurements_dropped = 0;  ///< too late, duplicate or rejected
};

/// Header; unit q_BN; |ω̂|, |β̂| ≤ max_rate; covariance 6×6 or 9×9 (bad_size), finite
/// (non_finite), positive variances, symmetric to 1e-9 in correlation units
/// (|p_ij − p_ji| ≤ 1e-9 √(p_ii p_jj)), every |correlation| ≤ 1, and positive semi-definite: no
/// eigenvalue of the correlation matrix below −1e-9 (bad_covariance);
/// last_nis finite and ≥ 0; last_nis = 0 while nis_dof = 0, and measurements_used ≥ updates
/// (inconsistent otherwise: every update uses at least one measurement).
Verdict validate(const AttitudeEstimate& e, const ValidationLimits& limits = {});

}  // namespace qvsim::messages
