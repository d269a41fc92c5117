#pragma once
// Fault injection and restart supervision for `qvsim run` with service processes.
//
// Faults come from the scenario's `faults:` (core::FaultSpec), each injected when the monitor's
// simulation time reaches its at_s, and from qvsim/fault at run time (`qvsim fault`, whose
// launcher kinds — kill, pause, loss, partition, clear — the launcher executes itself):
//   kill   SIGKILL the service; restart it after restart_after_s (wall clock), or, without one,
//          as the restart policy says;
//   pause  SIGSTOP, and SIGCONT after duration_s (wall clock);
//   delay, drop, duplicate, reorder
//          a FaultCommand for the target's publish-path shim (services/common/fault_listener.hpp),
//          published as soon as the run has started (the first truth sample) with start_tick =
//          at_s / tick and duration_ticks = duration_s / tick: the service applies it by sample
//          tick, so it hits the same samples however late the launcher polls; the launcher's own
//          "injected" Event comes at at_s;
//   loss, partition
//          nftables rules in the deployment's host namespaces (net_faults.hpp), removed after
//          duration_s (wall clock) and always at the end of the run; without --deployment (or
//          when both services share a host) the fault is skipped and the summary says why.
// Restart policy (scenario `supervision:`): a service that ends before the run is over (any exit
// that is not the end of its run, or a kill fault without restart_after_s) is restarted after
// backoff_s, doubling with every restart of that service up to backoff_max_s, at most
// max_restarts times; with `restart: never` (the default) such an exit stops the run as before.
// A restarted dynamics gets --resume (it continues from its last checkpoint).
//
// Lockstep: every service waits for the others, so simulation time stands still while one is
// down (the barrier). The scenario loader requires the lockstep bounds to exceed every fault's
// outage (sim_scenario.cpp), so a fault costs wall time only; the restarted service catches up
// from the transient-local history of its inputs (docs/services.md, "Faults").
//
// Measured per fault (summary.json "faults", keyed by the fault's name; wall seconds unless named):
//   detection_latency_s  injection → the first sign of it the launcher sees: a fault, error or
//                        mode-change Event from a surviving service, or the watchdog: the truth
//                        stream, the estimate stream or the target's own status heartbeat
//                        (dynamics, controller) silent for 3× its largest gap in the 10 s before
//                        the fault (at least 0.1 s; bounds fixed at the injection). The sign is
//                        named in `detected_by`. Poll resolution: 0.1 s of wall clock.
//   recovery_s           injection → both streams flowing again after the service is back (and,
//                        for estimator and sensors faults, an estimate within 1° of the truth).
//   reconverged_sim_s    sim seconds from the service's return to the first estimate after which
//                        every estimate is within 1° (until the run's end).
//   attitude_sigma_deg_before / _max_during: the estimate's attitude σ (√trace P_δθ) at the
//                        injection and its largest value up to the return (coasting shows as growth).
//   topic faults: `shim` (the target's counters for the topic: dropped, delayed, duplicated,
//                        reordered), `receivers` (the recorder's view of the topic: lost, late,
//                        duplicates; and the consumer's own counters: for measurements the
//                        estimator's late_replayed / dropped_late / duplicates, for the command
//                        topic the dynamics' commands_accepted / commands_late, ...);
//   loss:                `dropped_packets` (nft's counters), `commands_published` (controller) vs
//                        `commands_accepted` (dynamics) and the recorder's qvsim/command losses;
//   partition:           `liveliness_lost_after_s` (the launcher's status reader: a writer not
//                        alive, status lease 3 s), `unmatched_after_s` (a status writer gone: the
//                        participant lease bus::kParticipantLease), `healed_after_s`, and after
//                        the heal `rematched_after_s`, `recovery_s` (streams flowing again).
// Every injection, restart, resumption, detection and recovery is published as an Event on
// qvsim/event by the launcher (codes in fault_events below) and logged.
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <optional>
#include <string>
#include <vector>

#include "bus/bus.hpp"
#include "core/json_writer.hpp"
#include "core/sim_scenario.hpp"
#include "launch/deployment.hpp"
#include "launch/net_faults.hpp"
#include "process/child_process.hpp"
#include "launch/run_monitor.hpp"

namespace qvsim::launch {

/// Event.code of the launcher's fault events (outside services::EventCode's range).
enum class FaultEventCode : std::uint32_t {
  injected = 100,   ///< kind fault
  restarted = 101,  ///< kind resumed: a new process of the service
  resumed = 102,    ///< kind resumed: SIGCONT after a pause
  detected = 103,   ///< kind fault: the first sign of the fault
  recovered = 104,  ///< kind resumed: streams (and estimate) back to normal
  gave_up = 105,    ///< kind error: the restart policy's max_restarts reached
  skipped = 106,    ///< kind info: a fault that cannot apply to this run (no deployment, ...)
  healed = 107,     ///< kind resumed: a network fault's rules removed
};

/// One service process slot: the current process and how to start another.
struct ServiceSlot final {
  std::string name;
  /// resume: the dynamics continues from its checkpoint; rejoin_tick: a lockstep restart joins
  /// the run where the loop stands (--rejoin-tick).
  std::function<std::unique_ptr<process::ChildProcess>(bool resume, std::optional<std::uint64_t> rejoin_tick)> spawn;
  std::unique_ptr<process::ChildProcess> child;
  std::uint32_t restarts = 0;
  std::optional<int> last_exit_code;
};

class FaultSupervisor final {
 public:
  using Clock = std::chrono::steady_clock;

