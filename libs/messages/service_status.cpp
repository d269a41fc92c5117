#include "messages/service_status.hpp"

#include <array>

#include "messages/checks.hpp"

namespace qvsim::messages {

bool is_known(ServiceMode mode) {
  return static_cast<std::uint32_t>(mode) <= static_cast<std::uint32_t>(ServiceMode::failed);
}

const char* mode_name(ServiceMode mode) {
  static constexpr std::array names{"starting", "running", "degraded", "safe", "stopping", "failed"};
  static_assert(names.size() == static_cast<std::size_t>(ServiceMode::failed) + 1);
  return is_known(mode) ? names[static_cast<std::size_t>(mode)] : nullptr;
}

Verdict validate(const ServiceStatus& s, const ValidationLimits& limits) {
  const Verdict v = checks::first_failure(
      validate(s.header, limits), is_known(s.mode) ? Verdict::pass() : Verdict::fail(Reason::unknown_code, "mode"),
      checks::in_range(s.tick_jitter_rms_s, 0.0, limits.max_jitter_s, "tick_jitter_rms_s"),
      checks::in_range(s.tick_jitter_max_s, 0.0, limits.max_jitter_s, "tick_jitter_max_s"));
  if (!v.ok()) {
    return v;
  }
  if (s.tick_jitter_rms_s > s.tick_jitter_max_s) {
    return Verdict::fail(Reason::inconsistent, "tick_jitter_rms_s");
  }
  return Verdict::pass();
}

}  // namespace qvsim::messages
