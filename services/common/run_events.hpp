#pragma once
// The events qvsim's services publish on qvsim/event, with the Event.code values they use, so a
// consumer can tell "the run is over" from any other info event without parsing text.
#include <cstdint>
#include <string>

#include "messages/event.hpp"

namespace qvsim::services {

/// Event.code of qvsim's service events (Event.kind gives the class).
enum class EventCode : std::uint32_t {
  none = 0,
  run_complete = 1,       ///< kind info, from dynamics after its last tick: every service ends its run
  integration_error = 2,  ///< kind error: the integrator failed; the run stops, last good state kept
  lockstep_timeout = 3,   ///< kind error: a lockstep wait passed its wall-clock bound; the run stops
  stale_input = 4,        ///< kind fault: an input went stale (command, estimate)
  mode_change = 5,        ///< kind mode_change: old_mode/new_mode say which
  /// kind info, from dynamics (lockstep): it stands at header.tick, before that tick's TruthState,
  /// until the launcher has injected the kills and pauses scheduled there (core::lockstep_fault_tick);
  /// repeated while it waits.
  fault_hold = 6,
  /// kind info, from the launcher: the dynamics may go on past the hold at header.tick.
  fault_release = 7,
};

/// An event stamped with tick k and sim time t (the Writer stamps seq, source and wall clock).
messages::Event make_event(messages::EventKind kind, messages::Severity severity, EventCode code, std::string text,
                           std::uint64_t tick, double sim_time_s);

/// A mode change; old_mode must differ from new_mode (the validator rejects it otherwise).
messages::Event make_mode_change(messages::ServiceMode old_mode, messages::ServiceMode new_mode, std::string text,
                                 std::uint64_t tick, double sim_time_s);

/// True for the dynamics service's end-of-run event.
bool is_run_complete(const messages::Event& event);

}  // namespace qvsim::services
