#pragma once
// The one supervision loop of a run, over its services however they run (service_runner.hpp:
// processes or threads). Every poll period it deals with the services that ended (the fault
// supervision restarts a service or lets go of one it killed; any other failure stops the run),
// lets the fault supervision step, watches SIGINT/SIGTERM, the time bound and the end of the run
// (once the dynamics has ended, the others get end_grace to end on their own), and once a second
// calls `progress` and samples every process. A stop asks every service to stop and waits
// stop_grace for each, then a process gets SIGKILL: the loop always ends.
#include <sys/types.h>
#include <signal.h>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "launch/fault_supervisor.hpp"
#include "launch/resource_usage.hpp"

namespace qvsim::launch {

struct SupervisionLimits final {
  std::optional<double> timeout_s;                     ///< --timeout: a stop after this wall time
  std::chrono::milliseconds end_grace{15'000};         ///< after the dynamics ended
  std::chrono::milliseconds stop_grace{10'000};        ///< after a stop request, per service
  std::chrono::milliseconds poll{100};
};

struct SupervisionHooks final {
  FaultSupervisor* faults = nullptr;        ///< null: no faults, no restarts (an in-process run)
  std::function<void()> progress;           ///< once a second (may be empty)
  ResourceMonitor* resources = nullptr;     ///< null: nothing sampled
  std::vector<std::pair<std::string, pid_t>> extra_pids;  ///< sampled too (the recorder, the launcher)
};

struct SupervisionResult final {
  bool stopped = false;         ///< by a signal or the time bound
  std::vector<int> exit_codes;  ///< per slot, of its last runner
};

/// Runs the loop until every slot has ended and no restart is pending. `signals`: the blocked set
/// it takes SIGINT/SIGTERM from.
SupervisionResult supervise(std::vector<ServiceSlot>& slots, const sigset_t& signals, const SupervisionLimits& limits,
                            const SupervisionHooks& hooks);

}  // namespace qvsim::launch
