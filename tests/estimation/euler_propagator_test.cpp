#include "estimation/euler_propagator.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "error_state_fd.hpp"

namespace qvsim::estimation {
namespace {

const Eigen::Matrix3d kInertia = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();

TEST(EulerPropagator, IsExactForAPrincipalAxisSpin) {
  // ω along a principal axis is constant, and the attitude is exp(ωΔt): zero-order hold is exact.
  EulerPropagator prop{TorqueFreeModel(kInertia)};
  const Eigen::Vector3d w(0.0, 0.0, 0.3);
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.1, 0.2, 0.3, 0.9));
  const Prediction p = prop.propagate(q, w, 2.0);
  const physics::Quat expected = q * physics::Quat(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(physics::angle_between(p.q_BN, expected), 1e-15);
  EXPECT_LT((p.omega_BN_B - w).norm(), 1e-17);
}

TEST(EulerPropagator, TransitionMatrixIsFirstOrderAccurate) {
  // Φ = 1 + FΔt against the exact flow Jacobian: the error shrinks as Δt² (the mean as Δt²
  // too, but only Φ is checked here).
  EulerPropagator prop{TorqueFreeModel(kInertia)};
  const Eigen::Vector3d w = Eigen::Vector3d(4.0, -5.0, 6.0) * (std::numbers::pi / 180.0);
  const physics::Quat q = physics::Quat::Identity();
  const auto flow = [&](double dt) {
    return [dt](const physics::Quat& q0, const Eigen::Vector3d& w0) {
      return testing::reference_flow(kInertia, q0, w0, dt, 1e-3);
    };
  };
  const double e1 = (prop.propagate(q, w, 0.2).Phi - testing::finite_difference_transition(flow(0.2), q, w, 1e-6)).norm();
  const double e2 = (prop.propagate(q, w, 0.1).Phi - testing::finite_difference_transition(flow(0.1), q, w, 1e-6)).norm();
  EXPECT_NEAR(e1 / e2, 4.0, 0.2);
}

}  // namespace
}  // namespace qvsim::estimation
