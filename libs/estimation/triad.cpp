#include "estimation/triad.hpp"

#include <stdexcept>

namespace qvsim::estimation {
namespace {

Eigen::Matrix3d triad_frame(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  const double nu = u.norm();
  const Eigen::Vector3d cross = u.cross(v);
  const double nc = cross.norm();
  if (!(nu > 0.0) || !u.allFinite() || !v.allFinite() || !(nc > 1e-9 * nu * v.norm())) {
    throw std::invalid_argument("triad: vectors are zero, non-finite or collinear");
  }
  Eigen::Matrix3d m;
  m.col(0) = u / nu;
  m.col(1) = cross / nc;
  m.col(2) = m.col(0).cross(m.col(1));
  return m;
}

}  // namespace

TriadSolution triad(const Eigen::Vector3d& b1_B, const Eigen::Vector3d& b2_B, const Eigen::Vector3d& r1_N,
                    const Eigen::Vector3d& r2_N, double sigma1, double sigma2) {
  const Eigen::Matrix3d frame_B = triad_frame(b1_B, b2_B);
  const Eigen::Matrix3d frame_N = triad_frame(r1_N, r2_N);
  const Eigen::Matrix3d dcm_BN = frame_N * frame_B.transpose();  // R(q_BN) = Aᵀ
  physics::Quat q(dcm_BN);
  if (q.w() < 0.0) {
    q.coeffs() = -q.coeffs();
  }

  const Eigen::Vector3d u1 = frame_B.col(0);
  const Eigen::Vector3d u2 = b2_B.normalized();
  const double s1 = sigma1 / b1_B.norm();
  const double s2 = sigma2 / b2_B.norm();
  const double sin2 = u1.cross(u2).squaredNorm();
  const Eigen::Matrix3d bracket = (s2 * s2 - s1 * s1) * u1 * u1.transpose() +
                                  s1 * s1 * u1.dot(u2) * (u1 * u2.transpose() + u2 * u1.transpose());
  return {q.normalized(), s1 * s1 * Eigen::Matrix3d::Identity() + bracket / sin2};
}

}  // namespace qvsim::estimation