  /// `bus` publishes the launcher's events and FaultCommands and reads qvsim/fault; `deployment`
  /// (may be null) is where network faults apply; `out_dir` holds the services' summaries.
  FaultSupervisor(const core::SimScenario& scenario, const bus::Bus& bus, const RunMonitor& monitor,
                  const Deployment* deployment, std::string out_dir);

  /// The process of `slot` exited with `code`. True: it will be restarted (the run goes on);
  /// false: the exit is final (the launcher's usual rules apply).
  bool on_exit(ServiceSlot& slot, int code, bool run_over);
  /// Injects due faults, resumes paused services, restarts due ones, tracks detection/recovery.
  void step(std::vector<ServiceSlot>& slots, bool run_over);
  /// A restart or a resumption is pending (the run is not over for the service).
  bool pending(const ServiceSlot& slot) const;
  /// Removes every network fault still applied (also done by NetFaults' destructor).
  void heal_all();
  /// summary.json "faults" (after the services have written their summaries).
  core::JsonObject to_json() const;

 private:
  struct Tracked {
    core::FaultSpec spec;
    std::optional<std::uint64_t> hold_tick;  // lockstep kill/pause: core::lockstep_fault_tick, once
    bool injected = false;
    Clock::time_point injected_at;
    double injected_sim_s = 0.0;
    std::optional<Clock::time_point> back_at;  // restarted / resumed
    double back_sim_s = 0.0;
    std::optional<double> detection_s;
    std::string detected_by;
    std::optional<double> recovery_s;
    double sigma_before_deg = 0.0;
    struct Watch {
      std::string stream;
      std::function<std::deque<Clock::time_point>()> arrivals;
      double bound_s = 0.0;
    };
    std::vector<Watch> watches;  // streams alive at the injection, with their silence bounds
    bool dead = false;  // killed and never restarted
    bool runtime = false;             // from qvsim/fault, not the scenario
    std::uint64_t fault_id = 0;       // the FaultCommand's (scenario faults: index + 1)
    bool armed = false;               // topic faults: the FaultCommand published
    std::string skipped;              // why the fault did not apply
    std::optional<Clock::time_point> heal_due;  // network faults
    std::int64_t dropped_packets = -1;
    bus::ReaderStats status_before;   // partition: the launcher's status reader at the injection
    std::optional<double> liveliness_lost_s;
    std::optional<double> unmatched_s;
    std::optional<double> rematched_s;  // after the heal
  };
  struct Pending {
    std::string service;
    Clock::time_point due;
    bool resume_signal;  // SIGCONT instead of a restart
    std::optional<std::size_t> fault;
  };

  /// `at_sim_s`: the tick a lockstep hold injects it at (else the monitor's sim time now).
  void inject(Tracked& f, std::size_t index, std::vector<ServiceSlot>& slots, std::optional<double> at_sim_s = {});
  void inject_network(Tracked& f, std::size_t index);
  void heal(Tracked& f, std::size_t index);
  void arm_topic_faults();
  void take_commands(std::vector<ServiceSlot>& slots);
  void track_network(Tracked& f);
  core::JsonObject outcome_json(const Tracked& f) const;
  void restart(ServiceSlot& slot, std::optional<std::size_t> fault);
  void track(Tracked& f, std::size_t index);
  void publish(messages::EventKind kind, FaultEventCode code, const std::string& text);
  /// Lockstep: injects the kills and pauses scheduled at each tick the dynamics holds at, then
  /// releases the hold (also a hold whose faults are done: a restarted dynamics asks again).
  void serve_holds(std::vector<ServiceSlot>& slots);
  double watchdog_bound_s(const std::deque<Clock::time_point>& arrivals, Clock::time_point before) const;
  std::optional<double> reconverged_sim_s(const Tracked& f) const;
  double sigma_max_during(const Tracked& f) const;

  const core::SimScenario& scenario_;
  const RunMonitor& monitor_;
  const Deployment* deployment_;
  std::string out_dir_;
  bus::Writer<messages::Event> event_out_;
  bus::Writer<messages::FaultCommand> fault_out_;
  std::mutex inbox_mutex_;
  std::vector<messages::FaultCommand> inbox_;  // launcher kinds from qvsim/fault
  std::optional<NetFaults> net_;
  std::vector<Tracked> faults_;
  std::vector<Pending> pending_;
  std::vector<std::string> killed_by_fault_;  // services whose next exit is a fault's doing
  std::vector<std::pair<std::string, std::size_t>> kill_fault_of_;  // service → fault index
  std::set<std::uint64_t> holds_;  // ticks the dynamics stands at for lockstep faults (fault_hold)
  bus::Reader<messages::FaultCommand> fault_in_;  // last: their callbacks use the inboxes
  bus::Reader<messages::Event> hold_in_;
};

}  // namespace qvsim::launch
