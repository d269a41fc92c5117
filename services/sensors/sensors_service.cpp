#include "sensors/sensors_service.hpp"

#include "bus/stats_json.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <string>
#include <thread>
#include <utility>

#include "common/rejection_report.hpp"
#include "common/run_events.hpp"
#include "estimation/random_stream.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::services {
namespace {

using Clock = std::chrono::steady_clock;

/// GyroMeasurement.sensor_id of the scenario's one gyro.
constexpr std::uint32_t kGyroSensorId = 0;

estimation::VectorSensorConfig vector_model(const core::VectorSensorConfig& c) {
  estimation::VectorSensorConfig m;
  m.sensor_id = static_cast<int>(c.sensor_id);
  m.reference_N = c.r_N;
  m.sigma = c.sigma;
  m.bias_B = c.bias_B;
  m.misalignment_B = c.misalignment_rad;
  return m;
}

estimation::RateGyroConfig gyro_model(const core::GyroConfig& c) {
  estimation::RateGyroConfig m;
  m.sample_period_s = c.period_s;
  m.sigma_v = c.sigma_v_rad_s * std::sqrt(c.period_s);  // per-sample white σ → ARW (see the header)
  m.sigma_u = c.sigma_u_rad_s2;
  m.initial_bias_B = c.initial_bias_B;
  return m;
}

/// The first tick after k on which a sensor acting every n ticks is due again.
std::uint64_t next_due_after(std::uint64_t k, std::uint64_t n) { return (k / n + 1) * n; }

}  // namespace

SensorsService::SensorsService(const core::SimScenario& scenario, const bus::Bus& bus,
                               std::shared_ptr<spdlog::logger> log, SensorsOptions options)
    : schedule_(scenario),
      lockstep_(scenario.dynamics.lockstep),
      peer_timeout_(static_cast<std::int64_t>(1000.0 * scenario.dynamics.lockstep_timeout_s)),
      measurement_readers_(1 + scenario.dynamics.monitor_measurement_readers),
      options_(options),
      log_(std::move(log)),
      truth_in_(bus.reader<messages::TruthState>(
          {.on_sample = {},
           .on_reject = [l = log_, n = std::make_shared<std::atomic<std::uint64_t>>(0)](const messages::Verdict& v) {
             if (worth_logging(++*n)) {
               l->warn("truth sample rejected by the bus: {} ({})", messages::reason_name(v.reason), v.field);
             }
           },
           .from_tick = options.rejoin_tick})),
      event_in_(bus.reader<messages::Event>()),
      vector_out_(bus.writer<messages::VectorMeasurement>()) {
  for (std::size_t i = 0; i < scenario.sensors.vectors.size(); ++i) {
    const core::VectorSensorConfig& c = scenario.sensors.vectors[i];
    vectors_.push_back({estimation::VectorSensor(vector_model(c), estimation::derive_seed(scenario.seed, c.sensor_id)),
                        c.sensor_id, schedule_.vector_every(i)});
  }
  if (scenario.sensors.gyro) {
    const std::uint64_t n = *schedule_.gyro_every();
    gyro_.emplace(GyroChannel{
        estimation::RateGyro(gyro_model(*scenario.sensors.gyro), estimation::derive_seed(scenario.seed, kGyroStream)),
        n, n, std::nullopt});
    gyro_out_.emplace(bus.writer<messages::GyroMeasurement>());
  }
}

SensorsSummary SensorsService::run(std::stop_token stop) {
  SensorsSummary summary;
  log_->info("sensors: {} vector sensor(s){}, ticks 0..{} at h = {} s", vectors_.size(),
             gyro_ ? " and a gyro" : "", schedule_.last_tick(), schedule_.tick_s());
  mark_once(summary.startup_s, "run");
  if (lockstep_) {
    wait_for_consumers(stop, summary.startup_s);
  }
  mark_once(summary.startup_s, "matched");
  std::optional<Clock::time_point> end_deadline;
  bool done = false;
  while (!done && !stop.stop_requested()) {
    if (truth_in_.wait(options_.poll)) {
      for (const messages::TruthState& truth : truth_in_.take()) {
        process(truth, summary);
      }
    }
    for (const messages::Event& e : event_in_.take()) {
      if (is_run_complete(e) && !summary.run_complete) {
        summary.run_complete = true;
        // In real time the last ticks may never come (best-effort state): stop at once.
        end_deadline = Clock::now() + (lockstep_ ? options_.end_grace : std::chrono::milliseconds(0));
        log_->info("run complete received (tick {})", e.header.tick);
      }
    }
    if (summary.last_tick && *summary.last_tick >= schedule_.last_tick()) {
      done = true;
    } else if (end_deadline && Clock::now() >= *end_deadline) {
      log_->warn("run complete, but truth after tick {} never came; ending",
                 summary.last_tick ? std::to_string(*summary.last_tick) : std::string("(none)"));
      done = true;
    }
  }
  summary.ok = summary.publish_failures == 0;
  summary.truth_in = truth_in_.stats();
  summary.event_in = event_in_.stats();
  summary.vector_out = vector_out_.stats();
  if (gyro_out_) {
    summary.gyro_out = gyro_out_->stats();
  }
  log_->info("sensors done: {} truth samples, {} vector and {} gyro measurements, {} rejected by the bus, "
             "{} by this service",
             summary.truth_taken, summary.vector_published, summary.gyro_published,
             summary.truth_in.rejected_total(),
             std::accumulate(summary.truth_rejected.begin(), summary.truth_rejected.end(), std::uint64_t{0}));
  return summary;
}

