#pragma once
// qvsim/event: mode changes, faults, errors (idl/qvsim.idl, Event).
#include <cstddef>
#include <cstdint>
#include <string>

#include "messages/header.hpp"
#include "messages/service_status.hpp"

namespace qvsim::messages {

/// Longest event text the wire type holds (IDL string<256>).
inline constexpr std::size_t kMaxEventTextChars = 256;

enum class EventKind : std::uint32_t { info = 0, mode_change = 1, fault = 2, error = 3, resumed = 4 };
enum class Severity : std::uint32_t { info = 0, warning = 1, error = 2, fatal = 3 };

bool is_known(EventKind kind);
bool is_known(Severity severity);
/// The enumerators' names ("mode_change", "warning"); nullptr for a value that is not known.
const char* event_kind_name(EventKind kind);
const char* severity_name(Severity severity);

struct Event final {
  Header header;
  EventKind kind = EventKind::info;
  Severity severity = Severity::info;
  std::uint32_t code = 0;                        ///< kind-specific detail code
  ServiceMode old_mode = ServiceMode::starting;  ///< mode changes only
  ServiceMode new_mode = ServiceMode::starting;  ///< mode changes only
  std::string text;                              ///< 1..256 characters
};

/// Header; known kind, severity and modes (unknown_code); text non-empty, ≤ 256 characters,
/// no control characters but tab/newline (bad_text); a mode change must change the mode
/// (inconsistent).
Verdict validate(const Event& e, const ValidationLimits& limits = {});

}  // namespace qvsim::messages
