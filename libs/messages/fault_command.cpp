#include "messages/fault_command.hpp"

#include <limits>
#include <string>
#include <string_view>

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

namespace {

/// Which of FaultCommand's optional fields a kind reads (fault_command.hpp).
struct Reads final {
  bool topic = false;
  bool peer = false;
  bool probability = false;
  bool delay = false;
  bool restart = false;
};

Reads reads(FaultKind kind) {
  switch (kind) {
    case FaultKind::drop:
    case FaultKind::duplicate:
    case FaultKind::reorder: return {.topic = true, .probability = true};
    case FaultKind::delay: return {.topic = true, .delay = true};
    case FaultKind::clear: return {.topic = true};
    case FaultKind::loss: return {.peer = true, .probability = true};
    case FaultKind::kill: return {.restart = true};
    case FaultKind::pause:
    case FaultKind::partition: break;
  }
  return {};
}

/// In [lo, hi] when the kind reads the field; exactly 0 when it does not (finite first, either way).
Verdict number(double x, bool read, double lo, double hi, std::string_view field) {
  return read ? checks::in_range(x, lo, hi, field) : checks::in_range(x, 0.0, 0.0, field);
}

Verdict unused_text(const std::string& s, bool read, std::string_view field) {
  return read || s.empty() ? Verdict::pass() : Verdict::fail(Reason::bad_text, field);
}

}  // namespace

Verdict validate(const FaultCommand& f, const ValidationLimits& limits) {
  const Verdict v = checks::first_failure(
      validate(f.header, limits), is_known(f.kind) ? Verdict::pass() : Verdict::fail(Reason::unknown_code, "kind"),
      checks::text(f.target, kMaxTargetChars, true, "target"), checks::text(f.topic, kMaxTopicChars, false, "topic"),
      checks::text(f.peer, kMaxTargetChars, false, "peer"));
  if (!v.ok()) {
    return v;
  }
  const Reads r = reads(f.kind);
  if (is_topic_fault(f.kind) && f.topic.empty()) {
    return Verdict::fail(Reason::bad_text, "topic");
  }
  if (f.kind == FaultKind::loss && f.peer.empty()) {
    return Verdict::fail(Reason::bad_text, "peer");
  }
  return checks::first_failure(unused_text(f.topic, r.topic, "topic"), unused_text(f.peer, r.peer, "peer"),
                               number(f.probability, r.probability, 0.0, 1.0, "probability"),
                               number(f.delay_s, r.delay, 0.0, kMaxFaultDelay_s, "delay_s"),
                               number(f.restart_after_s, r.restart, 0.0, std::numeric_limits<double>::max(),
                                      "restart_after_s"));
}

}  // namespace qvsim::messages