void SensorsService::wait_for_consumers(const std::stop_token& stop, StartupMarks& marks) {
  // The estimator, and the readers outside the services that the launcher counts (the recorder):
  // a writer sends nothing to a reader it has not discovered yet.
  const std::uint32_t wanted = measurement_readers_;
  const auto matched = [this, wanted, &marks] {
    const std::uint32_t vector = vector_out_.stats().matched_readers;
    mark_matched(marks, "vector readers", vector, wanted);
    const std::uint32_t gyro = gyro_out_ ? gyro_out_->stats().matched_readers : wanted;
    if (gyro_out_) {
      mark_matched(marks, "gyro readers", gyro, wanted);
    }
    return vector >= wanted && gyro >= wanted;
  };
  const Clock::time_point deadline = Clock::now() + peer_timeout_;
  while (!matched() && !stop.stop_requested()) {
    if (Clock::now() >= deadline) {
      log_->warn("not all {} measurement readers matched within {} ms; sampling anyway", wanted, peer_timeout_.count());
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // truth queues meanwhile (keep-all)
  }
}

bool SensorsService::accept(const messages::TruthState& truth, SensorsSummary& summary) {
  const std::uint64_t k = truth.header.tick;
  const double t = truth.header.sim_time_s;
  const char* why = nullptr;
  if (std::abs(t - schedule_.time_of(k)) > 1e-9 * std::max(1.0, t)) {
    why = "sim time is not tick * h";
  } else if (k > schedule_.last_tick()) {
    why = "tick beyond the run's last tick";
  } else if (summary.last_tick && k <= *summary.last_tick) {
    why = "tick not after the last one taken (stale or duplicate)";
  }
  if (why == nullptr) {
    return true;
  }
  const std::uint64_t n = ++summary.truth_rejected[static_cast<std::size_t>(messages::Reason::bad_timestamp)];
  if (worth_logging(n)) {
    log_->warn("truth sample rejected (bad_timestamp): tick {}, t = {} s: {}", k, t, why);
  }
  return false;
}

void SensorsService::process(const messages::TruthState& truth, SensorsSummary& summary) {
  if (!accept(truth, summary)) {
    return;
  }
  ++summary.truth_taken;
  summary.last_tick = truth.header.tick;
  const std::uint64_t k = truth.header.tick;
  log_->debug("truth tick {}", k);
  for (VectorChannel& v : vectors_) {
    // Lockstep: only on the sensor's schedule (multiples of its period), which the estimator's
    // barrier expects: a restarted sensors process whose first truth is off it waits for the next
    // due tick. (Real time samples the first truth after a missed due tick.)
    if (k < v.next_due || (lockstep_ && k % v.period_ticks != 0)) {
      continue;
    }
    const estimation::VectorMeasurement m = v.model.measure(truth.header.sim_time_s, truth.q_BN);
    messages::VectorMeasurement out;
    out.header.tick = k;
    out.header.sim_time_s = truth.header.sim_time_s;
    out.sensor_id = v.sensor_id;
    out.b_B = m.b_B;
    out.r_N = m.r_N;
    out.sigma = m.sigma;
    if (vector_out_.write(out)) {
      ++summary.vector_published;
    } else {
      ++summary.publish_failures;
      log_->error("vector measurement of sensor {} at tick {} was not published", v.sensor_id, k);
    }
    v.next_due = next_due_after(k, v.period_ticks);
  }
  if (gyro_) {
    sample_gyro(truth, summary);
  }
}

void SensorsService::sample_gyro(const messages::TruthState& truth, SensorsSummary& summary) {
  GyroChannel& g = *gyro_;
  const std::uint64_t k = truth.header.tick;
  if (!g.previous) {
    g.previous = truth;  // the start of the first interval
  }
  if (k < g.next_due) {
    return;
  }
  const messages::TruthState& before = *g.previous;
  const double dt = truth.header.sim_time_s - before.header.sim_time_s;
  Eigen::Vector3d omega_B;
  if (before.header.tick + g.period_ticks == k && dt > 0.0) {
    omega_B = physics::log_map(physics::conjugate(before.q_BN) * truth.q_BN) / dt;
  } else {
    omega_B = truth.omega_BN_B;
    ++summary.gyro_rate_fallbacks;
  }
  const estimation::GyroMeasurement m = g.model.measure(truth.header.sim_time_s, omega_B);
  messages::GyroMeasurement out;
  out.header.tick = k;
  out.header.sim_time_s = truth.header.sim_time_s;
  out.sensor_id = kGyroSensorId;
  out.omega_m_B = m.omega_m_B;
  out.sigma_v = g.model.config().sigma_v;
  out.sigma_u = g.model.config().sigma_u;
  if (gyro_out_->write(out)) {
    ++summary.gyro_published;
  } else {
    ++summary.publish_failures;
    log_->error("gyro measurement at tick {} was not published", k);
  }
  g.previous = truth;
  g.next_due = next_due_after(k, g.period_ticks);
}

core::Json to_json(const SensorsSummary& s) { return core::write_fields(s); }

}  // namespace qvsim::services
