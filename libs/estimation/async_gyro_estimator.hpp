#pragma once
// Asynchronous, late and out-of-order input around one GyroMekf (mekf_spec §5 C, §8): the
// gyro-driven counterpart of async_estimator.hpp, sequenced by tick. Tick k is at t_k = k·h
// (computed as k·h, as every service does, so that stamps compare exactly).
//
// Inputs are vector batches (the measurements of one tick) and gyro samples, each with its tick.
// The gyro is an integrating one (rate_gyro.hpp): the sample stamped t_k covers (t_k − Δt_g, t_k].
// Events are the ticks that carry a gyro sample or a vector batch. Each event e propagates the
// previous event's filter to t_e with the first gyro sample at or after e (the sample whose
// interval covers it), then updates with e's batch, if any (mekf_update.hpp: one batch update
// whose NIS is recorded). The filter runs only up to the newest gyro sample: a batch beyond it
// waits for the sample that covers it, unless it is older than max_lag behind the caller's clock
// (advance_to), when it is applied with the last rate held, so that a gyro that stops cannot stall
// the filter (a gyro sample that turns up after all is used from there on).
//
// The result is defined canonically, whatever the arrival order (the same rules as
// AsyncEstimator):
//   * a checkpoint (the filter after the event) follows every event;
//   * late input (at or before the current event) not older than max_lag behind it and after the
//     oldest checkpoint rolls back to the last checkpoint it does not affect and replays — bit-
//     identical to in-order processing, because the replay repeats the same operations on the same
//     bits. A late gyro sample affects every event after the gyro sample before it; a late vector
//     measurement, its own tick and later;
//   * older input is dropped and counted (dropped_late);
//   * the same (sensor, tick) or the same gyro tick again is a duplicate, ignored and counted;
//   * an event the filter cannot apply (a non-finite prediction, S not positive definite) is not
//     kept: its inputs are discarded, the failure counted, the filter stays at its last good state.
// Checkpoints are kept for max_lag plus one gyro period (the reach of a late gyro sample), inputs
// only after the oldest checkpoint.
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "estimation/gyro_mekf.hpp"
#include "estimation/rate_gyro.hpp"
#include "estimation/vector_sensor.hpp"

namespace qvsim::estimation {

struct AsyncGyroEstimatorOptions final {
  double tick_s = 0.01;        ///< h > 0
  double max_lag_s = 2.0;      ///< ≥ 0: the oldest input still replayed, behind the current event
  double gyro_period_s = 0.1;  ///< ≥ 0: the gyro's sample interval
};

struct AsyncGyroCounters final {
  std::uint64_t updates = 0;             ///< ticks with an applied vector update (once each)
  std::uint64_t measurements_used = 0;   ///< vector measurements in applied updates
  std::uint64_t late_replayed = 0;       ///< vector measurements that came late and were replayed in
  std::uint64_t gyro_used = 0;           ///< gyro samples accepted
  std::uint64_t gyro_late_replayed = 0;  ///< of which late (replayed)
  std::uint64_t dropped_late = 0;        ///< inputs older than max_lag or the oldest checkpoint
  std::uint64_t duplicates = 0;
  std::uint64_t filter_failures = 0;     ///< events (and output predictions) the filter could not apply
};

/// The estimate at an output tick.
struct GyroEstimate final {
  double filter_time_s = 0.0;  ///< t_f: the time of the current event's tick (the newest information)
  physics::Quat q_BN = physics::Quat::Identity();
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();  ///< ω̂ = ω_m − β̂ (the last interval's mean rate)
  Eigen::Vector3d bias_B = Eigen::Vector3d::Zero();      ///< β̂
  Matrix6d P = Matrix6d::Zero();                         ///< [δθ; δβ]
  bool is_prediction = false;  ///< false: the posterior of a vector update (or the start) at the output tick
};

class AsyncGyroEstimator final {
 public:
  /// `start` is the filter at start_tick (no gyro sample yet: the rate before the first one is
  /// zero); input at or before start_tick is dropped as late. Throws std::invalid_argument for
  /// h ≤ 0 or a negative or non-finite max_lag or gyro period.
  AsyncGyroEstimator(const GyroMekf& start, std::uint64_t start_tick, const AsyncGyroEstimatorOptions& options);

  /// The vector measurements of tick `tick` (any order; stamps t_s = t_tick; at most one per sensor
  /// id, later ones of a sensor id already held at that tick are duplicates). Members may come in
  /// several submissions. An empty batch is ignored.
  void submit(std::span<const VectorMeasurement> batch, std::uint64_t tick);
  /// The gyro sample of tick `tick` (sample.t_s = t_tick; sample.seq is not used).
  void submit_gyro(std::uint64_t tick, const GyroMeasurement& sample);
  /// The caller's clock has reached `tick` (everything up to it has come in or been given up on):
  /// batches older than max_lag before it go on with the last rate held.
  void advance_to(std::uint64_t tick);

  /// The estimate at output tick `tick` (≥ the current event's tick): the posterior if the current
  /// event is a vector update (or the start) at `tick`, else a predict-only copy with the last gyro
  /// sample held (never changing the filter). nullopt if that prediction fails (counted).
  std::optional<GyroEstimate> output(std::uint64_t tick);

  /// The filter after the current (latest) event, and that event's tick.
  const GyroMekfState& state() const { return history_.back().filter.state(); }
  std::uint64_t current_tick() const { return history_.back().tick; }
  const AsyncGyroCounters& counters() const { return counters_; }
  /// The NIS of the updates: a first application (or one grown by a late member) adds to the mean,
  /// the replay of an unchanged batch refreshes only the last value.
  const NisStatistics& nis() const { return nis_; }
  std::size_t checkpoint_count() const { return history_.size(); }

 private:
  struct Batch {
    std::vector<VectorMeasurement> measurements;  // sorted by (sensor id, seq)
    std::size_t counted = 0;                      // members already in the counters
  };
  struct Checkpoint {
    std::uint64_t tick;
    GyroMekf filter;            // after the event at `tick`
    Eigen::Vector3d omega_m_B;  // the gyro sample it propagated with (zero before the first)
    bool updated;               // a vector update (or the start) at `tick`
  };

  double time_of(std::uint64_t tick) const { return static_cast<double>(tick) * options_.tick_s; }
  bool acceptable(std::uint64_t tick, double t_s) const;
  template <class Keep>
  void roll_back_to(Keep keep);
  void run_forward();
  void prune();

  AsyncGyroEstimatorOptions options_;
  double now_s_ = 0.0;                            // the caller's clock (advance_to)
  std::map<std::uint64_t, Eigen::Vector3d> gyro_;  // ω_m by tick, after the oldest checkpoint
  std::map<std::uint64_t, Batch> vectors_;
  std::deque<Checkpoint> history_;  // front: the oldest kept; back: the current state
  AsyncGyroCounters counters_;
  NisStatistics nis_;
};

}  // namespace qvsim::estimation
