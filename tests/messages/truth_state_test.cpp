#include "messages/truth_state.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace qvsim::messages {
namespace {

TruthState good() {
  TruthState s;
  s.header = {1, 10, 1.0, 1'767'225'600'000'000'000, "dynamics"};
  s.q_BN = physics::normalized(physics::quat_from_xyzw(0.1, -0.2, 0.3, 0.9));
  s.omega_BN_B = {0.0698, -0.0873, 0.1047};  // (4, -5, 6) deg/s
  s.h_wheels_B = {0.01, 0.0, -0.02};
  s.has_damper = true;
  s.omega_DN_B = {0.05, 0.05, 0.05};
  s.energy_J = 0.02;
  s.H_N = {0.1, 0.2, 0.3};
  s.newton_iterations = 3;
  return s;
}

TEST(TruthState, AcceptsAPhysicalState) {
  EXPECT_TRUE(validate(good()).ok());
  TruthState no_damper = good();
  no_damper.has_damper = false;
  no_damper.omega_DN_B.setZero();
  EXPECT_TRUE(validate(no_damper).ok());
}

TEST(TruthState, RejectsEachDefectWithItsReasonAndField) {
  const ValidationLimits limits;
  struct Case {
    void (*mutate)(TruthState&);
    Reason reason;
    const char* field;
  };
  const Case cases[] = {
      {[](TruthState& s) { s.header.seq = 0; }, Reason::bad_header, "header.seq"},
      {[](TruthState& s) { s.q_BN.coeffs() *= 1.001; }, Reason::not_unit_quaternion, "q_BN"},
      {[](TruthState& s) { s.q_BN.w() = std::nan(""); }, Reason::non_finite, "q_BN"},
      {[](TruthState& s) { s.omega_BN_B.x() = std::numeric_limits<double>::infinity(); }, Reason::non_finite,
       "omega_BN_B"},
      {[](TruthState& s) {
         s.omega_BN_B = {0.0, 25.0, 0.0};
       },
       Reason::out_of_range, "omega_BN_B"},
      {[](TruthState& s) {
         s.h_wheels_B = {2e4, 0.0, 0.0};
       },
       Reason::out_of_range, "h_wheels_B"},
      {[](TruthState& s) {
         s.omega_DN_B = {0.0, 0.0, -21.0};
       },
       Reason::out_of_range, "omega_DN_B"},
      {[](TruthState& s) { s.energy_J = -1e-12; }, Reason::out_of_range, "energy_J"},
      {[](TruthState& s) { s.energy_J = std::nan(""); }, Reason::non_finite, "energy_J"},
      {[](TruthState& s) {
         s.H_N = {0.0, 1e5, 0.0};
       },
       Reason::out_of_range, "H_N"},
      {[](TruthState& s) { s.has_damper = false; }, Reason::inconsistent, "omega_DN_B"},
  };
  for (const Case& c : cases) {
    TruthState s = good();
    c.mutate(s);
    const Verdict v = validate(s, limits);
    EXPECT_EQ(v.reason, c.reason) << c.field;
    EXPECT_EQ(v.field, c.field);
  }
}

TEST(TruthState, LimitsComeFromTheCaller) {
  TruthState s = good();
  s.omega_BN_B = {0.0, 0.0, 1.0};
  ValidationLimits tight;
  tight.max_rate_rad_s = 0.5;
  EXPECT_EQ(validate(s, tight).reason, Reason::out_of_range);
  EXPECT_TRUE(validate(s).ok());
}

}  // namespace
}  // namespace qvsim::messages
