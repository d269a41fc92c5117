#include "estimation/rate_gyro.hpp"

#include <cmath>
#include <stdexcept>

namespace qvsim::estimation {

RateGyro::RateGyro(const RateGyroConfig& config, std::uint64_t seed)
    : config_(config), noise_(seed), bias_B_(config.initial_bias_B) {
  if (!std::isfinite(config.sample_period_s) || !std::isfinite(config.sigma_v) ||
      !std::isfinite(config.sigma_u) || !config.initial_bias_B.allFinite()) {
    throw std::invalid_argument("rate gyro: non-finite configuration");
  }
  if (config.sample_period_s <= 0.0) {
    throw std::invalid_argument("rate gyro: sample period must be > 0");
  }
  if (config.sigma_v < 0.0 || config.sigma_u < 0.0) {
    throw std::invalid_argument("rate gyro: sigmas must be >= 0");
  }
}

GyroMeasurement RateGyro::measure(double t_s, const Eigen::Vector3d& omega_true_B) {
  const double dt = config_.sample_period_s;
  const Eigen::Vector3d bias_prev = bias_B_;
  bias_B_ += config_.sigma_u * std::sqrt(dt) * noise_.normal3();
  const double white = std::sqrt(config_.sigma_v * config_.sigma_v / dt +
                                 config_.sigma_u * config_.sigma_u * dt / 12.0);
  GyroMeasurement m;
  m.t_s = t_s;
  m.seq = next_seq_++;
  m.omega_m_B = omega_true_B + 0.5 * (bias_B_ + bias_prev) + white * noise_.normal3();
  return m;
}

}  // namespace qvsim::estimation
