#pragma once
// The fault schedule of `qvsim run`, turned into actions at the right tick or time: the scenario's
// `faults:` (core::FaultSpec, in the loader's order: by at_s, ties in file order) and the launcher
// kinds of qvsim/fault at run time (`qvsim fault`: kill, pause, loss, partition, clear). The
// injector decides what happens when; what an action does to the run goes through a FaultSink
// (the supervisor's signals, bus writers and nftables, fault_supervisor.hpp; the tests' records).
//
// When, by kind (at_s is sim time, on a tick; the sim time is the newest truth sample's):
//   kill, pause   real time: at the first poll whose sim time is ≥ at_s. Lockstep: at the dynamics'
//                 hold at core::lockstep_fault_tick (at_s rounded up to a tick every sensor
//                 samples on), whatever the poll sees: the whole loop stands still there until the
//                 supervisor has injected every fault of that tick and released the hold.
//                 kill: SIGKILL (the restart policy, restart_policy.hpp, brings it back); pause:
//                 SIGSTOP, SIGCONT at the first poll duration_s of wall clock after the injection
//                 (or at a clear; duration 0: until cleared).
//   delay, drop, duplicate, reorder
//                 one FaultCommand for the target's publish-path shim, sent once at the first
//                 poll that sees the run started (a truth tick) and the four services' listeners
//                 matched, with start_tick = ticks_per(at_s, tick) (at least 1) and
//                 duration_ticks = ticks_per(duration_s, tick): the service applies it by sample
//                 tick, so it hits the same samples however late the poll comes. The fault counts
//                 as injected (its Event) at the first poll with sim time ≥ at_s.
//   loss, partition
//                 nftables rules (net_faults.hpp; id = the fault's index + 1) at the first poll
//                 with sim time ≥ at_s, removed at the first poll duration_s of wall clock after
//                 the rules went in (or at a clear), and at the end of the run. Skipped, with the
//                 reason, without a deployment, when both ends share a host, or on the launcher's
//                 own host.
// Order within one poll (step): the qvsim/fault commands in arrival order, the topic faults'
// FaultCommands, each lockstep hold in ascending tick (its faults in schedule order, then the
// hold's release), the scheduled faults due by sim time in schedule order; then, also once the
// run is over, the network faults due to heal and the pauses due to end (all of them at the end
// of the run). Simultaneous faults therefore act in schedule order.
// A kill or pause of a service that is not running (exited, paused, awaiting a restart) is
// skipped ("not running") and its service counted lost.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/sim_scenario.hpp"
#include "launch/deployment.hpp"
#include "launch/run_monitor.hpp"
#include "messages/event.hpp"
#include "messages/event_codes.hpp"
#include "messages/fault_command.hpp"

namespace qvsim::launch {

/// One fault of the run, from the scenario or from qvsim/fault, and its timeline so far.
struct FaultRecord final {
  using Clock = std::chrono::steady_clock;
  core::FaultSpec spec;
  std::uint64_t fault_id = 0;              ///< the FaultCommand's (scenario faults: index + 1)
  bool runtime = false;                    ///< from qvsim/fault, not the scenario
  std::optional<std::uint64_t> hold_tick;  ///< lockstep kill/pause: injected at the hold at this tick
  bool injected = false;
  Clock::time_point injected_at;           ///< when it took effect (network faults: once the rules are in)
  double injected_sim_s = 0.0;             ///< the sim time then (a hold's: its tick's)
  std::optional<Clock::time_point> back_at;  ///< the service restarted or resumed, the network healed
  double back_sim_s = 0.0;
  bool lost = false;                       ///< the service never came back (not restarted, not running)
  bool armed = false;                      ///< topic faults: the FaultCommand published
  std::string skipped;                     ///< network faults: why it did not apply
  std::optional<Clock::time_point> resume_due;  ///< pause: SIGCONT then (max: until cleared)
  std::optional<Clock::time_point> heal_due;    ///< network faults: the rules removed then
  std::int64_t dropped_packets = -1;       ///< network faults: nft's count at the heal
};

/// What the injector's actions do to the run. Times and sim times come from here too, so that a
/// test can run the schedule on a clock of its own.
class FaultSink {
 public:
  using Clock = std::chrono::steady_clock;
  virtual ~FaultSink() = default;

