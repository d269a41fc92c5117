#pragma once
// What a fault did to the run, measured from the series the launcher observes (RunMonitor, seen
// through ObservedRun; a test gives synthetic ones) and the fault's timeline (FaultRecord,
// fault_injector.hpp). No processes and no bus here: the supervisor (fault_supervisor.hpp) calls
// start() when a fault takes effect and track() at every poll, publishes what track() returns,
// and writes to_json() into summary.json "faults", keyed by the fault's name.
//
// Per fault (wall seconds unless named):
//   detection_latency_s  injection → the first sign of it the launcher sees: a fault, error or
//                        mode-change Event from a surviving service, or the watchdog: the truth
//                        stream, the estimate stream or the target's own status heartbeat
//                        (dynamics, controller) silent for 3× its largest gap in the 10 s before
//                        the fault (at least 0.1 s; bounds fixed at the injection; only streams
//                        alive then are watched). The sign is named in `detected_by`. Resolution:
//                        the poll, 0.1 s of wall clock.
//   back_after_s / back_sim_s
//                        injection → the service restarted or resumed, the network healed (the
//                        outage), and the sim time then.
//   recovery_s           injection → both streams flowing again after the service is back (and,
//                        for estimator and sensors faults, an estimate within 1° of the truth;
//                        for a partition, every status writer matched and alive again).
//   reconverged_sim_s    sim seconds from the service's return to the first estimate after which
//                        every estimate is within 1° until the next fault's injection (or the
//                        run's end); NaN if the estimate never gets there.
//   attitude_sigma_deg_before / _max_during: the estimate's attitude σ (√trace P_δθ) at the
//                        injection (the newest estimate up to it) and its largest value from the
//                        injection to the return (coasting shows as growth; NaN: no estimate).
//   service_lost         the service never came back (killed and not restarted, or not running).
//   topic faults: `shim` (the target's counters for the fault: routed, dropped, delayed,
//                        duplicated, reordered, discarded), `receivers` (the recorder's view of the
//                        topic: lost, late, duplicates; and the own counters of each service
//                        that takes the topic as an input, messages::subscribed_topics: for
//                        measurements the estimator's late_replayed / dropped_late / duplicates,
//                        for the command topic the dynamics' commands_accepted / commands_late,
//                        for estimates and state the controller's input counters (the sensors
//                        count none);
//   loss:                `dropped_packets` (nft's counters), `commands_published` (controller) vs
//                        `commands_accepted` (dynamics) and the recorder's qvsim/command losses;
//   partition:           `liveliness_lost_after_s` (the launcher's status reader: a writer not
//                        alive, status lease 3 s), `unmatched_after_s` (a status writer gone: the
//                        participant lease bus::kParticipantLease), after the heal
//                        `rematched_after_heal_s`, and `recovery_s` (streams flowing again).
// The services' counters come from their summaries (service_reports.hpp, read once the services
// have written them); they cover the whole run of the service's last process.
#include <chrono>
#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bus/stats.hpp"
#include "core/json_file.hpp"
#include "launch/fault_injector.hpp"
#include "launch/run_monitor.hpp"
#include "launch/service_reports.hpp"

