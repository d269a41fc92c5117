#include "messages/header.hpp"

#include <cmath>

#include "messages/checks.hpp"

namespace qvsim::messages {

Verdict validate(const Header& header, const ValidationLimits& limits) {
  if (header.seq == 0) {
    return Verdict::fail(Reason::bad_header, "header.seq");
  }
  if (!checks::text(header.source, kMaxSourceChars, true, "header.source").ok()) {
    return Verdict::fail(Reason::bad_header, "header.source");
  }
  if (!std::isfinite(header.sim_time_s) || header.sim_time_s < 0.0 || header.sim_time_s > limits.max_sim_time_s) {
    return Verdict::fail(Reason::bad_timestamp, "header.sim_time_s");
  }
  if (header.wall_time_ns < limits.min_wall_time_ns || header.wall_time_ns > limits.max_wall_time_ns) {
    return Verdict::fail(Reason::bad_timestamp, "header.wall_time_ns");
  }
  return Verdict::pass();
}

}  // namespace qvsim::messages
