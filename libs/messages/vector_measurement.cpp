#include "messages/vector_measurement.hpp"

#include <limits>

#include "messages/checks.hpp"

namespace qvsim::messages {

Verdict validate(const VectorMeasurement& m, const ValidationLimits& limits) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Verdict v = checks::first_failure(validate(m.header, limits), checks::bounded(m.r_N, kInf, "r_N"));
  if (!v.ok()) {
    return v;
  }
  const double r = m.r_N.norm();
  if (r == 0.0) {
    return Verdict::fail(Reason::out_of_range, "r_N");
  }
  return checks::first_failure(checks::in_range(m.sigma, 0.0, r, "sigma"),
                               checks::bounded(m.b_B, limits.max_vector_ratio * (r + m.sigma), "b_B"));
}

}  // namespace qvsim::messages
