// The reaction-wheel model against references worked out by hand: momentum h0 + τ t, the torque
// clip, the momentum limit (time to saturation H/τ_max, and a saturated wheel can only slow down),
// h_wheels_B = Σ h_w ĝ_w on a skewed set, and a wheel spun up on a body at rest: the body turns
// the other way with I ω = −h_wheels_B (total momentum zero) and angle −τ t²/(2 I).
#include "physics/reaction_wheels.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "physics/variational_integrator.hpp"

namespace qvsim::physics {
namespace {

ReactionWheels three_wheels(const Eigen::Vector3d& h0) {
  std::vector<ReactionWheel> wheels(3);
  for (int i = 0; i < 3; ++i) {
    wheels[static_cast<std::size_t>(i)] = ReactionWheel{Eigen::Vector3d::Unit(i), 0.05, 1.0};
  }
  return ReactionWheels(wheels, h0);
}

TEST(ReactionWheels, IntegratesTorqueIntoMomentumAlongTheAxes) {
  ReactionWheels bank = three_wheels(Eigen::Vector3d(0.1, 0.0, -0.2));
  const Eigen::Vector3d tau(0.01, -0.02, 0.03);
  for (int k = 0; k < 100; ++k) {
    const ReactionWheels::Step step = bank.feasible(tau, 0.01);
    EXPECT_EQ(step.torques_N_m, tau);
    EXPECT_EQ(step.torque_limited + step.momentum_limited, 0u);
    bank.advance(step.torques_N_m, 0.01);
  }
  const Eigen::Vector3d expected(0.1 + 0.01, 0.0 - 0.02, -0.2 + 0.03);  // h0 + τ t, t = 1 s
  EXPECT_TRUE(bank.momenta().isApprox(expected, 1e-13));
  EXPECT_TRUE(bank.h_wheels_B().isApprox(expected, 1e-13));  // orthogonal unit axes: G = 1
  EXPECT_TRUE(bank.h_dot_wheels_B(tau).isApprox(tau, 1e-15));
}

TEST(ReactionWheels, ClipsTorqueAtItsLimit) {
  const ReactionWheels bank = three_wheels(Eigen::Vector3d::Zero());
  const ReactionWheels::Step step = bank.feasible(Eigen::Vector3d(1.0, -1.0, 0.01), 0.01);
  EXPECT_EQ(step.torques_N_m, Eigen::Vector3d(0.05, -0.05, 0.01));
  EXPECT_EQ(step.torque_limited, 2u);
  EXPECT_EQ(step.momentum_limited, 0u);
}

TEST(ReactionWheels, StopsAtTheMomentumLimitButCanSlowDown) {
  ReactionWheels bank = three_wheels(Eigen::Vector3d(0.9995, -0.9995, 0.0));
  ReactionWheels::Step step = bank.feasible(Eigen::Vector3d(0.05, -0.05, 0.0), 0.1);
  EXPECT_NEAR(step.torques_N_m[0], 0.005, 1e-12);  // only the 0.0005 N m s left, over 0.1 s
  EXPECT_NEAR(step.torques_N_m[1], -0.005, 1e-12);
  EXPECT_EQ(step.momentum_limited, 2u);
  bank.advance(step.torques_N_m, 0.1);
  EXPECT_DOUBLE_EQ(bank.momenta()[0], 1.0);
  EXPECT_DOUBLE_EQ(bank.momenta()[1], -1.0);
  step = bank.feasible(Eigen::Vector3d(0.05, 0.05, 0.0), 0.1);
  EXPECT_EQ(step.torques_N_m[0], 0.0) << "at the limit: no further";
  EXPECT_EQ(step.torques_N_m[1], 0.05) << "away from the limit: free";
  step = bank.feasible(Eigen::Vector3d(-0.05, -0.05, 0.0), 0.1);
  EXPECT_EQ(step.torques_N_m[0], -0.05) << "away from the limit: free";
  EXPECT_EQ(step.torques_N_m[1], 0.0) << "at the limit: no further";
}

TEST(ReactionWheels, ClipsTheTorqueFirstThenCutsItAtTheMomentumLimit) {
  const ReactionWheels bank = three_wheels(Eigen::Vector3d(0.999, 0.0, 0.0));
  const ReactionWheels::Step step = bank.feasible(Eigen::Vector3d(1.0, 0.0, 0.0), 0.1);
  EXPECT_NEAR(step.torques_N_m[0], 0.001 / 0.1, 1e-12);  // 0.05 allowed, but only 0.001 N m s left
  EXPECT_EQ(step.torque_limited, 1u);
  EXPECT_EQ(step.momentum_limited, 1u);
}

TEST(ReactionWheels, SaturatesAfterMaxMomentumOverMaxTorque) {
  // One wheel, H = 1 N m s, τ_max = 0.05 N m, commanded 10 × τ_max: full at t = H / τ_max = 20 s.
  ReactionWheels bank({ReactionWheel{Eigen::Vector3d::UnitZ(), 0.05, 1.0}}, Eigen::VectorXd::Zero(1));
  const double dt = 0.1;
  const Eigen::VectorXd commanded = Eigen::VectorXd::Constant(1, 0.5);
  int first_cut = -1;
  for (int k = 0; k < 300; ++k) {
    const ReactionWheels::Step step = bank.feasible(commanded, dt);
    EXPECT_EQ(step.torque_limited, 1u);
    if (step.momentum_limited > 0 && first_cut < 0) {
      first_cut = k;
    }
    bank.advance(step.torques_N_m, dt);
    ASSERT_LE(bank.momenta()[0], 1.0) << "step " << k;
    if (k < 199) {
      EXPECT_NEAR(bank.momenta()[0], 0.05 * dt * (k + 1), 1e-12) << "step " << k;
    }
  }
  EXPECT_NEAR(bank.momenta()[0], 1.0, 1e-15);
  EXPECT_NEAR(first_cut, 200, 1) << "the limit is reached at step 200 (t = 20 s), give or take rounding";
}

TEST(ReactionWheels, SumsSkewedAxes) {
  std::vector<ReactionWheel> wheels(4);
  const double c = 1.0 / std::sqrt(3.0);
  const Eigen::Vector3d axes[4] = {{c, c, c}, {-c, c, c}, {c, -c, c}, {c, c, -c}};
  for (int i = 0; i < 4; ++i) {
    wheels[static_cast<std::size_t>(i)] = ReactionWheel{axes[i], 0.1, 1.0};
  }
  const Eigen::Vector4d h(0.1, 0.2, -0.3, 0.4);
  const ReactionWheels bank(wheels, h);
  // Σ h_w ĝ_w component by component: x = c(0.1 − 0.2 − 0.3 + 0.4), y = c(0.1 + 0.2 + 0.3 + 0.4),
  // z = c(0.1 + 0.2 − 0.3 − 0.4).
  const Eigen::Vector3d by_hand = c * Eigen::Vector3d(0.0, 1.0, -0.4);
  EXPECT_TRUE(bank.h_wheels_B().isApprox(by_hand, 1e-15));
  EXPECT_EQ(bank.spin_axes_B().col(1), axes[1]);
  EXPECT_THROW(ReactionWheels(wheels, Eigen::Vector3d::Zero()), std::invalid_argument);
}

TEST(ReactionWheels, ASpacecraftWithoutWheelsHasNoWheelMomentumOrRate) {
  // A torque-only spacecraft (the known-input estimator's tests): the sums over no wheels are zero
  // (and under UBSan not a product over an empty matrix).
  const ReactionWheels none({}, Eigen::VectorXd());
  EXPECT_EQ(none.size(), 0u);
  EXPECT_EQ(none.h_wheels_B(), Eigen::Vector3d::Zero());
  EXPECT_EQ(none.h_dot_wheels_B(Eigen::VectorXd()), Eigen::Vector3d::Zero());
}

TEST(ReactionWheels, SpinningUpAWheelTurnsABodyAtRestTheOtherWay) {
  // Body at rest, I = diag(2, 3, 4) kg m², one wheel on x at τ = 0.01 N m for 10 s, no external
  // torque. Total momentum stays zero and ω stays along x (no gyroscopic term), so by hand
  //   h_w = τ t = 0.1 N m s,  ω_x = −τ t / I_xx = −0.05 rad/s,  θ_x = −τ t² / (2 I_xx) = −0.25 rad,
  // stepped as the dynamics service steps it (ρ a ramp over each held-torque step).
  ReactionWheels wheels({ReactionWheel{Eigen::Vector3d::UnitX(), 0.05, 1.0}}, Eigen::VectorXd::Zero(1));
  SpacecraftModel model;
  model.inertia_B = Eigen::Vector3d(2.0, 3.0, 4.0).asDiagonal();
  model.rotor_momentum_B = Signal3::constant(wheels.h_wheels_B());
  VariationalIntegrator vi(model);
  vi.reset(AttitudeState{});
  const double dt = 0.01;
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(1, 0.01);
  for (int k = 0; k < 1000; ++k) {
    const ReactionWheels::Step step = wheels.feasible(tau, dt);
    vi.set_inputs(Signal3::ramp(wheels.h_wheels_B(), wheels.h_dot_wheels_B(step.torques_N_m), vi.state().t_s),
                  Signal3{});
    vi.advance(dt);
    wheels.advance(step.torques_N_m, dt);
  }
  EXPECT_NEAR(vi.state().t_s, 10.0, 1e-12);
  EXPECT_NEAR(wheels.momenta()[0], 0.1, 1e-13);
  EXPECT_TRUE(vi.state().omega_BN_B.isApprox(Eigen::Vector3d(-0.05, 0.0, 0.0), 1e-10)) << vi.state().omega_BN_B;
  const Eigen::Vector3d total_B = model.inertia_B * vi.state().omega_BN_B + wheels.h_wheels_B();
  EXPECT_LT(total_B.norm(), 1e-13);
  const Eigen::AngleAxisd turned(vi.state().q_BN);
  EXPECT_NEAR(turned.angle() * turned.axis().x(), -0.25, 1e-6);
}

}  // namespace
}  // namespace qvsim::physics
