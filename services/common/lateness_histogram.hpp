#pragma once
// Quantiles of the dynamics' tick lateness over a run of any length in constant memory (the
// samples themselves grew by 8 bytes a tick: +6 MB, +28 % RSS over a 3 h sim soak at 100 Hz).
//
// Lateness x ≥ 0 (seconds; a negative or non-finite sample counts as 0) goes into log-spaced
// bins: bin 0 holds [0, kFloor_s); bin b ≥ 1 holds [kFloor_s·2^((b−1)/k), kFloor_s·2^(b/k)) with
// k = kBinsPerOctave; the last bin also takes everything above. quantile(q) finds the bin of
// the rank ⌈q·n⌉ (the nearest-rank definition, as the exact quantile of the samples) and returns
// its geometric centre (bin 0: the mean of its samples, so on-time ticks give 0), clamped to the smallest and largest sample seen:
// within a factor 2^(1/2k) ≈ 1.022 of the exact nearest-rank quantile above the floor, and
// within kFloor_s below it.
#include <array>
#include <cstdint>

namespace qvsim::services {

class LatenessHistogram final {
 public:
  static constexpr double kFloor_s = 1e-6;      ///< finer than any timer on this machine
  static constexpr int kBinsPerOctave = 16;
  static constexpr int kOctaves = 27;           ///< up to 1e-6 · 2^27 ≈ 134 s
  static constexpr int kBins = 1 + kOctaves * kBinsPerOctave;

  void add(double late_s);
  std::uint64_t count() const { return count_; }
  /// 0 when empty; q in [0, 1].
  double quantile(double q) const;
  double rms() const;
  double max() const { return max_s_; }

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  double sum_sq_ = 0.0;
  double below_floor_sum_s_ = 0.0;  // of the samples in bin 0
  double min_s_ = 0.0;
  double max_s_ = 0.0;
};

}  // namespace qvsim::services
