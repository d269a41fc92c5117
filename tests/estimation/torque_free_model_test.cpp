#include "estimation/torque_free_model.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

#include "physics/quaternion.hpp"

namespace qvsim::estimation {
namespace {

const Eigen::Matrix3d kInertia = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();

TEST(TorqueFreeModel, RateIsEulersEquations) {
  const TorqueFreeModel model(kInertia);
  const Eigen::Vector3d w(0.3, -0.2, 0.5);
  // Component form for a diagonal J: J1 ω̇1 = (J2 − J3) ω2 ω3, and cyclic.
  const Eigen::Vector3d expected((2.0 - 3.0) * w.y() * w.z() / 1.0, (3.0 - 1.0) * w.z() * w.x() / 2.0,
                                 (1.0 - 2.0) * w.x() * w.y() / 3.0);
  EXPECT_LT((model.omega_dot(w) - expected).norm(), 1e-16);
}

TEST(TorqueFreeModel, ErrorJacobianMatchesFiniteDifferencesOfTheErrorDynamics) {
  // The error dynamics of q = q̂ ⊗ exp(δθ), ω = ω̂ + δω under q̇ = ½ q ⊗ [ω; 0]: over a short
  // time τ with both rates frozen, exp(δθ(τ)) = exp(−ω̂τ) ⊗ exp(δθ) ⊗ exp(ωτ) exactly, so
  // δθ̇ = lim (log(...)(τ) − log(...)(−τ)) / 2τ; δω̇ = f(ω̂ + δω) − f(ω̂).
  const TorqueFreeModel model(kInertia);
  const Eigen::Vector3d w_hat(0.07, -0.087, 0.105);
  const auto error_rate = [&](const Eigen::Matrix<double, 6, 1>& dx) {
    const Eigen::Vector3d w = w_hat + dx.tail<3>();
    const double tau = 1e-5;
    const auto at = [&](double t) {
      return physics::log_map(physics::exp_map(-w_hat * t) * physics::exp_map(dx.head<3>()) *
                              physics::exp_map(w * t));
    };
    Eigen::Matrix<double, 6, 1> rate;
    rate.head<3>() = (at(tau) - at(-tau)) / (2.0 * tau);
    rate.tail<3>() = model.omega_dot(w) - model.omega_dot(w_hat);
    return rate;
  };
  Matrix6d fd;
  const double eps = 1e-5;
  for (int j = 0; j < 6; ++j) {
    Eigen::Matrix<double, 6, 1> dx = Eigen::Matrix<double, 6, 1>::Zero();
    dx(j) = eps;
    fd.col(j) = (error_rate(dx) - error_rate(-dx)) / (2.0 * eps);
  }
  EXPECT_LT((fd - model.error_jacobian(w_hat)).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(TorqueFreeModel, RejectsNonPositiveDefiniteInertia) {
  EXPECT_THROW(TorqueFreeModel(Eigen::Vector3d(1.0, -2.0, 3.0).asDiagonal()), std::invalid_argument);
  Eigen::Matrix3d asym = kInertia;
  asym(0, 1) = 0.1;
  EXPECT_THROW(TorqueFreeModel{asym}, std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::estimation
