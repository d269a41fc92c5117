#pragma once
// qvsim/measurement/gyro: one rate gyro reading (idl/qvsim.idl, GyroMeasurement). The noise
// model is estimation/rate_gyro.hpp's (Farrenkopf): σ_v angle random walk, σ_u rate random walk.
#include <cstdint>

#include <Eigen/Core>

#include "messages/header.hpp"

namespace qvsim::messages {

struct GyroMeasurement final {
  Header header;  ///< header.sim_time_s = measurement time
  std::uint32_t sensor_id = 0;
  Eigen::Vector3d omega_m_B = Eigen::Vector3d::Zero();  ///< measured body rate (rad/s)
  double sigma_v = 0.0;                                 ///< ARW (rad/√s), ≥ 0
  double sigma_u = 0.0;                                 ///< RRW (rad/s^{3/2}), ≥ 0
};

/// Header; |ω_m| ≤ max_rate; σ_v, σ_u finite and in [0, max_rate].
Verdict validate(const GyroMeasurement& m, const ValidationLimits& limits = {});

}  // namespace qvsim::messages
