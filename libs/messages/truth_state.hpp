#pragma once
// qvsim/state: the dynamics service's true state after a tick (idl/qvsim.idl, TruthState).
#include <cstdint>

#include <Eigen/Core>

#include "messages/header.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::messages {

struct TruthState final {
  Header header;
  physics::Quat q_BN = physics::Quat::Identity();        ///< body → inertial, unit norm
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();  ///< body rate (rad/s)
  Eigen::Vector3d h_wheels_B = Eigen::Vector3d::Zero();  ///< rotor momentum rel. body (N m s)
  bool has_damper = false;
  Eigen::Vector3d omega_DN_B = Eigen::Vector3d::Zero();  ///< damper absolute rate (rad/s)
  double energy_J = 0.0;                                 ///< kinetic energy (J), ≥ 0
  Eigen::Vector3d H_N = Eigen::Vector3d::Zero();         ///< total momentum, inertial (N m s)
  std::uint32_t newton_iterations = 0;                   ///< of the step that produced it
};

/// Header; unit q_BN; |ω|, |ω_D| ≤ max_rate; |h_wheels|, |H_N| ≤ max_momentum;
/// 0 ≤ energy ≤ max_energy; without a damper ω_D must be zero (inconsistent otherwise).
Verdict validate(const TruthState& s, const ValidationLimits& limits = {});

}  // namespace qvsim::messages
