#pragma once
// qvsim/command: the controller's actuator command (idl/qvsim.idl, ActuatorCommand).
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "messages/header.hpp"

namespace qvsim::messages {

/// Most wheels a command can address (IDL sequence<double, 12>).
inline constexpr std::size_t kMaxWheels = 12;

struct ActuatorCommand final {
  Header header;                                       ///< header.tick = tick it was computed on
  std::uint64_t apply_tick = 0;                        ///< first tick it applies to, ≥ header.tick
  Eigen::Vector3d torque_B = Eigen::Vector3d::Zero();  ///< external body torque (N m)
  Eigen::VectorXd wheel_torques;                       ///< motor torque per wheel (N m), ≤ 12
};

/// Header; |torque_B| ≤ max_torque; at most kMaxWheels wheels (bad_size), each finite with
/// |τ_i| ≤ max_torque; apply_tick ≥ header.tick (inconsistent otherwise: a command cannot act
/// before it was computed).
Verdict validate(const ActuatorCommand& c, const ValidationLimits& limits = {});

}  // namespace qvsim::messages
