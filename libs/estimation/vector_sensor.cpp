#include "estimation/vector_sensor.hpp"

#include <cmath>
#include <stdexcept>

namespace qvsim::estimation {

VectorSensor::VectorSensor(const VectorSensorConfig& config, std::uint64_t seed)
    : config_(config), noise_(seed) {
  if (!config.reference_N.allFinite() || !config.bias_B.allFinite() ||
      !config.misalignment_B.allFinite() || !std::isfinite(config.sigma)) {
    throw std::invalid_argument("vector sensor: non-finite configuration");
  }
  if (config.sigma < 0.0) {
    throw std::invalid_argument("vector sensor: sigma must be >= 0");
  }
  if (config.reference_N.norm() == 0.0) {
    throw std::invalid_argument("vector sensor: zero reference vector");
  }
  misalignment_ = physics::dcm(physics::exp_map(config.misalignment_B)).transpose();
}

VectorMeasurement VectorSensor::measure(double t_s, const physics::Quat& q_BN) {
  const Eigen::Vector3d truth_B = physics::dcm(q_BN).transpose() * config_.reference_N;
  VectorMeasurement m;
  m.t_s = t_s;
  m.sensor_id = config_.sensor_id;
  m.seq = next_seq_++;
  m.b_B = misalignment_ * truth_B + config_.bias_B + config_.sigma * noise_.normal3();
  m.r_N = config_.reference_N;
  m.sigma = config_.sigma;
  return m;
}

}  // namespace qvsim::estimation
