#include "estimation/random_stream.hpp"

#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

namespace qvsim::estimation {
namespace {

TEST(RandomStream, SameSeedSameSequenceDifferentSeedOther) {
  RandomStream a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    differs = differs || x != c.normal();
  }
  EXPECT_TRUE(differs);
}

TEST(RandomStream, UniformIsTheTop53BitsOfMt19937_64) {
  // The engine is fully specified by the standard, so this pins the stream across libraries.
  std::mt19937_64 engine(7);
  RandomStream s(7);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(s.uniform(), static_cast<double>(engine() >> 11) / 9007199254740992.0);
  }
}

TEST(RandomStream, NormalMomentsMatchWithinSamplingError) {
  RandomStream s(2024);
  const int n = 400000;
  double m1 = 0.0, m2 = 0.0, m3 = 0.0, m4 = 0.0;
  int beyond_2sigma = 0;
  for (int i = 0; i < n; ++i) {
    const double x = s.normal();
    m1 += x;
    m2 += x * x;
    m3 += x * x * x;
    m4 += x * x * x * x;
    beyond_2sigma += std::abs(x) > 2.0 ? 1 : 0;
  }
  m1 /= n;
  m2 /= n;
  m3 /= n;
  m4 /= n;
  // Standard errors: mean 1/√n, variance √(2/n), skewness √(15/n), kurtosis √(96/n); 5 sigma bands.
  EXPECT_NEAR(m1, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(m2, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m3, 0.0, 5.0 * std::sqrt(15.0 / n));
  EXPECT_NEAR(m4, 3.0, 5.0 * std::sqrt(96.0 / n));
  // P(|x| > 2) = 0.0455003 for N(0, 1).
  const double p = 0.0455003;
  EXPECT_NEAR(static_cast<double>(beyond_2sigma) / n, p, 5.0 * std::sqrt(p * (1 - p) / n));
}

TEST(RandomStream, UniformStaysInHalfOpenUnitInterval) {
  RandomStream s(1);
  double sum = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = s.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / n, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / n));
}

TEST(RandomStream, DerivedSeedsAreDistinct) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    for (std::uint64_t stream = 0; stream < 10; ++stream) {
      seen.insert(derive_seed(seed, stream));
    }
  }
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_EQ(derive_seed(5, 2), derive_seed(5, 2));
}

}  // namespace
}  // namespace qvsim::estimation
