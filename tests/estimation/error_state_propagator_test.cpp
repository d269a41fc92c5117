#include "estimation/error_state_propagator.hpp"

#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "estimation/rk4_propagator.hpp"

namespace qvsim::estimation {
namespace {

TEST(SubstepCount, CoversTheIntervalWithStepsNoLongerThanHmax) {
  EXPECT_EQ(substep_count(0.1, 0.1), 1);
  EXPECT_EQ(substep_count(0.5, 0.1), 5);   // 0.5/0.1 is 5 in floating point, must not become 6
  EXPECT_EQ(substep_count(0.3, 0.1), 3);   // 0.3/0.1 = 2.9999999999999996
  EXPECT_EQ(substep_count(0.7, 0.1), 7);
  EXPECT_EQ(substep_count(20.0, 0.1), 200);
  EXPECT_EQ(substep_count(0.35, 0.1), 4);
  EXPECT_EQ(substep_count(1e-3, 0.1), 1);
  EXPECT_EQ(substep_count(1000.0, std::numeric_limits<double>::infinity()), 1);
  for (double dt : {0.05, 0.33, 1.7, 7.3}) {
    const int n = substep_count(dt, 0.1);
    EXPECT_LE(dt / n, 0.1 * (1.0 + 1e-9));
    EXPECT_GT(dt / (n - 1 > 0 ? n - 1 : 1), n > 1 ? 0.1 : 0.0);
  }
  EXPECT_THROW(substep_count(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(substep_count(1.0, 0.0), std::invalid_argument);
}

TEST(ErrorStatePropagator, TorqueFreePropagatorsTakeOnlyZeroKnownInputs) {
  // The default propagate_known(): zero inputs are propagate() (same bits), anything else is
  // refused with a reason instead of being silently ignored.
  Rk4Propagator prop(TorqueFreeModel(Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal()),
                     Rk4PropagatorOptions{0.1, Rk4Transition::variational});
  const physics::Quat q = physics::normalized(physics::quat_from_xyzw(0.1, 0.2, 0.3, 0.9));
  const Eigen::Vector3d w(0.07, -0.09, 0.1);
  const Prediction a = prop.propagate(q, w, 1.3);
  const Prediction b = prop.propagate_known(q, w, 1.3, KnownInputs{});
  EXPECT_EQ(a.q_BN.coeffs(), b.q_BN.coeffs());
  EXPECT_EQ(a.omega_BN_B, b.omega_BN_B);
  EXPECT_EQ(a.Phi, b.Phi);
  KnownInputs torque;
  torque.tau_ext_B.x() = 1e-3;
  EXPECT_THROW(prop.propagate_known(q, w, 1.3, torque), std::invalid_argument);
  KnownInputs wheels;
  wheels.h_wheels_B.z() = 0.1;
  EXPECT_THROW(prop.propagate_known(q, w, 1.3, wheels), std::invalid_argument);
  KnownInputs nan;
  nan.h_wheels_rate_B.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(prop.propagate_known(q, w, 1.3, nan), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::estimation
