#pragma once
// The sensors service (docs/services.md, lockstep step 2): turns the dynamics' TruthState into
// vector and gyro measurements.
//
// Models (the estimation core's, so the filter's assumptions hold exactly):
//   vector sensor   b = M A(q_BN) r_N + β + n,  n ~ N(0, σ² 1₃), not renormalised (vector_sensor.hpp)
//   rate gyro       Farrenkopf: white rate noise and a random-walk bias (rate_gyro.hpp), sensing the
//                   mean rate of its sample interval (an integrating gyro, what the gyro-driven MEKF
//                   assumes):  ω = log(q(t − Δt)† ⊗ q(t)) / Δt  from the truth at both ends.
// The scenario gives the gyro's white noise per sample (σ_w, rad/s); rate_gyro.hpp wants the angle
// random walk σ_v (rad/√s) with per-sample white σ² = σ_v²/Δt + σ_u²Δt/12, so σ_v = σ_w √Δt
// (the σ_u² term is negligible at any sane rate). GyroMeasurement carries σ_v and σ_u in those units,
// and sensor_id 0 (the scenario has one gyro and gives it no id).
//
// Schedule (the estimator derives the same one from the same scenario): a vector sensor with a
// period of n ticks samples ticks 0, n, 2n, ...; the gyro with n_g samples n_g, 2n_g, ... (its first
// sample integrates over [0, Δt]). A sample reads TruthState(k) of a due tick and is published with
// header.tick = k and header.sim_time_s = the truth's sim time. In real time, where the best-effort
// state topic may skip ticks, a sensor samples the first truth at or after its due tick, and a gyro
// without the truth one period back senses the truth's instantaneous rate (counted).
//
// Reproducibility: vector sensor id i draws from derive_seed(scenario.seed, i), the gyro from
// derive_seed(scenario.seed, 2³²) (outside the id range). A stream advances once per sample, so the
// numbers depend on the seed and the sample count only, never on thread timing.
//
// Input checks on top of the bus's (which already drops non-finite values, non-unit quaternions and
// bad headers): a truth sample whose sim time is not tick·h, or whose tick is not after the last one
// taken (stale or duplicate), is rejected as bad_timestamp, counted, logged and never sampled.
//
// In lockstep, sampling starts once the measurement topics have a reader (bounded by
// dynamics.lockstep_timeout_s): volatile samples sent before the estimator matched would be lost.
// run() returns after the scenario's last tick is sampled, on Event{run_complete} once the queued
// truth is drained (lockstep: after at most `end_grace` waiting for the last ticks), or on stop.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stop_token>
#include <vector>

#include <spdlog/logger.h>

#include "common/startup_marks.hpp"
#include "bus/bus.hpp"
#include "bus/stats_json.hpp"
#include "core/json_file.hpp"
#include "core/tick_schedule.hpp"
#include "core/sim_scenario.hpp"
#include "estimation/rate_gyro.hpp"
#include "estimation/vector_sensor.hpp"

namespace qvsim::services {

/// Stream id of the gyro's random stream (derive_seed(seed, kGyroStream)).
inline constexpr std::uint64_t kGyroStream = std::uint64_t{1} << 32;

struct SensorsOptions final {
  /// After Event{run_complete}: how long to wait for truth still in flight (a run_complete event
  /// may overtake the last truth samples on another topic).
  std::chrono::milliseconds end_grace{5000};
  std::chrono::milliseconds poll{50};  ///< wake-up period for the stop token
  std::optional<std::uint64_t> rejoin_tick;  ///< a restart: truth of earlier ticks is not sampled (--rejoin-tick)
};

struct SensorsSummary final {
  bool ok = true;                           ///< every measurement due was published
  std::uint64_t truth_taken = 0;            ///< truth samples that passed every check
  messages::ReasonCounts truth_rejected{};  ///< by this service's checks (the bus's: truth_in)
  std::uint64_t vector_published = 0;
  std::uint64_t gyro_published = 0;
  std::uint64_t publish_failures = 0;       ///< write() refused a sample (validation or transport)
  std::uint64_t gyro_rate_fallbacks = 0;    ///< gyro samples without the truth one period back
  std::optional<std::uint64_t> last_tick;   ///< the last truth tick taken
  bool run_complete = false;                ///< Event{run_complete} was received
  bus::ReaderStats truth_in;
  bus::ReaderStats event_in;
  bus::WriterStats vector_out;
  bus::WriterStats gyro_out;
  StartupMarks startup_s;  ///< the start-up timeline (common/startup_marks.hpp)
};

/// sensors.json's members ("ok" is the envelope's, run_service_main), for writing and reading
/// back (core/json_fields.hpp).
template <core::FieldsOf<SensorsSummary> S, class Visit>
void fields(S& s, Visit& v) {
  v("truth_taken", s.truth_taken);
  v("truth_rejected", s.truth_rejected, bus::ReasonCountsCodec{});
  v("vector_published", s.vector_published);
  v("gyro_published", s.gyro_published);
  v("publish_failures", s.publish_failures);
  v("gyro_rate_fallbacks", s.gyro_rate_fallbacks);
  v("run_complete", s.run_complete);
  v("truth_in", s.truth_in);
  v("event_in", s.event_in);
  v("vector_out", s.vector_out);
  v("gyro_out", s.gyro_out);
  v("last_tick", s.last_tick);
  v("startup_s", s.startup_s);
}

core::Json to_json(const SensorsSummary& summary);

class SensorsService final {
 public:
  /// Creates the endpoints at once (a test may publish as soon as this returns). Throws
  /// std::invalid_argument for a sensor the models refuse or a period that is not a whole number
  /// of ticks.
  SensorsService(const core::SimScenario& scenario, const bus::Bus& bus, std::shared_ptr<spdlog::logger> log,
                 SensorsOptions options = {});

  SensorsSummary run(std::stop_token stop);

 private:
  struct VectorChannel {
    estimation::VectorSensor model;
    std::uint32_t sensor_id;
    std::uint64_t period_ticks;
    std::uint64_t next_due = 0;
  };
  struct GyroChannel {
    estimation::RateGyro model;
    std::uint64_t period_ticks;
    std::uint64_t next_due;
    std::optional<messages::TruthState> previous;  // the truth at the last gyro sample (or the first)
  };

  /// Lockstep: until the measurement topics have matched their readers (the estimator and those of
  /// dynamics.monitor_measurement_readers; a sample sent before would be lost to a consumer that
  /// has not matched yet), at most dynamics.lockstep_timeout_s.
  void wait_for_consumers(const std::stop_token& stop, StartupMarks& marks);
  void process(const messages::TruthState& truth, SensorsSummary& summary);
  bool accept(const messages::TruthState& truth, SensorsSummary& summary);
  void sample_gyro(const messages::TruthState& truth, SensorsSummary& summary);

  core::TickSchedule schedule_;
  bool lockstep_;
  std::chrono::milliseconds peer_timeout_;  // dynamics.lockstep_timeout_s
  std::uint32_t measurement_readers_;       // 1 + dynamics.monitor_measurement_readers
  SensorsOptions options_;
  std::shared_ptr<spdlog::logger> log_;
  std::vector<VectorChannel> vectors_;
  std::optional<GyroChannel> gyro_;
  bus::Reader<messages::TruthState> truth_in_;
  bus::Reader<messages::Event> event_in_;
  bus::Writer<messages::VectorMeasurement> vector_out_;
  std::optional<bus::Writer<messages::GyroMeasurement>> gyro_out_;
};

}  // namespace qvsim::services
