#include "messages/gyro_measurement.hpp"

#include "messages/checks.hpp"

namespace qvsim::messages {

Verdict validate(const GyroMeasurement& m, const ValidationLimits& limits) {
  return checks::first_failure(validate(m.header, limits),
                               checks::bounded(m.omega_m_B, limits.max_rate_rad_s, "omega_m_B"),
                               checks::in_range(m.sigma_v, 0.0, limits.max_rate_rad_s, "sigma_v"),
                               checks::in_range(m.sigma_u, 0.0, limits.max_rate_rad_s, "sigma_u"));
}

}  // namespace qvsim::messages
