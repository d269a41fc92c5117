#pragma once
// The estimator service (docs/services.md, lockstep step 3; mekf_spec §4, §5, §8): vector and gyro
// measurements in, AttitudeEstimate out on its output ticks. It never reads truth.
//
// Start: TRIAD (triad.hpp) on the first complete pair — the two vector sensors with the lowest ids,
// both sampled at the same tick. The pair is used for TRIAD only (mekf_spec §4: not again as an
// update); every measurement at or before its stamp is discarded, the filter starts there with
//   P₀ = blkdiag(P_TRIAD, σ₀² 1),   σ₀ = estimator.sigma_omega0_rad_s.
//
// Filter:
//  * no gyro: the dynamics-driven MEKF (mekf.hpp), error state [δθ; δω], with the scenario's
//    propagator (vi-s by default; any id of estimation/filter_registry.hpp),
//    inertia spacecraft.inertia_B, process noise estimator.process_noise_q_w, ω̂₀ = 0 (cold start).
//    Input goes through estimation::AsyncEstimator (late and out-of-order input, mekf_spec §8).
//  * gyro: the gyro-driven MEKF (gyro_mekf.hpp), error state [δθ; δβ], ω̂ = ω_m − β̂ (the mean rate
//    of the last gyro interval), β̂₀ = 0 with σ₀ as its uncertainty (the scenario has no separate
//    bias prior). The gyro is an integrating one (sensors_service.hpp): the sample stamped t covers
//    (t − Δt, t], so the filter propagates every interval with the first gyro sample at or after the
//    interval's end and runs only up to the newest gyro stamp (a vector measurement beyond it waits;
//    one older than max_lag is applied with the last rate held, so a gyro that stops cannot stall
//    the filter). Input goes through estimation::AsyncGyroEstimator (async_gyro_estimator.hpp),
//    with AsyncEstimator's rules sequenced by tick: a checkpoint after every step, a late input
//    within max_lag rolls back to the last checkpoint it does not affect and replays (bit-identical
//    to in-order processing), older ones are dropped, the same (sensor, tick) twice is a duplicate.
// Known inputs (estimator.known_inputs, issue 15; default off): the dynamics-driven filter propagates
// with the commands of qvsim/command as the controller sent them. command_inputs.hpp mirrors, tick
// by tick, what the dynamics applies (the held command's external torque, the wheels' momentum
// under the feasible wheel torques, from the scenario's wheels and initial momenta); the filter's
// AsyncEstimator gets those per-tick inputs (estimation/input_schedule.hpp) and predicts through
// them, so a slew is explained by its command instead of by process noise. Before output tick k the
// filter is given the inputs of the ticks before k; a command that changes ticks the filter has
// already predicted over (late, within max_lag) replays it. In lockstep output tick k also waits for
// the commands of every control tick before k — never for tick k's own, which the controller
// computes from this very estimate — so the loop cannot deadlock and runs stay bit-identical. A
// command history that does not begin at tick 0 (a rejoin after the writer's history was pruned, a
// real-time reader that matched late) leaves the wheel momenta unknown: known inputs are turned off
// (a warning) and the filter goes on torque-free. Off: the filter is torque-free and covers the
// commanded torques and wheel momenta of a closed loop with process noise only (q_w must be sized
// for them, as the demo's 1e-6 is); the §9C reproduction is always torque-free.
// The gyro-driven filter needs no dynamics model (known inputs with a gyro are refused).
//
// Schedule (the same as sensors_service.hpp derives): vector sensor with n ticks: ticks 0, n, 2n, ...;
// gyro with n_g: n_g, 2n_g, ...; outputs every estimator.output_period_s, ticks 0 .. last tick.
// Output tick k:
//  * lockstep: waits until it holds every measurement scheduled at ticks ≤ k (and, with known
//    inputs, every command of a control tick < k: the barrier); if
//    nothing new arrives for `barrier_timeout` (wall clock) it logs the missing ones, counts them
//    and goes on — it never hangs — and stops waiting for those sources until they send again, so
//    a dead sensor costs one timeout, not one per sample (before the first input arrives it waits
//    without a bound, for the run to start; stop ends that wait);
//  * real time: processes what has arrived; the output clock is the newest measurement tick seen.
// Then it applies the held measurements with ticks ≤ k in (tick, sensor id, seq) order — batches per
// stamp — and publishes AttitudeEstimate(k): the state at t_k, the posterior if the filter's last
// update (or the TRIAD start) is at t_k, else a predict-only copy (is_prediction, never changing
// the filter); header.tick = k and, as attitude_estimate.hpp specifies, header.sim_time_s = the
// filter time t_f ≤ t_k (the last update's stamp; with a gyro, the last gyro or vector stamp), so
// t_k − t_f is the age of the newest information; ω̂ and, with a gyro, β̂; covariance (6×6,
// [δθ; δω] or [δθ; δβ]); the NIS of the last update (yᵀ S⁻¹ y from its prior, S = H P Hᵀ + R, dof 3
// per vector, as the update computes it: mekf_update.hpp) and the counters. Ticks before the
// filter has started publish nothing.
//
// Input checks on top of the bus's (non-finite numbers, bad headers, σ outside [0, |r|], absurd
// magnitudes): unknown sensor id (unknown_code); sim time ≠ tick·h, tick beyond the run or, in
// lockstep, off the sensor's schedule (bad_timestamp); r_N or σ differing from the scenario's
// (inconsistent). Rejected samples are counted by reason, logged, and never reach the filter.
//
// run() returns after its last output tick, on Event{run_complete} (real time at once; lockstep after
// the outputs up to the event's tick, the barrier's bound applying), or on stop.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <stop_token>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/logger.h>

