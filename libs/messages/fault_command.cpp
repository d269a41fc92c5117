#include "messages/fault_command.hpp"

#include <limits>

#include "messages/checks.hpp"

namespace qvsim::messages {

bool is_known(FaultKind kind) {
  return static_cast<std::uint32_t>(kind) <= static_cast<std::uint32_t>(FaultKind::stop);
}

Verdict validate(const FaultCommand& f, const ValidationLimits& limits) {
  const Verdict v = checks::first_failure(
      validate(f.header, limits), is_known(f.kind) ? Verdict::pass() : Verdict::fail(Reason::unknown_code, "kind"),
      checks::text(f.target, kMaxTargetChars, true, "target"), checks::text(f.topic, kMaxTopicChars, false, "topic"));
  if (!v.ok()) {
    return v;
  }
  constexpr double kMax = std::numeric_limits<double>::max();
  switch (f.kind) {
    case FaultKind::drop:
    case FaultKind::corrupt:
      return checks::in_range(f.magnitude, 0.0, 1.0, "magnitude");
    case FaultKind::delay:
      return checks::in_range(f.magnitude, 0.0, kMax, "magnitude");
    case FaultKind::clear:
    case FaultKind::freeze:
    case FaultKind::bias:
    case FaultKind::stop:
      break;
  }
  return checks::in_range(f.magnitude, -kMax, kMax, "magnitude");
}

}  // namespace qvsim::messages
