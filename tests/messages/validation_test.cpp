// Reason names and the shared field checks the validators are built from.
#include "messages/validation.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "messages/checks.hpp"

namespace qvsim::messages {
namespace {

TEST(Validation, EveryReasonHasItsOwnName) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < kReasonCount; ++i) {
    names.insert(std::string(reason_name(static_cast<Reason>(i))));
  }
  EXPECT_EQ(names.size(), kReasonCount);
  EXPECT_EQ(reason_name(Reason::ok), "ok");
  EXPECT_EQ(reason_name(Reason::not_unit_quaternion), "not_unit_quaternion");
}

TEST(Validation, BoundedSeparatesNonFiniteFromTooLarge) {
  EXPECT_TRUE(checks::bounded(Eigen::Vector3d(3.0, 4.0, 0.0), 5.0, "v").ok());  // |v| = 5 exactly
  EXPECT_EQ(checks::bounded(Eigen::Vector3d(3.0, 4.0, 0.1), 5.0, "v").reason, Reason::out_of_range);
  const Verdict nan = checks::bounded(Eigen::Vector3d(std::nan(""), 0.0, 0.0), 5.0, "v");
  EXPECT_EQ(nan.reason, Reason::non_finite);
  EXPECT_EQ(nan.field, "v");
}

TEST(Validation, UnitQuaternionTolerance) {
  const physics::Quat unit = physics::quat_from_xyzw(0.0, 0.6, 0.0, 0.8);
  EXPECT_TRUE(checks::unit_quaternion(unit, 1e-6, "q").ok());
  EXPECT_TRUE(checks::unit_quaternion(physics::Quat(unit.coeffs() * (1.0 + 5e-7)), 1e-6, "q").ok());
  EXPECT_EQ(checks::unit_quaternion(physics::Quat(unit.coeffs() * (1.0 + 2e-6)), 1e-6, "q").reason,
            Reason::not_unit_quaternion);
  EXPECT_EQ(checks::unit_quaternion(physics::quat_from_xyzw(0.0, 0.0, 0.0, std::numeric_limits<double>::infinity()),
                                    1e-6, "q")
                .reason,
            Reason::non_finite);
}

TEST(Validation, TextRules) {
  EXPECT_TRUE(checks::text("tab\tand\nnewline", 32, true, "t").ok());
  EXPECT_TRUE(checks::text("", 32, false, "t").ok());
  EXPECT_EQ(checks::text("", 32, true, "t").reason, Reason::bad_text);
  EXPECT_EQ(checks::text(std::string(33, 'x'), 32, true, "t").reason, Reason::bad_text);
  EXPECT_TRUE(checks::text(std::string(32, 'x'), 32, true, "t").ok());
  EXPECT_EQ(checks::text(std::string("a\0b", 3), 32, true, "t").reason, Reason::bad_text);
  EXPECT_EQ(checks::text("del\x7f", 32, true, "t").reason, Reason::bad_text);
  EXPECT_TRUE(checks::text("\xc3\xa9t\xc3\xa9", 32, true, "t").ok());  // UTF-8 passes
}

TEST(Validation, FirstFailureWins) {
  const Verdict v = checks::first_failure(Verdict::pass(), Verdict::fail(Reason::bad_text, "a"),
                                          Verdict::fail(Reason::non_finite, "b"));
  EXPECT_EQ(v.reason, Reason::bad_text);
  EXPECT_EQ(v.field, "a");
  EXPECT_TRUE(checks::first_failure(Verdict::pass(), Verdict::pass()).ok());
}

}  // namespace
}  // namespace qvsim::messages
