#pragma once
// The launcher's own bus participant ("launcher"): it listens to qvsim/state, qvsim/estimate and
// qvsim/event, never publishes, and turns them into the run's progress line and the summary's
// accuracy figures.
//
//   attitude error  e_k = ∠(q_BN(k), q̂_BN(k)) at every estimator output tick k that has both the
//                   truth and the estimate (they arrive on different topics, in any order);
//   pointing error  p_k = ∠(q_BN(k), q_RN) against the controller's target, at every truth tick;
// with ∠ = physics::angle_between, the rotation angle of a† ⊗ b (sign-invariant, accurate near 0).
//
// Callbacks run on the vendor's threads (the writer's, in-process), so they only store: the
// figures are computed from the stored series when asked. A sample the monitor missed (it joined
// late) only shortens a series; it never blocks a service.
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bus/bus.hpp"
#include "core/sim_scenario.hpp"

namespace qvsim::cli {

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

class RunMonitor final {
 public:
  /// Subscribes at once (before the services start). qvsim/state comes from `state_bus`, which
  /// should use the realtime (best-effort) QoS set: a launcher that lags must never hold up the
  /// dynamics' reliable keep-all writer in lockstep (it lost samples instead; only the figures
  /// thin out). The rest comes from `bus`.
  RunMonitor(const core::SimScenario& scenario, const bus::Bus& state_bus, const bus::Bus& bus);

  MonitorProgress progress() const;
  MonitorFigures figures(double converged_threshold_deg) const;

 private:
  void on_truth(const messages::TruthState& s);
  void on_estimate(const messages::AttitudeEstimate& e);
  void on_event(const messages::Event& e);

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
  // Readers last: destroying them stops the callbacks before the state above goes.
  bus::Reader<messages::TruthState> truth_in_;
  bus::Reader<messages::AttitudeEstimate> estimate_in_;
  bus::Reader<messages::Event> event_in_;
};

}  // namespace qvsim::cli