#include "common/startup_marks.hpp"
#include "bus/bus.hpp"
#include "bus/stats_json.hpp"
#include "core/json_file.hpp"
#include "core/tick_schedule.hpp"
#include "core/sim_scenario.hpp"
#include "estimation/filter_registry.hpp"
#include "estimation/vector_sensor.hpp"

namespace qvsim::services {

class CommandInputs;  // estimator/command_inputs.hpp

namespace detail {
struct EstimatorEngine;  // the filter behind the service (estimator_service.cpp)
struct EstimatorInbox;   // samples the readers' callbacks hand over
}  // namespace detail

struct EstimatorOptions final {
  /// Lockstep: longest wait without any new input before a barrier gives up (wall clock). Unset:
  /// half of dynamics.lockstep_timeout_s, so that the controller, which waits that long for an
  /// estimate, gets a prediction before its own bound ends the run.
  std::optional<std::chrono::milliseconds> barrier_timeout;
  std::chrono::milliseconds poll{20};  ///< wake-up period for the stop token
  /// A restart (--rejoin-tick K): measurements of earlier ticks are not taken, the sources are
  /// expected from their first due tick ≥ K, the first output is the first output tick ≥ K, and
  /// TRIAD starts the filter from the measurements of K on.
  std::optional<std::uint64_t> rejoin_tick;
};

/// What happened to the measurements (vector and gyro unless named).
struct EstimatorCounters final {
  std::uint64_t updates = 0;            ///< batch updates applied (one per stamp)
  std::uint64_t measurements_used = 0;  ///< vector measurements in applied updates
  std::uint64_t late_replayed = 0;      ///< vector measurements that came late and were replayed in
  std::uint64_t gyro_used = 0;          ///< gyro samples accepted by the filter
  std::uint64_t gyro_late_replayed = 0;
  std::uint64_t dropped_late = 0;       ///< older than max_lag or the oldest checkpoint
  std::uint64_t duplicates = 0;         ///< the same (sensor, tick) again
  std::uint64_t rejected_by_filter = 0; ///< refused by the estimation core (future stamp, invalid)
  std::uint64_t filter_failures = 0;    ///< batches or steps the filter could not apply
  std::uint64_t before_start = 0;       ///< at or before the TRIAD stamp (incl. the pair itself)

