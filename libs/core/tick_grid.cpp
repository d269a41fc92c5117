#include "core/tick_grid.hpp"

#include <cmath>

namespace qvsim::core {

std::uint64_t ticks_per(double t_s, double tick_s) { return static_cast<std::uint64_t>(std::llround(t_s / tick_s)); }

std::optional<std::uint64_t> grid_ticks(double t_s, double tick_s) {
  const double ratio = t_s / tick_s;
  const double whole = std::round(ratio);
  // Written so that NaN fails every test: !(x <= y) rather than x > y.
  if (!(whole >= 0.0) || !(whole <= static_cast<double>(kMaxGridTicks)) || !(std::abs(ratio - whole) <= 1e-9 * whole)) {
    return std::nullopt;
  }
  return static_cast<std::uint64_t>(whole);
}

}  // namespace qvsim::core
