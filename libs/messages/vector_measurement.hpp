#pragma once
// qvsim/measurement/vector: one vector sensor reading (idl/qvsim.idl, VectorMeasurement).
// The model is estimation/vector_sensor.hpp's: b = M A(q_BN) r_N + β + n, not renormalised.
#include <cstdint>

#include <Eigen/Core>

#include "messages/header.hpp"

namespace qvsim::messages {

struct VectorMeasurement final {
  Header header;  ///< header.sim_time_s = measurement time
  std::uint32_t sensor_id = 0;
  Eigen::Vector3d b_B = Eigen::Vector3d::Zero();  ///< measured vector, body axes
  Eigen::Vector3d r_N = Eigen::Vector3d::Zero();  ///< inertial reference, nonzero
  double sigma = 0.0;                             ///< per-component noise σ ≥ 0 (units of r_N)
};

/// Header; finite r_N with |r_N| > 0 (out_of_range for a zero reference); 0 ≤ σ ≤ |r_N|
/// (a σ as large as the reference carries no direction); finite b_B with
/// |b_B| ≤ max_vector_ratio · (|r_N| + σ).
Verdict validate(const VectorMeasurement& m, const ValidationLimits& limits = {});

}  // namespace qvsim::messages