namespace qvsim::launch {

/// The series fault measurement reads (RunMonitor's; times are steady-clock arrival times in the
/// launcher, series in arrival order).
class ObservedRun {
 public:
  using Clock = std::chrono::steady_clock;
  virtual ~ObservedRun() = default;
  virtual std::deque<Clock::time_point> truth_arrivals() const = 0;
  virtual std::deque<Clock::time_point> estimate_arrivals() const = 0;
  /// A service's ServiceStatus heartbeats (dynamics, controller; none for the others).
  virtual std::deque<Clock::time_point> status_arrivals(const std::string& source) const = 0;
  /// Fault, error and mode-change events from the services, in arrival order.
  virtual std::vector<MonitorEvent> service_events() const = 0;
  /// (sim time, attitude error deg) of every matched estimate.
  virtual std::vector<std::pair<double, double>> attitude_errors() const = 0;
  /// (estimate time, attitude σ deg) of every estimate.
  virtual std::vector<std::pair<double, double>> attitude_sigmas() const = 0;
  /// The launcher's status reader: writers alive, matched writers.
  virtual bus::ReaderStats status_stats() const = 0;
};

/// Error below which an estimate counts as converged (the requirement's 1°).
inline constexpr double kFaultConvergedDeg = 1.0;
/// The watchdog learns each stream's normal gaps from this much history before the fault, ...
inline constexpr std::chrono::seconds kWatchdogHistory{10};
/// ... fires on a silence longer than this factor times the largest of them, ...
inline constexpr double kWatchdogGapFactor = 3.0;
/// ... and never on one shorter than this.
inline constexpr double kWatchdogMinS = 0.1;

/// A stream's silence bound from its `arrivals` (oldest first) up to `before`:
/// max(kWatchdogMinS, kWatchdogGapFactor × the largest gap ending by `before` that starts within
/// kWatchdogHistory before it).
double watchdog_bound_s(const std::deque<ObservedRun::Clock::time_point>& arrivals,
                        ObservedRun::Clock::time_point before);

/// Seconds after `since` at which a stream's first silence longer than `bound_s` since then was
/// detectable (its last arrival before the gap + bound_s; it may be back by `now`); none if there
/// is no such silence by `now`. Arrivals oldest first; the newest up to `since` starts the count.
std::optional<double> silence_detected_after_s(const std::deque<ObservedRun::Clock::time_point>& arrivals,
                                               double bound_s, ObservedRun::Clock::time_point since,
                                               ObservedRun::Clock::time_point now);

/// Sim seconds from `from_sim_s` to the first error sample in [from_sim_s, until_sim_s) after which
/// every sample of that window is below `threshold_deg` (samples sorted by sim time, stable);
/// none if the last sample is not below it, or there is none.
std::optional<double> reconverged_after_s(std::vector<std::pair<double, double>> errors, double from_sim_s,
                                          double until_sim_s, double threshold_deg);

/// The σ of the newest sample (arrival order) whose time is ≤ `t_sim_s`; 0 if none.
double sigma_at(const std::vector<std::pair<double, double>>& sigmas, double t_sim_s);
/// The largest σ with time in [from_sim_s, to_sim_s] (no end: to the newest); NaN if none.
double sigma_max_between(const std::vector<std::pair<double, double>>& sigmas, double from_sim_s,
                         std::optional<double> to_sim_s);

/// A stream the watchdog watches for one fault, with its bound.
struct WatchedStream final {
  enum class Source { truth, estimate, status };
  Source source = Source::truth;
  std::string service;  ///< status: whose heartbeat
  std::string name;     ///< "truth", "estimate", "<service> status"
  double bound_s = 0.0;

  std::deque<ObservedRun::Clock::time_point> arrivals(const ObservedRun& run) const;
};

/// What is measured of one fault so far.
struct FaultMeasurement final {
  double sigma_before_deg = 0.0;
  std::vector<WatchedStream> watches;  ///< streams alive at the injection
  std::optional<double> detection_s;
  std::string detected_by;
  std::optional<double> recovery_s;
  bus::ReaderStats status_before;  ///< network faults: the status reader at the injection
  std::optional<double> liveliness_lost_s;
  std::optional<double> unmatched_s;
  std::optional<double> rematched_s;  ///< after the heal
};

/// A detection or recovery to announce (an Event on qvsim/event and a log line).
struct FaultNews final {
  messages::EventKind kind = messages::EventKind::info;
  messages::EventCode code = messages::EventCode::detected;
  std::string text;
};

class FaultMetrics final {
 public:
  using Clock = ObservedRun::Clock;

  /// Fault `index` took effect at f.injected_at, sim time f.injected_sim_s: σ before it, the
  /// streams to watch and their bounds, and (network faults) the status reader's counters.
  void start(std::size_t index, const FaultRecord& f, const ObservedRun& run);
  /// One poll at `now`: detection and recovery (a partition: its status writers first) of every
  /// injected fault whose service is not lost, that applied and is not a topic fault (a topic
  /// fault's effects are the receivers' counters, to_json), in index order.
  std::vector<FaultNews> track(const std::vector<FaultRecord>& faults, Clock::time_point now, const ObservedRun& run);
  /// summary.json "faults": every fault by name (`faults` as the injector holds them).
  core::Json to_json(const std::vector<FaultRecord>& faults, const ObservedRun& run,
                     const ServiceReports& reports) const;

  const FaultMeasurement& measurement(std::size_t index) const;

 private:
  void track_network(const FaultRecord& f, FaultMeasurement& m, Clock::time_point now, const ObservedRun& run,
                     std::vector<FaultNews>& news);
  void track_fault(const FaultRecord& f, FaultMeasurement& m, Clock::time_point now, const ObservedRun& run,
                   std::vector<FaultNews>& news);
  std::optional<double> reconverged_sim_s(const std::vector<FaultRecord>& faults, std::size_t index,
                                          const ObservedRun& run) const;

  std::vector<FaultMeasurement> measured_;  // by fault index
};

}  // namespace qvsim::launch
