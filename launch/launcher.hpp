#pragma once
// The launcher of a simulation run (docs/services.md): the four services, each as its own process
// (one DDS vendor per service) or all in this process on the in-process bus (one thread each),
// with the recorder, the run monitor, the scenario's faults and the restart policy.
//
// It writes DIR/scenario.yaml (the file as given, with the run's overrides named on its first
// line) and passes the overrides (--duration; its monitor and recorder as readers) to every
// service as flags (core::ScenarioOverrides); streams the services' logs with a
// "[name] " prefix; prints progress about once a second of wall clock (sim time, real-time factor
// = sim time / wall time, pointing and estimate errors from its own bus reader, run_monitor.hpp);
// on SIGINT/SIGTERM stops every service (SIGINT, then SIGKILL after a grace period); and at the
// end combines the services' DIR/<name>.json with its own figures into DIR/summary.json.
#include "launch/launch_options.hpp"

namespace qvsim::launch {

enum class LaunchStatus {
  complete,      ///< every service exited 0 and the run reached its last tick
  not_complete,  ///< a service failed or was killed, or the run was stopped or timed out
  bad_input,     ///< the scenario (or a setting that depends on it) was refused; nothing ran
  failed,        ///< the launcher could not set the run up (output folder, bus, namespace)
};

/// Runs the scenario as `options` ask. Blocks SIGINT/SIGTERM in the calling thread (and in every
/// thread it creates) and reads them itself: call it before the process makes other threads.
LaunchStatus run_scenario(const LaunchOptions& options);

}  // namespace qvsim::launch
