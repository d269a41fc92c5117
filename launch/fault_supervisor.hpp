#pragma once
// Fault injection and restart supervision for `qvsim run` with service processes: the one place
// where the three parts meet the run's processes, bus and network.
//
//   restart_policy.hpp   when and how a service that ended (a crash, a fault's kill) is restarted:
//                        the scenario's `supervision:` (backoff, doubling up to a bound, at most
//                        max_restarts), a kill's restart_after_s, --resume and --rejoin-tick;
//   fault_injector.hpp   the scenario's `faults:` and the launcher kinds of qvsim/fault (`qvsim
//                        fault`: kill, pause, loss, partition, clear) turned into actions at the
//                        right tick or time, in a defined order: SIGKILL, SIGSTOP/SIGCONT,
//                        FaultCommands for the services' shims, nftables rules and their removal;
//   fault_metrics.hpp    what each fault did, from the monitor's series: detection, outage,
//                        recovery, reconvergence, σ, and the services' counters; summary.json
//                        "faults" (every figure is defined there).
// The supervisor owns the launcher's side of the bus for faults (it publishes the launcher's
// Events and the FaultCommands, reads qvsim/fault and the dynamics' lockstep fault holds), the
// nftables rules (net_faults.hpp) and the service slots' processes; at every poll of the launcher
// (step, every 100 ms of wall clock) it runs the injector, starts the restarts that are due and
// lets the metrics look.
//
// Lockstep: every service waits for the others, so simulation time stands still while one is
// down (the barrier). The scenario loader requires the lockstep bounds to exceed every fault's
// outage (sim_scenario.cpp), so a fault costs wall time only; the restarted service rejoins at
// the hold tick (--rejoin-tick) and takes none of its inputs' durable history before it
// (docs/services.md, "Faults in lockstep").
// Every injection, restart, resumption, detection and recovery is published as an Event on
// qvsim/event by the launcher (codes: messages::EventCode, fault_injector.hpp) and logged.
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "bus/bus.hpp"
#include "core/json_file.hpp"
#include "core/sim_scenario.hpp"
#include "launch/deployment.hpp"
#include "launch/fault_injector.hpp"
#include "launch/fault_metrics.hpp"
#include "launch/net_faults.hpp"
#include "launch/restart_policy.hpp"
#include "launch/run_monitor.hpp"
#include "launch/service_runner.hpp"

namespace qvsim::launch {

/// One service of the run: how it runs now (a process or a thread) and how to start it again.
struct ServiceSlot final {
  std::string name;
  /// resume: the dynamics continues from its checkpoint; rejoin_tick: a lockstep restart joins
  /// the run where the loop stands (--rejoin-tick). Empty for an in-process service (no restarts).
  std::function<std::unique_ptr<ServiceRunner>(bool resume, std::optional<std::uint64_t> rejoin_tick)> spawn;
  std::unique_ptr<ServiceRunner> runner;
  std::uint32_t restarts = 0;
  std::optional<int> last_exit_code;
  /// The CPU time of its ended processes, restarts included (none for a thread).
  std::optional<double> cpu_s;
};

class FaultSupervisor final {
 public:
  /// `bus` publishes the launcher's events and FaultCommands and reads qvsim/fault; `deployment`
  /// (may be null) is where network faults apply.
  FaultSupervisor(const core::SimScenario& scenario, const bus::Bus& bus, const RunMonitor& monitor,
                  const Deployment* deployment);
  ~FaultSupervisor();

  /// The process of `slot` exited with `code`. True: the supervision deals with it (restarted, or
  /// a fault's kill the run goes on without); false: the exit is final (the launcher's usual rules).
  bool on_exit(ServiceSlot& slot, int code, bool run_over);
  /// One poll: the injector's actions, due restarts, detection/recovery tracking.
  void step(std::vector<ServiceSlot>& slots, bool run_over);
  /// A restart or a resumption is pending (the run is not over for the service).
  bool pending(const ServiceSlot& slot) const;
  /// Removes every network fault still applied (also done by NetFaults' destructor).
  void heal_all();
  /// summary.json "faults", with the services' counters from their summaries.
  core::Json to_json(const ServiceReports& reports) const;

 private:
  class Sink;          // the injector's actions on the slots, the bus and nftables
  class Observations;  // the monitor as fault_metrics' ObservedRun

  void restart(ServiceSlot& slot, std::optional<std::size_t> fault);
  /// A launcher Event stamped with the wall clock of `at` (FaultSink::publish).
  void publish(messages::EventKind kind, messages::EventCode code, const std::string& text,
               FaultSink::Clock::time_point at);

  double tick_s_;
  const RunMonitor& monitor_;
  std::unique_ptr<Observations> observed_;
  RestartPolicy policy_;
  FaultInjector injector_;
  FaultMetrics metrics_;
  bus::Writer<messages::Event> event_out_;
  bus::Writer<messages::FaultCommand> fault_out_;
  std::mutex inbox_mutex_;
  std::vector<messages::FaultCommand> inbox_;  // launcher kinds from qvsim/fault
  std::set<std::uint64_t> holds_;  // ticks the dynamics stands at for lockstep faults (fault_hold)
  std::optional<NetFaults> net_;
  bus::Reader<messages::FaultCommand> fault_in_;  // last: their callbacks use the inboxes
  bus::Reader<messages::Event> hold_in_;
};

}  // namespace qvsim::launch
