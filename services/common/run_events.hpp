#pragma once
// The events qvsim's services publish on qvsim/event (their codes: messages/event_codes.hpp).
#include <cstdint>
#include <string>

#include "messages/event.hpp"
#include "messages/event_codes.hpp"

namespace qvsim::services {

using messages::EventCode;  // messages/event_codes.hpp: the one table of Event.code

/// An event stamped with tick k and sim time t (the Writer stamps seq, source and wall clock).
messages::Event make_event(messages::EventKind kind, messages::Severity severity, EventCode code, std::string text,
                           std::uint64_t tick, double sim_time_s);

/// A mode change; old_mode must differ from new_mode (the validator rejects it otherwise).
messages::Event make_mode_change(messages::ServiceMode old_mode, messages::ServiceMode new_mode, std::string text,
                                 std::uint64_t tick, double sim_time_s);

/// True for the dynamics service's end-of-run event.
bool is_run_complete(const messages::Event& event);

}  // namespace qvsim::services
