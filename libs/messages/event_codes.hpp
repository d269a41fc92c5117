#pragma once
// Event.code: what an event on qvsim/event is about, beyond its kind (event.hpp), so a consumer
// can tell "the run is over" or "the estimator was restarted" from any other event without
// parsing its text. One table for every publisher: the services (1–8), the launcher's fault
// supervision (100–107) and the services' fault shims (110–113). The numbers are on the wire and
// in recordings: a code keeps its number for good.
#include <cstdint>

namespace qvsim::messages {

enum class EventCode : std::uint32_t {
  none = 0,

  // The services.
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
  /// kind error, from dynamics: a state failed its hostile-number checks (physics/result_guard.hpp,
  /// or the truth sample's bounds): it is not published, the run stops, last good state kept.
  state_refused = 8,

  // The launcher's fault supervision (launch/fault_injector.hpp).
  injected = 100,   ///< kind fault
  restarted = 101,  ///< kind resumed: a new process of the service
  resumed = 102,    ///< kind resumed: SIGCONT after a pause
  detected = 103,   ///< kind fault: the first sign of the fault
  recovered = 104,  ///< kind resumed: streams (and estimate) back to normal
  gave_up = 105,    ///< kind error: the restart policy's max_restarts reached
  skipped = 106,    ///< kind info: a fault that cannot apply to this run (no deployment, ...)
  healed = 107,     ///< kind resumed: a network fault's rules removed

  // A service's publish-path fault shim (services/common/fault_listener.hpp).
  shim_armed = 110,    ///< a topic fault set (it acts from its start tick)
  shim_active = 111,   ///< the first sample it acted on
  shim_ended = 112,    ///< cleared or past its window
  shim_refused = 113,  ///< addressed to this service, but not applicable (topic not published here)
};

constexpr std::uint32_t code_value(EventCode code) { return static_cast<std::uint32_t>(code); }

}  // namespace qvsim::messages
