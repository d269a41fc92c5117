#include "estimation/error_state_propagator.hpp"

#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace qvsim::estimation
