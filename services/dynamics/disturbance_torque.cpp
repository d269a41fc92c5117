#include "dynamics/disturbance_torque.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "estimation/random_stream.hpp"

namespace qvsim::services {

DisturbanceTorque::DisturbanceTorque(const Eigen::Matrix3d& inertia_B, double psd_rad2_s3, double tick_s,
                                     std::uint64_t seed)
    : inertia_B_(inertia_B),
      sigma_(std::sqrt(psd_rad2_s3 / tick_s)),
      stream_(estimation::derive_seed(seed, kDisturbanceStream)) {
  if (!inertia_B.allFinite() || !inertia_B.isApprox(inertia_B.transpose()) ||
      inertia_B.llt().info() != Eigen::Success) {
    throw std::invalid_argument("disturbance torque: the inertia must be symmetric positive definite");
  }
  if (!(psd_rad2_s3 > 0.0) || !std::isfinite(psd_rad2_s3) || !(tick_s > 0.0) || !std::isfinite(sigma_)) {
    throw std::invalid_argument("disturbance torque: the PSD and the tick must be finite and > 0");
  }
}

Eigen::Vector3d DisturbanceTorque::torque_B(std::uint64_t tick) const {
  // One stream per tick (a function of seed and tick: random access for a resumed run).
  estimation::RandomStream draw(estimation::derive_seed(stream_, tick));
  return inertia_B_ * (sigma_ * draw.normal3());
}

}  // namespace qvsim::services
