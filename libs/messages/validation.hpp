#pragma once
// What every topic validator returns (docs/design/architecture.md, "Errors and bad input"): the
// bus hands a service only samples whose validator said ok, and counts the rest per topic and Reason.
//
// A verdict names the first failed check: a reason (a small closed set, so counters are a fixed
// array) and the field it concerns (a static string, so validating never allocates).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace qvsim::messages {

enum class Reason : std::uint8_t {
  ok,
  bad_header,           ///< seq 0, empty or over-long source
  bad_timestamp,        ///< sim time negative, non-finite or absurd; wall clock unset or absurd
  non_finite,           ///< NaN or ±Inf in a numeric field
  not_unit_quaternion,  ///< | |q| − 1 | above the tolerance
  out_of_range,         ///< a magnitude outside the sane range (ValidationLimits)
  bad_covariance,       ///< not symmetric, non-positive variance or |correlation| > 1
  unknown_code,         ///< a mode, kind or severity number that is not defined
  bad_text,             ///< empty where required, too long, or containing control characters
  bad_size,             ///< a sequence with a length the type does not allow
  inconsistent,         ///< fields that contradict each other
  malformed,            ///< the transport could not decode the sample (set by the bus backends)
};
inline constexpr std::size_t kReasonCount = static_cast<std::size_t>(Reason::malformed) + 1;

/// "ok", "bad_header", ... (the enumerator's name).
std::string_view reason_name(Reason reason);

struct Verdict final {
  Reason reason = Reason::ok;
  std::string_view field;  ///< the offending field ("" when ok); points to static storage

  bool ok() const { return reason == Reason::ok; }
  static Verdict pass() { return {}; }
  static Verdict fail(Reason r, std::string_view f) { return {r, f}; }
};

/// Per-reason counters, indexed by Reason.
using ReasonCounts = std::array<std::uint64_t, kReasonCount>;

/// The "sane magnitude" bounds. Generous on purpose: they catch garbage (a corrupted or
/// uninitialised sample), not an unusual but physical scenario.
struct ValidationLimits final {
  double max_rate_rad_s = 20.0;       ///< |ω| of body, damper, gyro (≈ 1150 deg/s)
  double max_momentum_N_m_s = 1.0e4;  ///< wheel and total momentum
  double max_torque_N_m = 1.0e3;      ///< body and per-wheel torque
  double max_energy_J = 1.0e8;
  double max_sim_time_s = 1.0e9;  ///< ≈ 32 years of simulated time
  double quaternion_norm_tolerance = 1.0e-6;
  /// |b| ≤ ratio · (|r| + σ): a vector sensor sees a rotated reference plus noise and bias.
  double max_vector_ratio = 10.0;
  double max_jitter_s = 3600.0;
  std::int64_t min_wall_time_ns = 946'684'800'000'000'000;    ///< 2000-01-01T00:00:00Z
  std::int64_t max_wall_time_ns = 7'258'118'400'000'000'000;  ///< 2200-01-01T00:00:00Z
};

}  // namespace qvsim::messages