  virtual Clock::time_point now() = 0;
  /// The newest truth tick (none before the run has started) and its sim time.
  virtual MonitorProgress progress() = 0;
  /// The fault a kill or pause targets can act: the service's process runs, is not paused and
  /// awaits no restart.
  virtual bool running(const std::string& service) = 0;
  /// Fault `index` took effect at record.injected_at (before its action): measuring starts.
  virtual void injected(std::size_t index, const FaultRecord& record) = 0;
  /// SIGKILL; the restart policy then expects the exit as fault `index`'s, its restart counted from
  /// the instant returned: read once kill(2) has returned, so that no sample the service published
  /// before it died is stamped after the fault began.
  virtual Clock::time_point kill(const std::string& service, std::size_t index, std::optional<double> restart_after_s) = 0;
  virtual void pause(const std::string& service) = 0;   ///< SIGSTOP
  virtual void resume(const std::string& service) = 0;  ///< SIGCONT
  /// The services' fault listeners are matched (a FaultCommand sent now reaches every one).
  virtual bool listeners_matched() = 0;
  /// Publishes a topic fault's FaultCommand; false: not published.
  virtual bool send(const messages::FaultCommand& command) = 0;
  /// nftables rules for network fault `id`; throw std::exception with the reason when they fail.
  virtual void add_loss(std::uint64_t id, const std::string& host, const std::string& peer_host, double p) = 0;
  virtual void add_partition(std::uint64_t id, const std::string& host) = 0;
  /// Removes fault `id`'s rules (throws when nft fails) / counts what they dropped (-1: unknown).
  virtual void remove(std::uint64_t id) = 0;
  virtual std::int64_t dropped_packets(std::uint64_t id) = 0;
  /// A launcher Event on qvsim/event (logged too), stamped with `at`: the instant of the step it
  /// reports, the same reading the fault's figures use (injected_at, back_at), so that the
  /// recording's times of the launcher's steps are the summary's (libs/report/fault_recovery).
  virtual void publish(messages::EventKind kind, messages::EventCode code, const std::string& text,
                       Clock::time_point at) = 0;
  /// A line of the launcher's log only.
  virtual void log(const std::string& text) = 0;
  /// Lockstep: the faults of the hold at `tick` are injected; let the dynamics go on.
  virtual void release_hold(std::uint64_t tick) = 0;
};

class FaultInjector final {
 public:
  using Clock = std::chrono::steady_clock;

  /// The scenario's faults (their hold ticks in lockstep); `deployment` (may be null): the hosts
  /// network faults apply between.
  FaultInjector(const core::SimScenario& scenario, const Deployment* deployment);

  /// One poll of the launcher at `now` with sim time `sim_s` (the order is in the header comment).
  /// `commands`: the launcher kinds from qvsim/fault since the last poll; `holds`: the ticks the
  /// dynamics holds at for lockstep faults (messages::EventCode::fault_hold) since the last poll.
  /// Once `run_over`, only ends faults (commands and holds are not looked at).
  void step(Clock::time_point now, double sim_s, bool run_over, const std::vector<messages::FaultCommand>& commands,
            const std::set<std::uint64_t>& holds, FaultSink& sink);
  /// Removes every network fault still applied (the end of the run, a stop).
  void heal_all(FaultSink& sink);

  /// Fault `index`'s service is back (a restart): at `at`, sim time `sim_s`.
  void service_back(std::size_t index, Clock::time_point at, double sim_s);
  /// Fault `index`'s service will not come back (a kill the restart policy does not restart).
  void service_lost(std::size_t index);
  /// A pause of `service` is in force (it is stopped until its SIGCONT).
  bool paused(const std::string& service) const;

  const std::vector<FaultRecord>& faults() const { return faults_; }

  /// The FaultCommand of topic fault `f`, stamped with the run's newest tick and its sim time.
  static messages::FaultCommand topic_command(const FaultRecord& f, double tick_s, std::uint64_t tick, double sim_s);
  /// A launcher kind of qvsim/fault (not clear) as a fault of the run, injected at `sim_s`
  /// (durations: duration_ticks × tick_s of wall clock); none if refused (kind, target or peer
  /// not a service).
  static std::optional<FaultRecord> runtime_fault(const messages::FaultCommand& command, double sim_s, double tick_s);

 private:
  /// `at_sim_s`: the hold tick's sim time (lockstep), else the sim time now.
  void inject(std::size_t index, FaultSink& sink, std::optional<double> at_sim_s = {});
  void inject_network(std::size_t index, FaultSink& sink);
  void heal(std::size_t index, FaultSink& sink);
  void arm_topic_faults(FaultSink& sink);
  void take_commands(const std::vector<messages::FaultCommand>& commands, FaultSink& sink);

  double tick_s_;
  const Deployment* deployment_;
  std::vector<FaultRecord> faults_;
};

}  // namespace qvsim::launch
