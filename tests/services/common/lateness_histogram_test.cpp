// The bounded tick-lateness quantiles (services/common/lateness_histogram.hpp) against the exact
// nearest-rank quantiles of the same samples, computed here by sorting.
#include "common/lateness_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace qvsim::services {
namespace {

double exact_quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

TEST(LatenessHistogram, QuantilesWithinTheBinResolutionOfTheExactOnes) {
  // A heavy-tailed lateness: log-normal around 50 µs, plus 1 % of multi-millisecond stalls.
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> body(std::log(50e-6), 0.6);
  std::uniform_real_distribution<double> stall(2e-3, 8e-3);
  std::bernoulli_distribution stalled(0.01);
  LatenessHistogram h;
  std::vector<double> samples;
  for (int i = 0; i < 200000; ++i) {
    const double x = stalled(rng) ? stall(rng) : body(rng);
    samples.push_back(x);
    h.add(x);
  }
  const double tolerance = std::exp2(0.5 / LatenessHistogram::kBinsPerOctave);  // half a bin, as a factor
  for (const double q : {0.01, 0.5, 0.9, 0.99, 0.999}) {
    const double exact = exact_quantile(samples, q);
    EXPECT_LE(h.quantile(q), exact * tolerance) << "q = " << q;
    EXPECT_GE(h.quantile(q), exact / tolerance) << "q = " << q;
  }
  EXPECT_EQ(h.count(), samples.size());
  EXPECT_DOUBLE_EQ(h.max(), *std::max_element(samples.begin(), samples.end()));
  double sum_sq = 0.0;
  for (const double x : samples) {
    sum_sq += x * x;
  }
  EXPECT_NEAR(h.rms(), std::sqrt(sum_sq / static_cast<double>(samples.size())), 1e-12);
}

TEST(LatenessHistogram, NeverOutsideTheSamplesAndZeroWhenOnTime) {
  LatenessHistogram h;
  EXPECT_EQ(h.quantile(0.5), 0.0);
  h.add(3e-4);
  EXPECT_DOUBLE_EQ(h.quantile(0.0), 3e-4);  // one sample: every quantile is it, not its bin's centre
  EXPECT_DOUBLE_EQ(h.quantile(1.0), 3e-4);
  LatenessHistogram on_time;
  for (int i = 0; i < 100; ++i) {
    on_time.add(i < 98 ? 0.0 : 1e-3);
  }
  EXPECT_EQ(on_time.quantile(0.5), 0.0);
  EXPECT_LE(on_time.quantile(0.99), on_time.max());
  EXPECT_GE(on_time.quantile(0.99), 1e-3 / std::exp2(0.5 / LatenessHistogram::kBinsPerOctave));
}

TEST(LatenessHistogram, BadSamplesCountAsOnTimeAndHugeOnesLandInTheLastBin) {
  LatenessHistogram h;
  h.add(-1.0);
  h.add(std::nan(""));
  h.add(1e6);  // beyond the last bin's edge: clamped there, the max stays exact
  EXPECT_EQ(h.count(), 3u);
  EXPECT_EQ(h.quantile(0.5), 0.0);
  EXPECT_DOUBLE_EQ(h.max(), 1e6);
  EXPECT_GT(h.quantile(1.0), 100.0);
  EXPECT_LE(h.quantile(1.0), 1e6);
}

}  // namespace
}  // namespace qvsim::services
