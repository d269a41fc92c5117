// Seconds ↔ ticks (core/tick_grid.hpp): the nearest tick of a time on the grid, including
// quotients that are not exact in binary; the refusal of a time between ticks, negative, not
// finite or beyond 2^53 ticks; and t_k = k·h back to the same tick.
#include "core/tick_grid.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace qvsim::core {
namespace {

TEST(TickGrid, ATimeOnTheGridIsItsNearestTickEvenWhenTheQuotientIsInexact) {
  ASSERT_LT(2.3 / 0.01, 230.0);  // 229.99999999999997: truncation would say 229
  EXPECT_EQ(ticks_per(2.3, 0.01), 230u);
  ASSERT_LT(0.7 / 0.1, 7.0);  // 6.999999999999999
  EXPECT_EQ(ticks_per(0.7, 0.1), 7u);
  EXPECT_EQ(ticks_per(0.0, 0.01), 0u);
  EXPECT_EQ(ticks_per(300.0, 0.01), 30000u);
  EXPECT_EQ(grid_ticks(2.3, 0.01), 230u);
  EXPECT_EQ(grid_ticks(0.7, 0.1), 7u);
  EXPECT_EQ(grid_ticks(0.0, 0.01), 0u);
  EXPECT_EQ(grid_ticks(18.9, 0.01), 1890u);
}

TEST(TickGrid, HalvesRoundAwayFromZero) {
  EXPECT_EQ(ticks_per(0.035, 0.01), 4u);  // 3.5000000000000004
  EXPECT_EQ(ticks_per(0.5, 1.0), 1u);
  EXPECT_EQ(ticks_per(2.5, 1.0), 3u);  // not to even
  EXPECT_EQ(ticks_per(0.49, 1.0), 0u);
}

TEST(TickGrid, ATimeBetweenTicksNamesNoTick) {
  EXPECT_FALSE(grid_ticks(0.015, 0.01).has_value());
  EXPECT_FALSE(grid_ticks(1.01, 0.02).has_value());
  EXPECT_FALSE(grid_ticks(0.005, 0.01).has_value());
  // The tolerance is relative, 1e-9 of the count, far below one tick at any count.
  EXPECT_EQ(grid_ticks(1000.0 + 1e-8, 0.01), 100000u);  // 1e-6 ticks off in 1e5
  EXPECT_FALSE(grid_ticks(1000.0 + 1e-5, 0.01).has_value());  // 1e-3 ticks off
  EXPECT_FALSE(grid_ticks(1e-12, 0.01).has_value());  // no tolerance around tick 0
}

TEST(TickGrid, NegativeNonFiniteAndTooFarTimesNameNoTick) {
  EXPECT_FALSE(grid_ticks(-0.01, 0.01).has_value());
  EXPECT_FALSE(grid_ticks(std::numeric_limits<double>::quiet_NaN(), 0.01).has_value());
  EXPECT_FALSE(grid_ticks(std::numeric_limits<double>::infinity(), 0.01).has_value());
  EXPECT_FALSE(grid_ticks(1.0, 0.0).has_value());  // infinitely many ticks
  EXPECT_EQ(grid_ticks(std::ldexp(1.0, 53), 1.0), kMaxGridTicks);
  EXPECT_FALSE(grid_ticks(std::ldexp(1.0, 54), 1.0).has_value());
}

TEST(TickGrid, TheTimeOfATickGoesBackToThatTick) {
  for (const double h : {0.01, 0.02, 0.1, 0.001, 1.0 / 3.0}) {
    for (const std::uint64_t k : {0ULL, 1ULL, 3ULL, 29ULL, 1000ULL, 123457ULL, 30000000ULL}) {
      EXPECT_EQ(tick_time(k, h), static_cast<double>(k) * h);
      EXPECT_EQ(ticks_per(tick_time(k, h), h), k) << h << " " << k;
      EXPECT_EQ(grid_ticks(tick_time(k, h), h), k) << h << " " << k;
    }
  }
}

}  // namespace
}  // namespace qvsim::core
