#include "messages/attitude_estimate.hpp"

#include <cmath>
#include <limits>

#include "messages/checks.hpp"

namespace qvsim::messages {
namespace {

Verdict check_covariance(const Eigen::MatrixXd& p) {
  const bool square = p.rows() == p.cols();
  if (!square || (p.rows() != 6 && p.rows() != 9)) {
    return Verdict::fail(Reason::bad_size, "covariance");
  }
  if (!p.allFinite()) {
    return Verdict::fail(Reason::non_finite, "covariance");
  }
  const double scale = p.cwiseAbs().maxCoeff();
  if ((p - p.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    return Verdict::fail(Reason::bad_covariance, "covariance");
  }
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    if (!(p(i, i) > 0.0)) {
      return Verdict::fail(Reason::bad_covariance, "covariance");
    }
    for (Eigen::Index j = 0; j < i; ++j) {
      if (std::abs(p(i, j)) > std::sqrt(p(i, i) * p(j, j)) * (1.0 + 1e-9)) {
        return Verdict::fail(Reason::bad_covariance, "covariance");
      }
    }
  }
  return Verdict::pass();
}

}  // namespace

Verdict validate(const AttitudeEstimate& e, const ValidationLimits& limits) {
  const Verdict v = checks::first_failure(
      validate(e.header, limits), checks::unit_quaternion(e.q_BN, limits.quaternion_norm_tolerance, "q_BN"),
      checks::bounded(e.omega_BN_B, limits.max_rate_rad_s, "omega_BN_B"),
      checks::bounded(e.gyro_bias_B, limits.max_rate_rad_s, "gyro_bias_B"), check_covariance(e.covariance),
      checks::in_range(e.last_nis, 0.0, std::numeric_limits<double>::max(), "last_nis"));
  if (!v.ok()) {
    return v;
  }
  if (e.nis_dof == 0 && e.last_nis != 0.0) {
    return Verdict::fail(Reason::inconsistent, "last_nis");
  }
  if (e.measurements_used < e.updates) {
    return Verdict::fail(Reason::inconsistent, "measurements_used");
  }
  return Verdict::pass();
}

}  // namespace qvsim::messages
