#include "estimation/error_state_propagator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace qvsim::estimation {

int substep_count(double dt_s, double h_max_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s) || !(h_max_s > 0.0)) {
    throw std::invalid_argument("substep_count: need finite dt > 0 and h_max > 0");
  }
  const double ratio = dt_s / h_max_s;
  return std::max(1, static_cast<int>(std::ceil(ratio * (1.0 - 1e-9))));
}

}  // namespace qvsim::estimation
