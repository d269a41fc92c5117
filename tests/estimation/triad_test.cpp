#include "estimation/triad.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "estimation/random_stream.hpp"

namespace qvsim::estimation {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

physics::Quat random_attitude(RandomStream& rng) {
  const Eigen::Vector4d v(rng.normal(), rng.normal(), rng.normal(), rng.normal());
  return physics::normalized(physics::quat_from_xyzw(v));
}

TEST(Triad, ExactOnNoiseFreeInputIncludingScaledVectors) {
  RandomStream rng(7);
  double worst_deg = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const physics::Quat q = random_attitude(rng);
    const Eigen::Vector3d r1 = rng.normal3();
    const Eigen::Vector3d r2 = rng.normal3();
    const Eigen::Matrix3d A = physics::dcm(q).transpose();
    // Scale the body vectors by unrelated positive factors: TRIAD must not care.
    const double s1 = std::exp(3.0 * rng.normal());
    const double s2 = std::exp(3.0 * rng.normal());
    const TriadSolution sol = triad(s1 * A * r1, s2 * A * r2, r1, r2, 0.01, 0.01);
    worst_deg = std::max(worst_deg, physics::angle_between(sol.q_BN, q) * kRadToDeg);
    EXPECT_GE(sol.q_BN.w(), 0.0);
    EXPECT_NEAR(sol.q_BN.norm(), 1.0, 1e-15);
  }
  EXPECT_LE(worst_deg, 1e-10);
}

TEST(Triad, CovarianceMatchesMonteCarlo) {
  // The Fig. 9 geometry (60° between the vectors) at a tilted attitude, σ = 0.01 per component.
  const Eigen::Vector3d r1(1.0, 0.0, 0.0);
  const Eigen::Vector3d r2(0.5, 0.5, std::sqrt(0.5));
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.2, -0.4, 0.1, 0.9));
  const Eigen::Matrix3d A = physics::dcm(q).transpose();
  const double sigma = 0.01;
  RandomStream rng(31);
  const int n = 100000;
  const Eigen::Matrix3d predicted = triad(A * r1, A * r2, r1, r2, sigma, sigma).covariance_B;
  Eigen::Matrix3d mc = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d b1 = A * r1 + sigma * rng.normal3();
    const Eigen::Vector3d b2 = A * r2 + sigma * rng.normal3();
    const TriadSolution sol = triad(b1, b2, r1, r2, sigma, sigma);
    // Error in the convention of the covariance: q_true = q̂ ⊗ exp(δθ).
    const Eigen::Vector3d dtheta = physics::log_map(sol.q_BN.conjugate() * q);
    mc += dtheta * dtheta.transpose();
  }
  mc /= n;
  // Sampling error of a covariance estimate: about √(2/n) = 0.45 % relative (Frobenius);
  // the first-order formula itself is good to O(σ²) ≈ 1e-4 relative.
  const double rel = (mc - predicted).norm() / predicted.norm();
  EXPECT_LT(rel, 0.02);
  // And the formula is not trivially isotropic here: its anisotropy is well resolved.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(predicted);
  EXPECT_GT(eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff(), 2.0);
}

TEST(Triad, CovarianceOfOrthogonalUnitVectorsIsTheTextbookForm) {
  // b1 ⟂ b2: P = s1² 1 + (s2² − s1²) b1 b1ᵀ — the anchor-axis rotation is seen only by vector 2.
  const TriadSolution sol = triad(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(),
                                  Eigen::Vector3d::UnitY(), 0.01, 0.03);
  const Eigen::Matrix3d expected = Eigen::Vector3d(0.03 * 0.03, 0.01 * 0.01, 0.01 * 0.01).asDiagonal();
  EXPECT_LT((sol.covariance_B - expected).norm(), 1e-18);
}

TEST(Triad, RejectsCollinearOrZeroVectors) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  EXPECT_THROW(triad(x, 2.0 * x, x, Eigen::Vector3d::UnitY(), 0.01, 0.01), std::invalid_argument);
  EXPECT_THROW(triad(Eigen::Vector3d::Zero(), x, x, Eigen::Vector3d::UnitY(), 0.01, 0.01), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::estimation
