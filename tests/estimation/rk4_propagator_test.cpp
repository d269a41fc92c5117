#include "estimation/rk4_propagator.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "error_state_fd.hpp"

namespace qvsim::estimation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
const Eigen::Matrix3d kInertia = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
const Eigen::Vector3d kOmega0 = Eigen::Vector3d(4.0, -5.0, 6.0) * (std::numbers::pi / 180.0);  // mekf_spec §2

testing::MeanMap map_of(ErrorStatePropagator& prop, double dt) {
  return [&prop, dt](const physics::Quat& q, const Eigen::Vector3d& w) {
    const Prediction p = prop.propagate(q, w, dt);
    return std::make_pair(p.q_BN, p.omega_BN_B);
  };
}

testing::MeanMap exact_flow(double dt) {
  return [dt](const physics::Quat& q, const Eigen::Vector3d& w) {
    return testing::reference_flow(kInertia, q, w, dt, 1e-3);
  };
}

TEST(Rk4Propagator, VariationalMatrixMatchesFiniteDifferencesOfItsMap) {
  // The δω rows are the exact derivative of the RK4 ω-map (RK4 commutes with linearisation in
  // the same coordinates); the δθ rows are RK4 applied to the error dynamics in body-frame error
  // coordinates, which differs from the derivative of the quaternion map at O((h|ω|)⁵) per step.
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.3, -0.2, 0.1, 0.9));
  double theta_rows_error[2] = {0.0, 0.0};
  for (const auto& [dt, h_max] : {std::pair{0.1, 0.1}, {1.0, 0.1}, {1.0, kInf}, {2.0, kInf}}) {
    Rk4Propagator prop(TorqueFreeModel(kInertia), {h_max, Rk4Transition::variational});
    const Matrix6d Phi = prop.propagate(q, kOmega0, dt).Phi;
    const Matrix6d fd = testing::finite_difference_transition(map_of(prop, dt), q, kOmega0, 1e-6);
    EXPECT_LT((Phi - fd).bottomRows<3>().norm(), 1e-8 * fd.norm()) << "dt " << dt << " h_max " << h_max;
    const double theta_error = (Phi - fd).topRows<3>().norm() / fd.norm();
    if (h_max == kInf) {
      theta_rows_error[dt == 1.0 ? 0 : 1] = theta_error;
    } else {
      EXPECT_LT(theta_error, 1e-7) << "dt " << dt << " h_max " << h_max;
    }
  }
  EXPECT_LT(theta_rows_error[1], 1e-4);
  EXPECT_NEAR(std::log2(theta_rows_error[1] / theta_rows_error[0]), 5.0, 0.5);
}

TEST(Rk4Propagator, MatricesAgainstTheExactFlowJacobian) {
  // mekf_spec §6.2 (independent numpy reference, at (q₀, ω₀)): relative Frobenius error of one
  // RK4-variational step 3.5e-11 / 2.9e-6 / 6.6e-5 at Δt = 0.1 / 1 / 2 s, of 1 + FΔt
  // 5.2e-4 / 4.3e-2 / 1.2e-1.
  const physics::Quat q = physics::Quat::Identity();
  const struct {
    double dt, variational_max, first_order_lo, first_order_hi;
  } cases[] = {{0.1, 1e-8, 4e-4, 7e-4}, {1.0, 6e-6, 3.5e-2, 5.5e-2}, {2.0, 1.3e-4, 0.09, 0.15}};
  for (const auto& c : cases) {
    const Matrix6d exact = testing::finite_difference_transition(exact_flow(c.dt), q, kOmega0, 1e-6);
    Rk4Propagator variational(TorqueFreeModel(kInertia), {kInf, Rk4Transition::variational});
    Rk4Propagator first_order(TorqueFreeModel(kInertia), {kInf, Rk4Transition::first_order});
    const double ev = testing::relative_frobenius(variational.propagate(q, kOmega0, c.dt).Phi, exact);
    const double ef = testing::relative_frobenius(first_order.propagate(q, kOmega0, c.dt).Phi, exact);
    EXPECT_LT(ev, c.variational_max) << "dt " << c.dt;
    EXPECT_GT(ef, c.first_order_lo) << "dt " << c.dt;
    EXPECT_LT(ef, c.first_order_hi) << "dt " << c.dt;
  }
}

TEST(Rk4Propagator, SubstepsMakeTheChainedMatrixAccurate) {
  // 20 s in 0.1 s substeps (EKF-Ds): Φ stays close to the exact flow Jacobian, whereas one
  // RK4 step of 20 s is far off.
  const physics::Quat q = physics::Quat::Identity();
  const Matrix6d exact = testing::finite_difference_transition(exact_flow(20.0), q, kOmega0, 1e-6);
  Rk4Propagator substeps(TorqueFreeModel(kInertia), {0.1, Rk4Transition::variational});
  const Prediction p = substeps.propagate(q, kOmega0, 20.0);
  EXPECT_EQ(p.substeps, 200);
  EXPECT_LT(testing::relative_frobenius(p.Phi, exact), 1e-6);
}

TEST(Rk4Propagator, MeanHasFifthOrderLocalError) {
  // One-step attitude error against the exact flow; mekf_spec §6.2 lists 1.3e-5° at h = 1 s and
  // 4.1e-4° at 2 s (ratio 32 = 2⁵).
  Rk4Propagator prop(TorqueFreeModel(kInertia), {kInf, Rk4Transition::variational});
  const physics::Quat q = physics::Quat::Identity();
  const auto error_deg = [&](double h) {
    const Prediction p = prop.propagate(q, kOmega0, h);
    return physics::angle_between(p.q_BN, exact_flow(h)(q, kOmega0).first) * kRadToDeg;
  };
  const double e1 = error_deg(1.0);
  const double e2 = error_deg(2.0);
  EXPECT_LT(e1, 2.0e-5);
  EXPECT_LT(e2, 6.0e-4);
  EXPECT_NEAR(std::log2(e2 / e1), 5.0, 0.3);
}

TEST(Rk4Propagator, RepeatedCallsGiveTheSameBits) {
  Rk4Propagator prop(TorqueFreeModel(kInertia), {0.1, Rk4Transition::variational});
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.1, 0.2, 0.3, 0.9));
  const Prediction a = prop.propagate(q, kOmega0, 1.3);
  const Prediction b = prop.propagate(q, kOmega0, 1.3);
  EXPECT_EQ(a.q_BN.coeffs(), b.q_BN.coeffs());
  EXPECT_EQ(a.omega_BN_B, b.omega_BN_B);
  EXPECT_EQ(a.Phi, b.Phi);
  EXPECT_EQ(a.substeps, 13);
  EXPECT_NEAR(a.q_BN.norm(), 1.0, 1e-15);
}

}  // namespace
}  // namespace qvsim::estimation