  EstimatorCounters& operator+=(const EstimatorCounters& o) {
    updates += o.updates;
    measurements_used += o.measurements_used;
    late_replayed += o.late_replayed;
    gyro_used += o.gyro_used;
    gyro_late_replayed += o.gyro_late_replayed;
    dropped_late += o.dropped_late;
    duplicates += o.duplicates;
    rejected_by_filter += o.rejected_by_filter;
    filter_failures += o.filter_failures;
    before_start += o.before_start;
    return *this;
  }
};

struct EstimatorSummary final {
  bool ok = true;                           ///< every estimate due after the start was published
  std::string filter;                       ///< the propagator id ("vi-s", ...) or "gyro"
  std::optional<double> start_time_s;       ///< the TRIAD stamp
  std::uint64_t triad_failures = 0;         ///< pairs TRIAD could not solve (collinear)
  std::uint64_t vector_taken = 0;           ///< vector measurements that passed every check
  std::uint64_t gyro_taken = 0;
  messages::ReasonCounts vector_rejected{}; ///< by this service's checks (the bus's: vector_in)
  messages::ReasonCounts gyro_rejected{};
  EstimatorCounters counters;
  std::uint64_t estimates_published = 0;    ///< all outputs, posterior or prediction
  std::uint64_t predictions_published = 0;  ///< of which predict-only
  std::uint64_t outputs_without_estimate = 0; ///< output ticks before the start
  std::uint64_t publish_failures = 0;
  std::uint64_t barrier_timeouts = 0;       ///< lockstep barriers that gave up waiting
  std::uint64_t measurements_missing = 0;   ///< scheduled measurements the barriers gave up on
  double last_nis = 0.0;
  std::uint32_t last_nis_dof = 0;
  double nis_per_dof_mean = 0.0;            ///< mean of NIS/dof over the updates (≈ 1 if consistent)
  std::uint64_t nis_count = 0;
  std::optional<std::uint64_t> last_output_tick;
  bool run_complete = false;
  /// Known inputs (estimator.known_inputs): on at the end (off if the command history was
  /// incomplete), commands taken and refused (bad, or after the filter's window), input changes
  /// that replayed the filter and, of those, ones that reached before its oldest checkpoint.
  bool known_inputs = false;
  std::uint64_t commands_taken = 0;
  std::uint64_t commands_refused = 0;
  std::uint64_t input_replays = 0;
  std::uint64_t inputs_too_late = 0;
  bus::ReaderStats vector_in;
  bus::ReaderStats gyro_in;
  bus::ReaderStats event_in;
  bus::ReaderStats command_in;
  bus::WriterStats estimate_out;
  bus::WriterStats event_out;
  StartupMarks startup_s;  ///< the start-up timeline (common/startup_marks.hpp)
};

template <core::FieldsOf<EstimatorCounters> S, class Visit>
void fields(S& c, Visit& v) {
  v("updates", c.updates);
  v("measurements_used", c.measurements_used);
  v("late_replayed", c.late_replayed);
  v("gyro_used", c.gyro_used);
  v("gyro_late_replayed", c.gyro_late_replayed);
  v("dropped_late", c.dropped_late);
  v("duplicates", c.duplicates);
  v("rejected_by_filter", c.rejected_by_filter);
  v("filter_failures", c.filter_failures);
  v("before_start", c.before_start);
}

/// estimator.json's members ("ok" is the envelope's, run_service_main), for writing and reading
/// back (core/json_fields.hpp).
template <core::FieldsOf<EstimatorSummary> S, class Visit>
void fields(S& s, Visit& v) {
  v("filter", s.filter);
  v("start_time_s", s.start_time_s);
  v("triad_failures", s.triad_failures);
  v("vector_taken", s.vector_taken);
  v("gyro_taken", s.gyro_taken);
  v("vector_rejected", s.vector_rejected, bus::ReasonCountsCodec{});
  v("gyro_rejected", s.gyro_rejected, bus::ReasonCountsCodec{});
  v("counters", s.counters);
  v("estimates_published", s.estimates_published);
  v("predictions_published", s.predictions_published);
  v("outputs_without_estimate", s.outputs_without_estimate);
  v("publish_failures", s.publish_failures);
  v("barrier_timeouts", s.barrier_timeouts);
  v("measurements_missing", s.measurements_missing);
  v("last_nis", s.last_nis);
  v("last_nis_dof", s.last_nis_dof);
  v("nis_per_dof_mean", s.nis_per_dof_mean);
  v("nis_count", s.nis_count);
  v("run_complete", s.run_complete);
  v("last_output_tick", s.last_output_tick);
  v("known_inputs", s.known_inputs);
  v("commands_taken", s.commands_taken);
  v("commands_refused", s.commands_refused);
  v("input_replays", s.input_replays);
  v("inputs_too_late", s.inputs_too_late);
  v("vector_in", s.vector_in);
  v("gyro_in", s.gyro_in);
  v("event_in", s.event_in);
  v("command_in", s.command_in);
  v("estimate_out", s.estimate_out);
  v("event_out", s.event_out);
  v("startup_s", s.startup_s);
}

core::Json to_json(const EstimatorSummary& summary);

class EstimatorService final {
 public:
  /// Creates the endpoints at once (a test may publish as soon as this returns). Throws
  /// std::invalid_argument for an unknown filter id or fewer than two vector sensors.
  EstimatorService(const core::SimScenario& scenario, const bus::Bus& bus, std::shared_ptr<spdlog::logger> log,
                   EstimatorOptions options = {});
  ~EstimatorService();
  EstimatorService(const EstimatorService&) = delete;
  EstimatorService& operator=(const EstimatorService&) = delete;

  EstimatorSummary run(std::stop_token stop);

