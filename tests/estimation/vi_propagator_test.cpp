#include "estimation/vi_propagator.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "error_state_fd.hpp"
#include "physics/propagator.hpp"

namespace qvsim::estimation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
const Eigen::Matrix3d kInertia = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
const Eigen::Vector3d kOmega0 = Eigen::Vector3d(4.0, -5.0, 6.0) * (std::numbers::pi / 180.0);  // mekf_spec §2
const ViPropagatorOptions kSingleStep{kInf, kInf};                                 // VI-1
const ViPropagatorOptions kSubsteps{0.1, 0.5};                                     // VI-s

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

TEST(ViPropagator, TransitionMatrixMatchesFiniteDifferencesOfTheViMap) {
  // mekf_spec §6.2: exact for the VI map, FD-checked to ≤ 4e-9 for h = 0.1…7 s.
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.3, -0.2, 0.1, 0.9));
  const struct {
    double dt;
    ViPropagatorOptions options;
  } cases[] = {{0.1, kSingleStep}, {1.0, kSingleStep}, {5.0, kSingleStep}, {7.0, kSingleStep},
               {1.0, kSubsteps},   {20.0, kSubsteps}};
  for (const auto& c : cases) {
    ViPropagator prop(TorqueFreeModel(kInertia), c.options);
    const Matrix6d Phi = prop.propagate(q, kOmega0, c.dt).Phi;
    const Matrix6d fd = testing::finite_difference_transition(map_of(prop, c.dt), q, kOmega0, 1e-6);
    EXPECT_LT(testing::relative_frobenius(Phi, fd), 1e-7) << "dt " << c.dt;
  }
}

TEST(ViPropagator, SingleStepIsSplitOnlyWhereNewtonFails) {
  // h_crit ≈ 7.37 s for this state (mekf_spec §6.2): VI-1 takes 2 steps at Δt = 10 s, 4 at 20 s,
  // and its chained Φ is still the exact derivative of what it did.
  const physics::Quat q = physics::Quat::Identity();
  ViPropagator prop(TorqueFreeModel(kInertia), kSingleStep);
  EXPECT_EQ(prop.propagate(q, kOmega0, 5.0).substeps, 1);
  EXPECT_EQ(prop.propagate(q, kOmega0, 20.0).substeps, 4);
  const Prediction p = prop.propagate(q, kOmega0, 10.0);
  EXPECT_EQ(p.substeps, 2);
  const Matrix6d fd = testing::finite_difference_transition(map_of(prop, 10.0), q, kOmega0, 1e-6);
  EXPECT_LT(testing::relative_frobenius(p.Phi, fd), 1e-7);
}

TEST(ViPropagator, RotationGuardBoundsTheStep) {
  // |ω| = 20 rad/s: the 0.5 rad guard asks for h ≤ 0.025 s, i.e. 40 substeps over 1 s.
  ViPropagator prop(TorqueFreeModel(kInertia), kSubsteps);
  const Eigen::Vector3d fast = Eigen::Vector3d(12.0, 0.0, 16.0);
  EXPECT_EQ(prop.propagate(physics::Quat::Identity(), fast, 1.0).substeps, 40);
  EXPECT_EQ(prop.propagate(physics::Quat::Identity(), kOmega0, 1.0).substeps, 10);
}

TEST(ViPropagator, MeanAndMatrixAccuracyAgainstTheExactFlow) {
  // mekf_spec §6.2 (independent numpy reference, from (q₀, ω₀)): VI one-step attitude error
  // 3.1e-5° / 0.032° at h = 0.1 / 1 s (third-order local error), Φ relative error 5.0e-6 / 4.2e-3.
  const physics::Quat q = physics::Quat::Identity();
  ViPropagator prop(TorqueFreeModel(kInertia), kSingleStep);
  const struct {
    double h, attitude_lo_deg, attitude_hi_deg, phi_lo, phi_hi;
  } cases[] = {{0.1, 2.5e-5, 3.7e-5, 4e-6, 6e-6}, {1.0, 0.026, 0.038, 3.4e-3, 5e-3}};
  for (const auto& c : cases) {
    const Prediction p = prop.propagate(q, kOmega0, c.h);
    const double e = physics::angle_between(p.q_BN, exact_flow(c.h)(q, kOmega0).first) * kRadToDeg;
    EXPECT_GT(e, c.attitude_lo_deg) << "h " << c.h;
    EXPECT_LT(e, c.attitude_hi_deg) << "h " << c.h;
    const double ephi =
        testing::relative_frobenius(p.Phi, testing::finite_difference_transition(exact_flow(c.h), q, kOmega0, 1e-6));
    EXPECT_GT(ephi, c.phi_lo) << "h " << c.h;
    EXPECT_LT(ephi, c.phi_hi) << "h " << c.h;
  }
}

TEST(ViPropagator, ConservesInertialMomentumAndEnergy) {
  ViPropagator prop(TorqueFreeModel(kInertia), kSubsteps);
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.1, 0.2, 0.3, 0.9));
  const Prediction p = prop.propagate(q, kOmega0, 400.0);
  const Eigen::Vector3d h0 = physics::dcm(q) * kInertia * kOmega0;
  const Eigen::Vector3d h1 = physics::dcm(p.q_BN) * kInertia * p.omega_BN_B;
  // 4000 steps: exact up to accumulated round-off (RK4 at this step drifts by ~1e-9).
  EXPECT_LT((h1 - h0).norm(), 1e-12 * h0.norm());
  const double e0 = kOmega0.dot(kInertia * kOmega0);
  EXPECT_NEAR(p.omega_BN_B.dot(kInertia * p.omega_BN_B), e0, 1e-12 * e0);
}

TEST(ViPropagator, ReportsAStepItCannotTake) {
  // 1000 rad/s over 1 s: even 2⁸ subdivisions leave h|ω| ≈ 3.9, past the fold.
  ViPropagator prop(TorqueFreeModel(kInertia), kSingleStep);
  EXPECT_THROW(prop.propagate(physics::Quat::Identity(), Eigen::Vector3d(600.0, 0.0, 800.0), 1.0),
               physics::IntegrationError);
}

TEST(ViPropagator, RepeatedCallsGiveTheSameBits) {
  ViPropagator prop(TorqueFreeModel(kInertia), kSubsteps);
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.1, 0.2, 0.3, 0.9));
  const Prediction a = prop.propagate(q, kOmega0, 2.3);
  prop.propagate(q, 2.0 * kOmega0, 0.7);  // a different call in between must leave no trace
  const Prediction b = prop.propagate(q, kOmega0, 2.3);
  EXPECT_EQ(a.q_BN.coeffs(), b.q_BN.coeffs());
  EXPECT_EQ(a.omega_BN_B, b.omega_BN_B);
  EXPECT_EQ(a.Phi, b.Phi);
}

}  // namespace
}  // namespace qvsim::estimation
