#include "common/run_events.hpp"

#include <utility>

namespace qvsim::services {

messages::Event make_event(messages::EventKind kind, messages::Severity severity, EventCode code, std::string text,
                           std::uint64_t tick, double sim_time_s) {
  messages::Event e;
  e.header.tick = tick;
  e.header.sim_time_s = sim_time_s;
  e.kind = kind;
  e.severity = severity;
  e.code = static_cast<std::uint32_t>(code);
  if (text.size() > messages::kMaxEventTextChars) {
    text.resize(messages::kMaxEventTextChars);  // the validator would refuse the whole event
  }
  e.text = std::move(text);
  return e;
}

messages::Event make_mode_change(messages::ServiceMode old_mode, messages::ServiceMode new_mode, std::string text,
                                 std::uint64_t tick, double sim_time_s) {
  messages::Event e = make_event(messages::EventKind::mode_change, messages::Severity::info, EventCode::mode_change,
                                 std::move(text), tick, sim_time_s);
  e.old_mode = old_mode;
  e.new_mode = new_mode;
  return e;
}

bool is_run_complete(const messages::Event& event) {
  return event.kind == messages::EventKind::info && event.code == static_cast<std::uint32_t>(EventCode::run_complete);
}

}  // namespace qvsim::services
