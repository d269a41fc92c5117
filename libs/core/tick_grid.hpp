#pragma once
// Seconds ↔ ticks, the one conversion (docs/services.md, "Lockstep"). Tick k of a run whose tick
// is h lies at t_k = k·h. Every period and time of a scenario becomes whole ticks through these
// functions (the loader checks each lies on the grid; core::TickSchedule holds the periods), so
// that no two places round differently.
//
//   ticks_per(t, h)   n = round(t/h), halves away from zero (std::llround): the nearest tick.
//                     For a time already on the grid (a period or fault time the loader checked,
//                     a stamp t_k): t/h then differs from n only by rounding error (0.3/0.01 is
//                     29.999999999999996 in doubles), and truncation would be off by one.
//   grid_ticks(t, h)  n if t is on the grid: 0 ≤ n ≤ kMaxGridTicks and |t/h − n| ≤ 1e-9·n (the
//                     error of a double quotient is ~1e-16·n; 1e-9 leaves room for a time typed
//                     in decimal and is still far below one tick); nullopt for a time between two
//                     ticks, negative, not finite or too far. For a time from outside (a file, an
//                     operator's flag) that must name one definite tick.
//   tick_time(k, h)   t_k = k·h, the same product everywhere, so that stamps compare exactly.
#include <cstdint>
#include <optional>

namespace qvsim::core {

/// Largest tick count grid_ticks accepts: 2^53, up to which every count is exact in a double.
inline constexpr std::uint64_t kMaxGridTicks = std::uint64_t{1} << 53;

/// The tick nearest `t_s` (t_s ≥ 0): for a time known to be on the grid.
std::uint64_t ticks_per(double t_s, double tick_s);

/// The tick `t_s` lies on, or nullopt if it lies on none (see above).
std::optional<std::uint64_t> grid_ticks(double t_s, double tick_s);

/// t_k = k·h.
inline double tick_time(std::uint64_t k, double tick_s) { return static_cast<double>(k) * tick_s; }

}  // namespace qvsim::core