 private:
  /// Lockstep bookkeeping of one source's schedule: which of its due ticks are held.
  struct Expectation {
    std::uint64_t every = 1;        // ticks between samples
    std::uint64_t next = 0;         // the first due tick not yet held
    std::set<std::uint64_t> ahead;  // held ticks after `next` (out-of-order arrival)
    bool absent = false;            // a barrier gave up on it and it has sent nothing later: not
                                    // waited for until it sends again
    bool heard = false;             // a sample has come (the first one sets where the source begins)

    void received(std::uint64_t tick);
    bool holds(std::uint64_t k) const { return absent || next > k; }
    /// Stops waiting for its due ticks ≤ k; returns how many were missing.
    std::uint64_t give_up(std::uint64_t k);
  };
  /// A vector sensor as the schedule and the checks see it.
  struct VectorSource {
    std::uint32_t sensor_id;
    Eigen::Vector3d r_N;
    double sigma;
    Expectation expected;
  };

  void take_inputs(EstimatorSummary& summary);
  void take_commands(const std::vector<messages::ActuatorCommand>& commands);
  void command_history_lost(std::uint64_t first_apply_tick);
  /// Known inputs: gives the filter the inputs of the ticks before k that it lacks or that changed.
  void push_inputs(std::uint64_t k);
  bool check_vector(const messages::VectorMeasurement& m, EstimatorSummary& summary);
  bool check_gyro(const messages::GyroMeasurement& m, EstimatorSummary& summary);
  bool check_time(std::uint64_t tick, double t_s, std::uint64_t every, std::uint64_t first_due) const;
  void reject(messages::ReasonCounts& counts, messages::Reason reason, const char* topic, std::uint64_t tick,
              const char* why);
  /// Lockstep: until the estimate writer has matched every reader it should (bounded; warns).
  void wait_for_estimate_readers(const std::stop_token& stop, StartupMarks& marks);
  bool barrier_met(std::uint64_t k) const;
  void give_up(std::uint64_t k, EstimatorSummary& summary);
  void process_output(std::uint64_t k, EstimatorSummary& summary);
  void try_start(const std::vector<estimation::VectorMeasurement>& vectors, EstimatorSummary& summary);
  void prune_seen(std::uint64_t k);

  const core::SimScenario scenario_;
  core::TickSchedule schedule_;
  std::chrono::milliseconds barrier_timeout_;
  std::chrono::milliseconds poll_;
  std::shared_ptr<spdlog::logger> log_;
  bool lockstep_;
  std::uint64_t output_every_;
  std::uint64_t lag_ticks_;
  std::optional<estimation::FilterId> filter_;  // the dynamics-driven filter's id (unset with a gyro)
  std::vector<VectorSource> sources_;           // sorted by sensor id: [0], [1] are the TRIAD pair
  std::optional<Expectation> gyro_expected_;    // set iff a gyro is configured
  std::unique_ptr<CommandInputs> commands_;     // known inputs: the commands, tick by tick (null: torque-free)
  std::optional<Expectation> command_expected_; // lockstep barrier on the commands (with commands_)

  std::unique_ptr<detail::EstimatorInbox> inbox_;                // before the readers: they deliver into it
  bus::Reader<messages::VectorMeasurement> vector_in_;
  std::optional<bus::Reader<messages::GyroMeasurement>> gyro_in_;
  std::optional<bus::Reader<messages::ActuatorCommand>> command_in_;  // with estimator.known_inputs
  bus::Reader<messages::Event> event_in_;
  bus::Writer<messages::AttitudeEstimate> estimate_out_;
  bus::Writer<messages::Event> event_out_;

  std::unique_ptr<detail::EstimatorEngine> engine_;  // null until TRIAD
  std::uint64_t start_tick_ = 0;                     // the TRIAD tick
  std::vector<messages::VectorMeasurement> pending_;  // checked, not yet given to the filter
  std::vector<messages::GyroMeasurement> pending_gyro_;
  std::set<std::pair<std::uint64_t, std::uint32_t>> seen_;  // (tick, sensor id) taken, for duplicates
  std::set<std::uint64_t> seen_gyro_;
  std::uint64_t next_output_ = 0;
  std::optional<std::uint64_t> clock_tick_;     // newest measurement tick taken
  std::uint64_t end_tick_;                      // last output tick (lowered by run_complete)
  std::uint64_t pushed_end_ = 0;                // known inputs: ticks before this are the filter's
  std::optional<std::uint64_t> dirty_from_;     // the first tick a command changed since the last push
  std::uint64_t commands_taken_ = 0;
  std::uint64_t commands_refused_ = 0;
};

}  // namespace qvsim::services
