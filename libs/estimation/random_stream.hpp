#pragma once
// Seeded, portable random numbers for the sensor models and the Monte Carlo runs.
//
// std::normal_distribution and std::uniform_real_distribution are implementation-defined, so two
// standard libraries give two different noise sequences from the same seed. Here the bits come
// from std::mt19937_64 (fully specified by the standard) and the transforms are our own:
//   uniform  u = (x >> 11) · 2⁻⁵³ ∈ [0, 1)                      (53 random mantissa bits)
//   normal   Marsaglia's polar method: (a, b) uniform in the unit disc without 0,
//            s = a² + b², z₁ = a √(−2 ln s / s), z₂ = b √(−2 ln s / s)   (z₂ is cached)
// Every stream takes its seed from the caller; derive_seed() splits one user seed into
// independent streams (SplitMix64 finaliser, so nearby seeds give unrelated streams).
#include <cstdint>
#include <random>

#include <Eigen/Core>

namespace qvsim::estimation {

/// A seed for sub-stream `stream` of the user seed `seed`.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

class RandomStream final {
 public:
  explicit RandomStream(std::uint64_t seed);

  /// Uniform on [0, 1).
  double uniform();
  /// Standard normal N(0, 1).
  double normal();
  /// Three independent N(0, 1) draws.
  Eigen::Vector3d normal3();

 private:
  std::mt19937_64 engine_;
  double cached_ = 0.0;
  bool has_cached_ = false;
};

}  // namespace qvsim::estimation
