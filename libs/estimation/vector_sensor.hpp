#pragma once
// Vector sensors (sun sensor, magnetometer): an inertially fixed reference r_N seen in the body.
//
//   b = M A(q_BN) r_N + β + n,   A(q) = R(q)ᵀ (inertial → body),   n ~ N(0, σ² 1₃)
//
// M = R(exp(μ))ᵀ is the misalignment of the sensor axes (rotation vector μ, body axes) and β a
// constant bias; both are truth-side errors the filter does not know about. The output is NOT
// renormalised, matching mekf_spec §2–§3 (R = σ² 1₃ is then exact for the filter). Each sensor
// owns one seeded random stream, so a run is reproducible from its seeds alone.
#include <cstdint>

#include <Eigen/Core>

#include "estimation/random_stream.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::estimation {

/// One vector measurement as the filter receives it (mekf_spec §8 packet).
struct VectorMeasurement final {
  double t_s = 0.0;
  int sensor_id = 0;
  std::uint64_t seq = 0;
  Eigen::Vector3d b_B = Eigen::Vector3d::Zero();  ///< measured vector, body axes
  Eigen::Vector3d r_N = Eigen::Vector3d::Zero();  ///< its inertial reference
  double sigma = 0.0;                             ///< per-component noise σ, same units as b
};

struct VectorSensorConfig final {
  int sensor_id = 0;
  Eigen::Vector3d reference_N = Eigen::Vector3d::UnitX();
  double sigma = 0.0;                                        ///< ≥ 0
  Eigen::Vector3d bias_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d misalignment_B = Eigen::Vector3d::Zero();  ///< μ (rad)
};

class VectorSensor final {
 public:
  /// Throws std::invalid_argument for non-finite entries, σ < 0 or a zero reference.
  VectorSensor(const VectorSensorConfig& config, std::uint64_t seed);

  /// The next measurement at time t of a body with attitude q_BN; seq counts from 0.
  VectorMeasurement measure(double t_s, const physics::Quat& q_BN);

  const VectorSensorConfig& config() const { return config_; }

 private:
  VectorSensorConfig config_;
  Eigen::Matrix3d misalignment_;  // M
  RandomStream noise_;
  std::uint64_t next_seq_ = 0;
};

}  // namespace qvsim::estimation
