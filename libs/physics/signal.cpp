#include "physics/signal.hpp"

#include <cmath>

namespace qvsim::physics {

Signal3 Signal3::constant(const Eigen::Vector3d& value) {
  Signal3 s;
  s.offset = value;
  return s;
}

Signal3 Signal3::ramp(const Eigen::Vector3d& value_at_ref, const Eigen::Vector3d& rate, double t_ref_s) {
  Signal3 s;
  s.offset = value_at_ref;
  s.slope = rate;
  s.t_ref_s = t_ref_s;
  return s;
}

Eigen::Vector3d Signal3::value(double t_s) const {
  Eigen::Vector3d v = offset + slope * (t_s - t_ref_s);
  for (int i = 0; i < 3; ++i) {
    if (amplitude[i] != 0.0) {
      v[i] += amplitude[i] * std::sin(angular_frequency[i] * t_s + phase[i]);
    }
  }
  return v;
}

Eigen::Vector3d Signal3::rate(double t_s) const {
  Eigen::Vector3d r = slope;
  for (int i = 0; i < 3; ++i) {
    if (amplitude[i] != 0.0) {
      r[i] += amplitude[i] * angular_frequency[i] * std::cos(angular_frequency[i] * t_s + phase[i]);
    }
  }
  return r;
}

bool Signal3::is_zero() const {
  return offset.isZero(0.0) && slope.isZero(0.0) && amplitude.isZero(0.0);
}

bool Signal3::is_finite() const {
  return offset.allFinite() && slope.allFinite() && amplitude.allFinite() &&
         angular_frequency.allFinite() && phase.allFinite() && std::isfinite(t_ref_s);
}

}  // namespace qvsim::physics
