#pragma once
// Asynchronous, late and out-of-order vector measurements around one Mekf (mekf_spec §8).
//
// The filter runs on its own clock t_f (the stamp of the last batch it applied), not on the
// truth tick. Packets are ordered by the key (t, sensor_id, seq); packets whose stamps lie within
// same_stamp_tolerance of a batch's first stamp form ONE batch update at that first stamp.
// The result is defined canonically: the posterior is that of processing, in key order, every
// accepted packet, batch by batch (predict from the previous posterior to the batch stamp,
// one update). Arrival order does not matter:
//   * on time (t > t_f):  predict to t, update, store a checkpoint (posterior, batch);
//   * late (t ≤ t_f) but t ≥ t_f − max_lag: roll back to the last checkpoint before t's stamp,
//     insert the packet (into its batch if the stamp exists) and replay every later batch —
//     bit-identical to in-order processing, because the replay repeats the same operations on
//     the same bits (the propagators keep no memory between calls);
//   * older than max_lag, or older than the oldest retained checkpoint: dropped and counted;
//   * the same (sensor_id, seq) again in its stamp's batch: a duplicate, ignored and counted;
//   * more than future_tolerance ahead of the caller's host clock: rejected and counted.
// Checkpoints older than needed for max_lag are discarded as t_f advances.
// Known inputs (issue 15; input_schedule.hpp): constructed with an InputSchedule, every prediction
// (batches, replays, predict_at) goes through its per-tick segments. Inputs that change for a tick
// that starts before t_f (a late command) roll back to the last checkpoint at or before the tick's
// start and replay every later batch, as a late measurement does; inputs that change before the
// oldest checkpoint cannot change it (counted), the batches after it are replayed.
// predict_at() gives predict-only outputs (telemetry ticks) and never modifies the filter.
// A batch the filter cannot apply (propagation failure, S not positive definite) is not kept;
// the failure is counted and returned, and the filter stays at its last good posterior.
#include <cstdint>
#include <deque>
#include <limits>
#include <vector>

#include <optional>
#include <span>

#include "estimation/input_schedule.hpp"
#include "estimation/mekf.hpp"

namespace qvsim::estimation {

struct AsyncEstimatorOptions final {
  double max_lag_s = 2.0;                 ///< ≥ 0; e.g. 2× the nominal measurement period
  double same_stamp_tolerance_s = 1e-9;   ///< ≥ 0
  double future_tolerance_s = 0.1;        ///< ≥ 0; e.g. the propagator's h_max
};

enum class SubmitResult {
  applied,           ///< on time, no rollback
  replayed,          ///< late within max_lag (or a same-stamp addition): rolled back and replayed
  duplicate,
  dropped_late,
  rejected_future,
  rejected_invalid,  ///< non-finite, or σ ≤ 0
  filter_failed,     ///< the batch could not be applied; see Mekf
};

struct AsyncCounters final {
  std::uint64_t applied = 0;
  std::uint64_t replayed = 0;
  std::uint64_t duplicates = 0;
  std::uint64_t dropped_late = 0;
  std::uint64_t rejected_future = 0;
  std::uint64_t rejected_invalid = 0;
  std::uint64_t filter_failures = 0;  ///< batches (also during replays) the filter could not apply
  std::uint64_t input_replays = 0;    ///< set_inputs calls that changed a tick before t_f
  std::uint64_t inputs_too_late = 0;  ///< of which reached before the oldest checkpoint
};

class AsyncEstimator final {
 public:
  /// Throws std::invalid_argument for negative or non-finite options.
  AsyncEstimator(Mekf filter, const AsyncEstimatorOptions& options);
  /// With known inputs: every prediction goes through `inputs` (header).
  AsyncEstimator(Mekf filter, const AsyncEstimatorOptions& options, InputSchedule inputs);

  /// Known inputs only (throws std::logic_error without): sets the inputs of ticks first, … as
  /// InputSchedule::assign (its exceptions, but ticks it has forgotten are skipped). applied: no
  /// tick before t_f changed; replayed: one did and the later batches were replayed; dropped_late:
  /// the change reached before the oldest checkpoint (what follows it is replayed, the rest
  /// skipped); filter_failed: a replayed batch could not be applied.
  SubmitResult set_inputs(std::uint64_t first_tick, std::span<const KnownInputs> inputs);
  const std::optional<InputSchedule>& inputs() const { return inputs_; }

  /// host_time_s is the receiver's clock, for the future check (∞: no check).
  SubmitResult submit(const VectorMeasurement& packet,
                      double host_time_s = std::numeric_limits<double>::infinity());

  /// The posterior after the last applied batch (t_s = t_f).
  const MekfState& state() const { return filter_.state(); }
  /// The NIS of the last applied batch (the one behind state()) against its prior, from the update
  /// itself (mekf_update.hpp; dof 3 per vector); NaN before the first batch.
  double last_nis() const { return history_.back().nis; }
  /// Predict-only estimate at t from the last checkpoint at or before t (does not change the
  /// filter). Throws std::out_of_range if t is before the oldest retained checkpoint.
  PredictStatus predict_at(double t_s, MekfState& out) const;

  const AsyncCounters& counters() const { return counters_; }
  std::size_t checkpoint_count() const { return history_.size(); }

 private:
  struct Checkpoint {
    MekfState posterior;                    // after applying `batch` (the initial state: no batch)
    std::vector<VectorMeasurement> batch;   // sorted by key; batch.front().t_s is the stamp
    double nis = std::numeric_limits<double>::quiet_NaN();  // of `batch` against its prior
  };

  bool apply(std::vector<VectorMeasurement> batch);  // on the current state; pushes a checkpoint
  // Truncates to `first` checkpoints and applies the batches; true if the first one applied.
  bool replay_from(std::size_t first, std::vector<std::vector<VectorMeasurement>> batches);
  void prune();
  PredictStatus predicted(const MekfState& from, double t_s, MekfState& out) const;

  Mekf filter_;
  AsyncEstimatorOptions options_;
  std::optional<InputSchedule> inputs_;
  std::deque<Checkpoint> history_;
  AsyncCounters counters_;
};

}  // namespace qvsim::estimation
