#include "common/lateness_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace qvsim::services {

void LatenessHistogram::add(double late_s) {
  const double x = std::isfinite(late_s) && late_s > 0.0 ? late_s : 0.0;
  int bin = 0;
  if (x >= kFloor_s) {
    bin = 1 + static_cast<int>(std::floor(std::log2(x / kFloor_s) * kBinsPerOctave));
    bin = std::clamp(bin, 1, kBins - 1);
  }
  ++bins_[static_cast<std::size_t>(bin)];
  if (bin == 0) {
    below_floor_sum_s_ += x;
  }
  min_s_ = count_ == 0 ? x : std::min(min_s_, x);
  max_s_ = std::max(max_s_, x);
  ++count_;
  sum_sq_ += x * x;
}

double LatenessHistogram::quantile(double q) const {
  if (count_ == 0) {
    return 0.0;
  }
  const auto rank = std::clamp<std::uint64_t>(
      static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_))), 1, count_);
  std::uint64_t below = 0;
  int bin = 0;
  for (; bin < kBins - 1 && below + bins_[static_cast<std::size_t>(bin)] < rank; ++bin) {
    below += bins_[static_cast<std::size_t>(bin)];
  }
  const double centre = bin == 0 ? below_floor_sum_s_ / static_cast<double>(bins_[0])
                                 : kFloor_s * std::exp2((static_cast<double>(bin) - 0.5) / kBinsPerOctave);
  return std::clamp(centre, min_s_, max_s_);
}

double LatenessHistogram::rms() const {
  return count_ == 0 ? 0.0 : std::sqrt(sum_sq_ / static_cast<double>(count_));
}

}  // namespace qvsim::services
