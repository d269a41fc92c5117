#include "messages/fault_command.hpp"

#include <limits>

#include "messages/checks.hpp"

namespace qvsim::messages {

bool is_known(FaultKind kind) {
  return static_cast<std::uint32_t>(kind) <= static_cast<std::uint32_t>(FaultKind::partition);
}

const char* fault_kind_name(FaultKind kind) {
  switch (kind) {
    case FaultKind::clear: return "clear";
    case FaultKind::drop: return "drop";
    case FaultKind::delay: return "delay";
    case FaultKind::duplicate: return "duplicate";
    case FaultKind::reorder: return "reorder";
    case FaultKind::kill: return "kill";
    case FaultKind::pause: return "pause";
    case FaultKind::loss: return "loss";
    case FaultKind::partition: return "partition";
  }
  return "unknown";
}

bool is_topic_fault(FaultKind kind) {
  return kind == FaultKind::drop || kind == FaultKind::delay || kind == FaultKind::duplicate ||
         kind == FaultKind::reorder;
}

bool is_network_fault(FaultKind kind) { return kind == FaultKind::loss || kind == FaultKind::partition; }

Verdict validate(const FaultCommand& f, const ValidationLimits& limits) {
  const Verdict v = checks::first_failure(
      validate(f.header, limits), is_known(f.kind) ? Verdict::pass() : Verdict::fail(Reason::unknown_code, "kind"),
      checks::text(f.target, kMaxTargetChars, true, "target"), checks::text(f.topic, kMaxTopicChars, false, "topic"));
  if (!v.ok()) {
    return v;
  }
  if (is_topic_fault(f.kind) && f.topic.empty()) {
    return Verdict::fail(Reason::bad_text, "topic");
  }
  constexpr double kMax = std::numeric_limits<double>::max();
  switch (f.kind) {
    case FaultKind::drop:
    case FaultKind::duplicate:
    case FaultKind::reorder:
    case FaultKind::loss:
      return checks::in_range(f.magnitude, 0.0, 1.0, "magnitude");
    case FaultKind::delay:
      return checks::in_range(f.magnitude, 0.0, kMaxFaultDelay_s, "magnitude");
    case FaultKind::kill:
      return checks::in_range(f.magnitude, 0.0, kMax, "magnitude");
    case FaultKind::clear:
    case FaultKind::pause:
    case FaultKind::partition:
      break;
  }
  return checks::in_range(f.magnitude, -kMax, kMax, "magnitude");
}

}  // namespace qvsim::messages
