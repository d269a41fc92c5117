#include "messages/event.hpp"

#include <array>

#include "messages/checks.hpp"

namespace qvsim::messages {

bool is_known(EventKind kind) {
  return static_cast<std::uint32_t>(kind) <= static_cast<std::uint32_t>(EventKind::resumed);
}

bool is_known(Severity severity) {
  return static_cast<std::uint32_t>(severity) <= static_cast<std::uint32_t>(Severity::fatal);
}

const char* event_kind_name(EventKind kind) {
  static constexpr std::array names{"info", "mode_change", "fault", "error", "resumed"};
  static_assert(names.size() == static_cast<std::size_t>(EventKind::resumed) + 1);
  return is_known(kind) ? names[static_cast<std::size_t>(kind)] : nullptr;
}

const char* severity_name(Severity severity) {
  static constexpr std::array names{"info", "warning", "error", "fatal"};
  static_assert(names.size() == static_cast<std::size_t>(Severity::fatal) + 1);
  return is_known(severity) ? names[static_cast<std::size_t>(severity)] : nullptr;
}

Verdict validate(const Event& e, const ValidationLimits& limits) {
  const Verdict v = checks::first_failure(
      validate(e.header, limits), is_known(e.kind) ? Verdict::pass() : Verdict::fail(Reason::unknown_code, "kind"),
      is_known(e.severity) ? Verdict::pass() : Verdict::fail(Reason::unknown_code, "severity"),
      is_known(e.old_mode) ? Verdict::pass() : Verdict::fail(Reason::unknown_code, "old_mode"),
      is_known(e.new_mode) ? Verdict::pass() : Verdict::fail(Reason::unknown_code, "new_mode"),
      checks::text(e.text, kMaxEventTextChars, true, "text"));
  if (!v.ok()) {
    return v;
  }
  if (e.kind == EventKind::mode_change && e.old_mode == e.new_mode) {
    return Verdict::fail(Reason::inconsistent, "new_mode");
  }
  return Verdict::pass();
}

}  // namespace qvsim::messages
