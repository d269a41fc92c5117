#pragma once
// The launcher's own bus participant ("launcher"): it listens to qvsim/state, qvsim/estimate,
// qvsim/event and qvsim/status, never publishes, and turns them into the run's progress line, the
// summary's accuracy figures and what fault supervision needs (arrival times, service events,
// the estimate's σ, replayed truth ticks; fault_supervisor.hpp).
//
//   attitude error  e_k = ∠(q_BN(k), q̂_BN(k)) at every estimator output tick k that has both the
//                   truth and the estimate (they arrive on different topics, in any order);
//   pointing error  p_k = ∠(q_BN(k), q_RN) against the controller's target, at every truth tick;
// with ∠ = physics::angle_between, the rotation angle of a† ⊗ b (sign-invariant, accurate near 0).
//
// Callbacks run on the vendor's threads (the writer's, in-process), so they only store: the
// figures are computed from the stored series when asked. A sample the monitor missed (it joined
// late) only shortens a series; it never blocks a service.
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bus/bus.hpp"
#include "core/sim_scenario.hpp"

namespace qvsim::launch {

struct MonitorProgress final {
  std::optional<std::uint64_t> last_tick;        ///< newest truth tick seen
  double sim_time_s = 0.0;                       ///< its sim time
  std::optional<double> attitude_error_deg;      ///< newest matched estimate
  std::optional<double> pointing_error_deg;      ///< at the newest truth tick
  bool run_complete = false;                     ///< Event{run_complete} seen
  std::vector<std::string> errors;               ///< texts of error/fatal events
};

struct MonitorFigures final {
  std::uint64_t truth_samples = 0;
  std::uint64_t estimates_matched = 0;
  std::optional<double> attitude_error_deg_final;
  std::optional<double> attitude_error_deg_rms;
  std::optional<double> attitude_error_deg_max;
  /// Sim time of the first matched estimate from which on every attitude error is < threshold.
  std::optional<double> attitude_converged_s;
  std::optional<double> pointing_error_deg_final;
  std::optional<double> pointing_error_deg_rms;
};

/// What fault supervision (fault_supervisor.hpp) asks of the monitor. Times are steady-clock
/// arrival times in the launcher.
struct MonitorEvent final {
  std::chrono::steady_clock::time_point received;
  std::string source;
  messages::EventKind kind = messages::EventKind::info;
  std::string text;
};

struct TruthContinuity final {
  std::uint64_t replayed_ticks = 0;        ///< truth ticks heard a second time (a resumed dynamics)
  double replay_max_angle_rad = 0.0;       ///< largest ∠ between a tick's first and repeated q_BN
  std::uint64_t max_forward_gap_ticks = 0; ///< largest jump ahead of the newest tick (1 = none)
};

class RunMonitor final {
 public:
  using Clock = std::chrono::steady_clock;

  /// Subscribes at once (before the services start). qvsim/state comes from `state_bus`, which
  /// should use the realtime (best-effort) QoS set: a launcher that lags must never hold up the
  /// dynamics' reliable keep-all writer in lockstep (it lost samples instead; only the figures
  /// thin out). The rest comes from `bus`.
  /// With estimates = false qvsim/estimate is subscribed only by subscribe_estimates (a test's
  /// late monitor, LaunchOptions::monitor_estimates_after).
  RunMonitor(const core::SimScenario& scenario, const bus::Bus& state_bus, const bus::Bus& bus, bool estimates = true);

  MonitorProgress progress() const;
  MonitorFigures figures(double converged_threshold_deg) const;

  /// Arrival times of the newest truth / estimate samples (most recent last, at most 256).
  std::deque<Clock::time_point> truth_arrivals() const;
  std::deque<Clock::time_point> estimate_arrivals() const;
  /// Arrival times of a service's ServiceStatus heartbeats (dynamics, controller), at most 256.
  std::deque<Clock::time_point> status_arrivals(const std::string& source) const;
  /// Fault, error and mode-change events from the services (not the launcher's), in arrival order.
  std::vector<MonitorEvent> service_events() const;
  /// (sim time, attitude error deg) of every matched estimate, in arrival order.
  std::vector<std::pair<double, double>> attitude_errors() const;
  /// (estimate tick time t_k, attitude σ deg = √trace P_δθ) of every estimate, in arrival order.
  std::vector<std::pair<double, double>> attitude_sigmas() const;
  TruthContinuity continuity() const;
  /// The status reader's counters: writers alive / not alive (liveliness, lease 3 s) and matched
  /// writers (gone when a participant's lease, bus::kParticipantLease, ends).
  bus::ReaderStats status_stats() const { return status_in_.stats(); }
  /// Subscribes to qvsim/estimate on `bus` if the constructor did not. Once, from one thread:
  /// nothing else touches the reader until the monitor goes.
  void subscribe_estimates(const bus::Bus& bus);

 private:
  void on_truth(const messages::TruthState& s);
  void on_estimate(const messages::AttitudeEstimate& e);
  void on_event(const messages::Event& e);
  void on_status(const messages::ServiceStatus& s);

  physics::Quat target_q_RN_;
  std::uint64_t estimate_every_;
  mutable std::mutex mutex_;
  MonitorProgress progress_;
  std::uint64_t truth_samples_ = 0;
  // Awaiting their partner, by tick.
  std::map<std::uint64_t, physics::Quat> truth_pending_;
  std::map<std::uint64_t, physics::Quat> estimate_pending_;
  std::vector<std::pair<double, double>> attitude_errors_deg_;  // (sim time, error)
  double pointing_sum_sq_ = 0.0;
  double tick_s_;
  std::deque<Clock::time_point> truth_arrivals_;
  std::deque<Clock::time_point> estimate_arrivals_;
  std::map<std::string, std::deque<Clock::time_point>> status_arrivals_;
  std::vector<MonitorEvent> events_;
  std::vector<std::pair<double, double>> sigmas_deg_;
  std::map<std::uint64_t, physics::Quat> recent_truth_;  // the newest ticks' attitudes, for replays
  TruthContinuity continuity_;
  // Readers last: destroying them stops the callbacks before the state above goes.
  bus::Reader<messages::TruthState> truth_in_;
  std::optional<bus::Reader<messages::AttitudeEstimate>> estimate_in_;
  bus::Reader<messages::Event> event_in_;
  bus::Reader<messages::ServiceStatus> status_in_;
};

}  // namespace qvsim::launch
