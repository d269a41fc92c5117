#include "estimator/estimator_service.hpp"

#include "bus/stats_json.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <numbers>
#include <span>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <variant>

#include "common/rejection_report.hpp"
#include "common/run_events.hpp"
#include "estimator/command_inputs.hpp"
#include "estimation/async_estimator.hpp"
#include "estimation/async_gyro_estimator.hpp"
#include "estimation/gyro_mekf.hpp"
#include "estimation/torque_free_model.hpp"
#include "estimation/triad.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::services {

using estimation::Matrix6d;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kStampTolerance_s = 1e-9;  // AsyncEstimatorOptions::same_stamp_tolerance_s

estimation::VectorMeasurement to_filter(const messages::VectorMeasurement& m) {
  estimation::VectorMeasurement out;
  out.t_s = m.header.sim_time_s;
  out.sensor_id = static_cast<int>(m.sensor_id);
  out.seq = m.header.seq;
  out.b_B = m.b_B;
  out.r_N = m.r_N;
  out.sigma = m.sigma;
  return out;
}

bool key_less(const messages::VectorMeasurement& a, const messages::VectorMeasurement& b) {
  return std::tie(a.header.tick, a.sensor_id, a.header.seq) < std::tie(b.header.tick, b.sensor_id, b.header.seq);
}

/// Gyro ARW from the scenario's per-sample white noise (sensors_service.hpp: σ_v = σ_w √Δt).
double gyro_arw(const core::GyroConfig& g) { return g.sigma_v_rad_s * std::sqrt(g.period_s); }

EstimatorCounters counters_of(const estimation::AsyncGyroCounters& g) {
  EstimatorCounters c;
  c.updates = g.updates;
  c.measurements_used = g.measurements_used;
  c.late_replayed = g.late_replayed;
  c.gyro_used = g.gyro_used;
  c.gyro_late_replayed = g.gyro_late_replayed;
  c.dropped_late = g.dropped_late;
  c.duplicates = g.duplicates;
  c.filter_failures = g.filter_failures;
  return c;
}

}  // namespace

namespace detail {

struct EstimatorInbox final {
  std::mutex mutex;
  std::condition_variable ready;
  std::vector<messages::VectorMeasurement> vectors;
  std::vector<messages::GyroMeasurement> gyros;
  std::vector<messages::ActuatorCommand> commands;
  std::vector<messages::Event> events;

  template <class T>
  void push(std::vector<T>& queue, const T& sample) {
    {
      const std::lock_guard lock(mutex);
      queue.push_back(sample);
    }
    ready.notify_one();
  }
};

struct EngineOutput final {
  double filter_time_s;  // t_f: the newest information in it (≤ the output time)
  physics::Quat q_BN;
  Eigen::Vector3d omega_BN_B;
  Eigen::Vector3d bias_B;
  Matrix6d P;
  bool is_prediction;
};

/// The dynamics-driven MEKF behind estimation::AsyncEstimator (ω̂ from the torque-free model), with
/// what the service counts of it: the result of every member of a tick's batch, one update per
/// tick, and the NIS of a batch applied on time.
class DynamicsFilter final {
 public:
  DynamicsFilter(estimation::Mekf mekf, const estimation::AsyncEstimatorOptions& options, std::uint64_t lag_ticks)
      : async_(std::move(mekf), options), lag_ticks_(lag_ticks) {}
  /// With known inputs per dynamics tick (estimator.known_inputs).
  DynamicsFilter(estimation::Mekf mekf, const estimation::AsyncEstimatorOptions& options, std::uint64_t lag_ticks,
                 estimation::InputSchedule inputs)
      : async_(std::move(mekf), options, std::move(inputs)), lag_ticks_(lag_ticks) {}

  bool has_inputs() const { return async_.inputs().has_value(); }
  /// The inputs of ticks first, … (AsyncEstimator::set_inputs; a failed replay is counted).
  estimation::SubmitResult set_inputs(std::uint64_t first_tick, std::span<const estimation::KnownInputs> inputs) {
    const estimation::SubmitResult r = async_.set_inputs(first_tick, inputs);
    counters.filter_failures += r == estimation::SubmitResult::filter_failed ? 1 : 0;
    return r;
  }
  const estimation::AsyncCounters& async_counters() const { return async_.counters(); }

  /// Vector measurements of one tick, sorted by (sensor id, seq).
  void submit(std::span<const estimation::VectorMeasurement> batch, std::uint64_t tick, double host_time_s) {
    const double t = batch.front().t_s;
    const bool on_time = t > async_.state().t_s + kStampTolerance_s;
    std::size_t accepted = 0;
    for (const estimation::VectorMeasurement& m : batch) {
      switch (async_.submit(m, host_time_s)) {
        case estimation::SubmitResult::applied:
        case estimation::SubmitResult::replayed: ++accepted; break;
        case estimation::SubmitResult::duplicate: ++counters.duplicates; break;
        case estimation::SubmitResult::dropped_late: ++counters.dropped_late; break;
        case estimation::SubmitResult::rejected_future:
        case estimation::SubmitResult::rejected_invalid: ++counters.rejected_by_filter; break;
        case estimation::SubmitResult::filter_failed: ++counters.filter_failures; break;
      }
    }
    counters.measurements_used += accepted;
    if (!on_time) {
      counters.late_replayed += accepted;
    }
    if (accepted > 0 && updated_ticks_.insert(tick).second) {
      ++counters.updates;
    }
    if (on_time && accepted == batch.size()) {
      nis.record(async_.last_nis(), batch.size(), true);  // the whole batch, against the prior
    }
    while (!updated_ticks_.empty() && *updated_ticks_.begin() + lag_ticks_ < tick) {
      updated_ticks_.erase(updated_ticks_.begin());
    }
  }

  /// The estimate at t_s; nullopt if the prediction failed (counted).
  std::optional<EngineOutput> output(double t_s) {
    const estimation::MekfState& s = async_.state();
    if (std::abs(s.t_s - t_s) <= kStampTolerance_s) {
      return EngineOutput{s.t_s, s.q_BN, s.omega_BN_B, Eigen::Vector3d::Zero(), s.P, false};
    }
    estimation::MekfState p;
    if (async_.predict_at(t_s, p) != estimation::PredictStatus::ok) {
      ++counters.filter_failures;
      return std::nullopt;
    }
    return EngineOutput{s.t_s, p.q_BN, p.omega_BN_B, Eigen::Vector3d::Zero(), p.P, true};
  }

  EstimatorCounters counters;
  estimation::NisStatistics nis;

 private:
  estimation::AsyncEstimator async_;
  std::uint64_t lag_ticks_;
  std::set<std::uint64_t> updated_ticks_;  // ticks with an applied batch (within the lag)
};

/// The filter behind the service: the dynamics-driven one without a gyro, the gyro-driven one
/// (estimation::AsyncGyroEstimator) with. Both take one tick's vector batch at a time, in any
/// order (late input replays), and answer the estimate at an output tick.
struct EstimatorEngine final {
  std::variant<DynamicsFilter, estimation::AsyncGyroEstimator> filter;

  void submit(std::span<const estimation::VectorMeasurement> batch, std::uint64_t tick, double host_time_s) {
    if (estimation::AsyncGyroEstimator* g = gyro()) {
      g->submit(batch, tick);
    } else {
      std::get<DynamicsFilter>(filter).submit(batch, tick, host_time_s);
    }
  }
  /// The gyro-driven filter, or null.
  estimation::AsyncGyroEstimator* gyro() { return std::get_if<estimation::AsyncGyroEstimator>(&filter); }
  /// The dynamics-driven filter with known inputs, or null.
  DynamicsFilter* with_inputs() {
    DynamicsFilter* f = std::get_if<DynamicsFilter>(&filter);
    return f != nullptr && f->has_inputs() ? f : nullptr;
  }

  /// The estimate at output tick k (t_s = t_k); nullopt if the prediction failed (counted).
  std::optional<EngineOutput> output(std::uint64_t tick, double t_s) {
    if (estimation::AsyncGyroEstimator* g = gyro()) {
      const std::optional<estimation::GyroEstimate> e = g->output(tick);
      if (!e) {
        return std::nullopt;
      }
      return EngineOutput{e->filter_time_s, e->q_BN, e->omega_BN_B, e->bias_B, e->P, e->is_prediction};
    }
    return std::get<DynamicsFilter>(filter).output(t_s);
  }

  EstimatorCounters counters() const {
    if (const auto* g = std::get_if<estimation::AsyncGyroEstimator>(&filter)) {
      return counters_of(g->counters());
    }
    return std::get<DynamicsFilter>(filter).counters;
  }
  const estimation::NisStatistics& nis() const {
    if (const auto* g = std::get_if<estimation::AsyncGyroEstimator>(&filter)) {
      return g->nis();
    }
    return std::get<DynamicsFilter>(filter).nis;
  }
};

}  // namespace detail

namespace {

using detail::DynamicsFilter;
using detail::EngineOutput;

}  // namespace

EstimatorService::EstimatorService(const core::SimScenario& scenario, const bus::Bus& bus,
                                   std::shared_ptr<spdlog::logger> log, EstimatorOptions options)
    : scenario_(scenario),
      schedule_(scenario),
      barrier_timeout_(options.barrier_timeout.value_or(std::chrono::milliseconds(
          static_cast<std::int64_t>(500.0 * scenario.dynamics.lockstep_timeout_s)))),
      poll_(options.poll),
      log_(std::move(log)),
      lockstep_(scenario.dynamics.lockstep),
      output_every_(schedule_.estimate_every()),
      lag_ticks_(static_cast<std::uint64_t>(std::ceil(scenario.estimator.max_lag_s / schedule_.tick_s())) + 1),
      inbox_(std::make_unique<detail::EstimatorInbox>()),
      vector_in_(bus.reader<messages::VectorMeasurement>(
          {.on_sample = [in = inbox_.get()](const messages::VectorMeasurement& m) { in->push(in->vectors, m); },
           .on_reject =
               [l = log_](const messages::Verdict& v) {
                 l->warn("rejected a sample of qvsim/measurement/vector: {} ({})", messages::reason_name(v.reason),
                         v.field);
               },
           .from_tick = options.rejoin_tick})),
      event_in_(bus.reader<messages::Event>(
          {.on_sample = [in = inbox_.get()](const messages::Event& e) { in->push(in->events, e); }})),
      estimate_out_(bus.writer<messages::AttitudeEstimate>()),
      event_out_(bus.writer<messages::Event>()),
      end_tick_(schedule_.last_tick()) {
  if (scenario.sensors.vectors.size() < 2) {
    throw std::invalid_argument("estimator: TRIAD needs at least two vector sensors");
  }
  if (!scenario.sensors.gyro) {
    filter_ = scenario.estimator.filter;
  }
  if (scenario.estimator.known_inputs) {
    if (scenario.sensors.gyro) {
      throw std::invalid_argument("estimator: known inputs need the dynamics-driven filter (no gyro)");
    }
    commands_ = std::make_unique<CommandInputs>(scenario);
    // Every command from the first, also after a rejoin: the wheel momenta are the sum of them all.
    command_in_.emplace(bus.reader<messages::ActuatorCommand>(
        {.on_sample = [in = inbox_.get()](const messages::ActuatorCommand& c) { in->push(in->commands, c); },
         .on_reject =
             [l = log_](const messages::Verdict& v) {
               l->warn("rejected a sample of qvsim/command: {} ({})", messages::reason_name(v.reason), v.field);
             }}));
    command_expected_ = Expectation{schedule_.control_every(), 0, {}, false, true};
  }
  const std::uint64_t rejoin = options.rejoin_tick.value_or(0);
  const auto first_due = [rejoin](std::uint64_t every) { return (rejoin + every - 1) / every * every; };
  for (std::size_t i = 0; i < scenario.sensors.vectors.size(); ++i) {
    const core::VectorSensorConfig& c = scenario.sensors.vectors[i];
    const std::uint64_t every = schedule_.vector_every(i);
    sources_.push_back({c.sensor_id, c.r_N, c.sigma, Expectation{every, first_due(every), {}, false, rejoin > 0}});
  }
  next_output_ = first_due(output_every_);
  std::sort(sources_.begin(), sources_.end(),
            [](const VectorSource& a, const VectorSource& b) { return a.sensor_id < b.sensor_id; });
  if (scenario.sensors.gyro) {
    const std::uint64_t every = *schedule_.gyro_every();
    // The first sample is one period in (a rejoin: one period after the rejoin tick's).
    gyro_expected_ = Expectation{every, std::max(every, first_due(every) + (rejoin > 0 ? every : 0)), {}, false, rejoin > 0};
    gyro_in_.emplace(bus.reader<messages::GyroMeasurement>(
        {.on_sample = [in = inbox_.get()](const messages::GyroMeasurement& m) { in->push(in->gyros, m); },
         .on_reject =
             [l = log_](const messages::Verdict& v) {
               l->warn("rejected a sample of qvsim/measurement/gyro: {} ({})", messages::reason_name(v.reason), v.field);
             },
         .from_tick = options.rejoin_tick}));
  }
}

EstimatorService::~EstimatorService() = default;

void EstimatorService::wait_for_estimate_readers(const std::stop_token& stop, StartupMarks& marks) {
  // The controller, and the readers outside the services that the launcher counts (its monitor,
  // the recorder): a writer sends nothing to a reader it has not discovered yet, even when that
  // reader has discovered the writer (scenario: dynamics.monitor_estimate_readers). Measurements
  // queue meanwhile (reliable, keep-all).
  // Bounded like a barrier (half of dynamics.lockstep_timeout_s): the controller waits the full
  // bound for the first estimate, so a reader that matches late (the launcher's monitor, issue 14)
  // costs it estimates, never the run.
  const std::uint32_t wanted = 1 + scenario_.dynamics.monitor_estimate_readers;
  const Clock::time_point deadline = Clock::now() + barrier_timeout_;
  const auto matched = [&] {
    const std::uint32_t readers = estimate_out_.stats().matched_readers;
    mark_matched(marks, "estimate readers", readers, wanted);
    return readers >= wanted;
  };
  while (!matched() && !stop.stop_requested()) {
    if (Clock::now() >= deadline) {
      log_->warn("only {} of {} estimate readers matched within {} ms; estimating anyway (the others may miss estimates)",
                 estimate_out_.stats().matched_readers, wanted, barrier_timeout_.count());
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

EstimatorSummary EstimatorService::run(std::stop_token stop) {
  EstimatorSummary summary;
  summary.filter = scenario_.sensors.gyro ? "gyro" : std::string(estimation::filter_name(scenario_.estimator.filter));
  log_->info("estimator: {} filter, outputs every {} ticks up to tick {}, {} (barrier bound {} ms)",
             summary.filter, output_every_, end_tick_, lockstep_ ? "lockstep" : "real-time",
             barrier_timeout_.count());
  if (!scenario_.sensors.gyro && !commands_) {
    log_->info("no gyro: the dynamics-driven filter is torque-free; commanded torques are covered by process "
               "noise q_w = {} only",
               scenario_.estimator.process_noise_q_w);
  } else if (commands_) {
    log_->info("no gyro: the dynamics-driven filter propagates with the commands of qvsim/command (known inputs), "
               "process noise q_w = {}",
               scenario_.estimator.process_noise_q_w);
  }
  mark_once(summary.startup_s, "run");
  if (lockstep_) {
    wait_for_estimate_readers(stop, summary.startup_s);
  }
  mark_once(summary.startup_s, "matched");
  bool any_input = false;
  // A barrier gives up once neither input nor a new barrier has started for barrier_timeout.
  Clock::time_point last_progress = Clock::now();
  std::optional<std::uint64_t> waiting_for;
  while (!stop.stop_requested()) {
    const std::uint64_t taken_before = summary.vector_taken + summary.gyro_taken + commands_taken_;
    take_inputs(summary);
    if (summary.vector_taken + summary.gyro_taken + commands_taken_ != taken_before) {
      any_input = true;
      last_progress = Clock::now();
    }
    while (next_output_ <= end_tick_) {
      if (lockstep_) {
        if (!barrier_met(next_output_)) {
          if (waiting_for != next_output_) {
            waiting_for = next_output_;
            last_progress = std::max(last_progress, Clock::now());
          }
          if (!any_input || Clock::now() - last_progress < barrier_timeout_) {
            break;
          }
          give_up(next_output_, summary);
        }
      } else if (!clock_tick_ || *clock_tick_ < next_output_) {
        break;
      }
      process_output(next_output_, summary);
      next_output_ += output_every_;
    }
    if (next_output_ > end_tick_ || (summary.run_complete && !lockstep_)) {
      break;
    }
    std::unique_lock lock(inbox_->mutex);
    inbox_->ready.wait_for(lock, poll_, [this] {
      return !inbox_->vectors.empty() || !inbox_->gyros.empty() || !inbox_->commands.empty() || !inbox_->events.empty();
    });
  }

  summary.known_inputs = commands_ != nullptr;
  summary.commands_taken = commands_taken_;
  summary.commands_refused = commands_refused_;
  if (engine_ && engine_->with_inputs()) {
    const estimation::AsyncCounters& a = engine_->with_inputs()->async_counters();
    summary.input_replays = a.input_replays;
    summary.inputs_too_late = a.inputs_too_late;
  }
  if (scenario_.estimator.known_inputs) {
    log_->info("known inputs {}: {} commands taken, {} refused, {} input changes replayed ({} reaching before the "
               "oldest checkpoint)",
               summary.known_inputs ? "on" : "turned off", summary.commands_taken, summary.commands_refused,
               summary.input_replays, summary.inputs_too_late);
  }
  if (engine_) {
    summary.counters += engine_->counters();
    const estimation::NisStatistics& nis = engine_->nis();
    summary.last_nis = nis.last;
    summary.last_nis_dof = nis.last_dof;
    summary.nis_count = nis.count;
    summary.nis_per_dof_mean = nis.per_dof_mean();
  }
  summary.ok = summary.publish_failures == 0;
  summary.vector_in = vector_in_.stats();
  if (gyro_in_) {
    summary.gyro_in = gyro_in_->stats();
  }
  summary.event_in = event_in_.stats();
  if (command_in_) {
    summary.command_in = command_in_->stats();
  }
  summary.estimate_out = estimate_out_.stats();
  summary.event_out = event_out_.stats();
  log_->info("estimator done: {} estimates ({} predict-only), {} updates, {} measurements used, {} late replayed, "
             "{} dropped late, {} duplicates, {} rejected by the bus, {} by this service, {} barrier timeouts, "
             "mean NIS/dof {:.3f} over {} updates",
             summary.estimates_published, summary.predictions_published, summary.counters.updates,
             summary.counters.measurements_used, summary.counters.late_replayed, summary.counters.dropped_late,
             summary.counters.duplicates, summary.vector_in.rejected_total() + summary.gyro_in.rejected_total(),
             total(summary.vector_rejected) + total(summary.gyro_rejected), summary.barrier_timeouts,
             summary.nis_per_dof_mean, summary.nis_count);
  return summary;
}

void EstimatorService::take_inputs(EstimatorSummary& summary) {
  std::vector<messages::VectorMeasurement> vectors;
  std::vector<messages::GyroMeasurement> gyros;
  std::vector<messages::ActuatorCommand> commands;
  std::vector<messages::Event> events;
  {
    const std::lock_guard lock(inbox_->mutex);
    vectors.swap(inbox_->vectors);
    gyros.swap(inbox_->gyros);
    commands.swap(inbox_->commands);
    events.swap(inbox_->events);
  }
  take_commands(commands);
  for (const messages::VectorMeasurement& m : vectors) {
    if (!check_vector(m, summary)) {
      continue;
    }
    if (!seen_.emplace(m.header.tick, m.sensor_id).second) {
      ++summary.counters.duplicates;
      continue;
    }
    ++summary.vector_taken;
    pending_.push_back(m);
    clock_tick_ = std::max(clock_tick_.value_or(0), m.header.tick);
    std::find_if(sources_.begin(), sources_.end(), [&](const VectorSource& x) {
      return x.sensor_id == m.sensor_id;
    })->expected.received(m.header.tick);
  }
  for (const messages::GyroMeasurement& m : gyros) {
    if (!check_gyro(m, summary)) {
      continue;
    }
    if (!seen_gyro_.insert(m.header.tick).second) {
      ++summary.counters.duplicates;
      continue;
    }
    ++summary.gyro_taken;
    pending_gyro_.push_back(m);
    clock_tick_ = std::max(clock_tick_.value_or(0), m.header.tick);
    gyro_expected_->received(m.header.tick);
  }
  for (const messages::Event& e : events) {
    if (is_run_complete(e) && !summary.run_complete) {
      summary.run_complete = true;
      end_tick_ = std::min(end_tick_, e.header.tick);
      log_->info("run complete received (tick {})", e.header.tick);
    }
  }
}

bool EstimatorService::check_time(std::uint64_t tick, double t_s, std::uint64_t every, std::uint64_t first_due) const {
  if (std::abs(t_s - schedule_.time_of(tick)) > 1e-9 * std::max(1.0, t_s) || tick > schedule_.last_tick()) {
    return false;
  }
  // In real time a sensor may sample the first truth after a missed due tick (sensors_service.hpp).
  return !lockstep_ || (tick >= first_due && core::TickSchedule::due(tick, every));
}

void EstimatorService::reject(messages::ReasonCounts& counts, messages::Reason reason, const char* topic,
                              std::uint64_t tick, const char* why) {
  const std::uint64_t n = ++counts[static_cast<std::size_t>(reason)];
  if (worth_logging(n)) {
    log_->warn("{} sample of tick {} rejected ({}): {}", topic, tick, messages::reason_name(reason), why);
  }
}

bool EstimatorService::check_vector(const messages::VectorMeasurement& m, EstimatorSummary& summary) {
  const auto s = std::find_if(sources_.begin(), sources_.end(),
                              [&](const VectorSource& x) { return x.sensor_id == m.sensor_id; });
  if (s == sources_.end()) {
    reject(summary.vector_rejected, messages::Reason::unknown_code, "vector", m.header.tick, "unknown sensor id");
    return false;
  }
  if (!check_time(m.header.tick, m.header.sim_time_s, s->expected.every, 0)) {
    reject(summary.vector_rejected, messages::Reason::bad_timestamp, "vector", m.header.tick,
           "sim time is not tick * h, or the tick is beyond the run or off the sensor's schedule");
    return false;
  }
  if ((m.r_N - s->r_N).norm() > 1e-9 * s->r_N.norm() || std::abs(m.sigma - s->sigma) > 1e-12 * s->sigma) {
    reject(summary.vector_rejected, messages::Reason::inconsistent, "vector", m.header.tick,
           "reference or sigma differ from the scenario's");
    return false;
  }
  return true;
}

bool EstimatorService::check_gyro(const messages::GyroMeasurement& m, EstimatorSummary& summary) {
  if (!check_time(m.header.tick, m.header.sim_time_s, gyro_expected_->every, gyro_expected_->every)) {
    reject(summary.gyro_rejected, messages::Reason::bad_timestamp, "gyro", m.header.tick,
           "sim time is not tick * h, or the tick is beyond the run or off the gyro's schedule");
    return false;
  }
  return true;
}

void EstimatorService::Expectation::received(std::uint64_t tick) {
  absent = false;
  if (!heard && tick > next) {
    // The first sample of a source comes first (one writer, reliable, in order): a restarted
    // estimator whose source was restarted too gets that source's durable history from its
    // restart on, and the ticks before it will never come. Expect the source from there.
    next = tick;
  }
  heard = true;
  if (tick == next) {
    next += every;
    while (ahead.erase(next) > 0) {
      next += every;
    }
  } else if (tick > next) {
    ahead.insert(tick);
  }
}

std::uint64_t EstimatorService::Expectation::give_up(std::uint64_t k) {
  const bool alive = !ahead.empty() && *ahead.rbegin() > k;  // it already sent later samples
  std::uint64_t missing = 0;
  while (next <= k) {
    missing += ahead.erase(next) == 0 ? 1 : 0;
    next += every;
  }
  while (ahead.erase(next) > 0) {
    next += every;
  }
  absent = absent || (missing > 0 && !alive);
  return missing;
}

bool EstimatorService::barrier_met(std::uint64_t k) const {
  // Commands: those of the control ticks before k (tick k's own is computed from this estimate).
  return std::all_of(sources_.begin(), sources_.end(), [k](const VectorSource& s) { return s.expected.holds(k); }) &&
         (!gyro_expected_ || gyro_expected_->holds(k)) && (!command_expected_ || k == 0 || command_expected_->holds(k - 1));
}

void EstimatorService::give_up(std::uint64_t k, EstimatorSummary& summary) {
  std::uint64_t missing = 0;
  std::string who;
  for (VectorSource& s : sources_) {
    if (const std::uint64_t n = s.expected.give_up(k); n > 0) {
      missing += n;
      who += " sensor " + std::to_string(s.sensor_id);
    }
  }
  if (gyro_expected_) {
    if (const std::uint64_t n = gyro_expected_->give_up(k); n > 0) {
      missing += n;
      who += " gyro";
    }
  }
  if (command_expected_ && k > 0) {
    if (const std::uint64_t n = command_expected_->give_up(k - 1); n > 0) {
      missing += n;
      who += " commands";
    }
  }
  ++summary.barrier_timeouts;
  summary.measurements_missing += missing;
  if (worth_logging(summary.barrier_timeouts)) {
    log_->warn("lockstep barrier of tick {}: no new input for {} ms; going on without {} measurement(s) of{}, "
               "which are no longer waited for until they send again",
               k, barrier_timeout_.count(), missing, who);
  }
}

void EstimatorService::try_start(const std::vector<estimation::VectorMeasurement>& vectors,
                                 EstimatorSummary& summary) {
  const auto anchor_id = static_cast<int>(sources_[0].sensor_id);
  const auto second_id = static_cast<int>(sources_[1].sensor_id);
  for (std::size_t i = 0; i < vectors.size();) {
    const double t = vectors[i].t_s;
    std::size_t end = i;
    const estimation::VectorMeasurement* a = nullptr;
    const estimation::VectorMeasurement* b = nullptr;
    for (; end < vectors.size() && vectors[end].t_s == t; ++end) {
      a = vectors[end].sensor_id == anchor_id ? &vectors[end] : a;
      b = vectors[end].sensor_id == second_id ? &vectors[end] : b;
    }
    if (a != nullptr && b != nullptr) {
      try {
        const estimation::TriadSolution fix = estimation::triad(a->b_B, b->b_B, a->r_N, b->r_N, a->sigma, b->sigma);
        const double sigma0 = scenario_.estimator.sigma_omega0_rad_s;
        Matrix6d P0 = Matrix6d::Zero();
        P0.topLeftCorner<3, 3>() = fix.covariance_B;
        P0.bottomRightCorner<3, 3>() = sigma0 * sigma0 * Eigen::Matrix3d::Identity();
        const std::uint64_t start_tick = schedule_.tick_of(t);
        if (scenario_.sensors.gyro) {
          const core::GyroConfig& g = *scenario_.sensors.gyro;
          estimation::GyroMekfState s0{t, fix.q_BN, Eigen::Vector3d::Zero(), P0};
          estimation::GyroMekfOptions o;
          o.sigma_v = gyro_arw(g);
          o.sigma_u = g.sigma_u_rad_s2;
          estimation::AsyncGyroEstimatorOptions ao;
          ao.tick_s = schedule_.tick_s();
          ao.max_lag_s = scenario_.estimator.max_lag_s;
          ao.gyro_period_s = g.period_s;
          engine_ = std::make_unique<detail::EstimatorEngine>(detail::EstimatorEngine{
              estimation::AsyncGyroEstimator(estimation::GyroMekf(s0, o), start_tick, ao)});
        } else {
          const estimation::TorqueFreeModel model(scenario_.spacecraft.inertia_B);
          estimation::MekfOptions o;
          o.process_noise_psd = scenario_.estimator.process_noise_q_w;
          estimation::MekfState s0{t, fix.q_BN, Eigen::Vector3d::Zero(), P0};
          estimation::Mekf mekf(estimation::make_propagator(*filter_, model, scenario_.estimator.h_max_s), s0, o);
          estimation::AsyncEstimatorOptions ao;
          ao.max_lag_s = scenario_.estimator.max_lag_s;
          ao.same_stamp_tolerance_s = kStampTolerance_s;
          ao.future_tolerance_s = scenario_.estimator.h_max_s;
          engine_ = std::make_unique<detail::EstimatorEngine>(
              commands_ ? detail::EstimatorEngine{DynamicsFilter(std::move(mekf), ao, lag_ticks_,
                                                                 estimation::InputSchedule(schedule_.tick_s()))}
                        : detail::EstimatorEngine{DynamicsFilter(std::move(mekf), ao, lag_ticks_)});
          pushed_end_ = start_tick;
        }
        start_tick_ = start_tick;
        summary.start_time_s = t;
        const Eigen::Vector4d q = physics::quat_to_xyzw(fix.q_BN);
        log_->info("started from TRIAD of sensors {} and {} at t = {} s (tick {}): q_BN = [{:.6f}, {:.6f}, {:.6f}, "
                   "{:.6f}], attitude sigma {:.3f} deg",
                   anchor_id, second_id, t, start_tick, q.x(), q.y(), q.z(), q.w(),
                   std::sqrt(fix.covariance_B.trace()) * 180.0 / std::numbers::pi);
        return;
      } catch (const std::invalid_argument& e) {
        ++summary.triad_failures;
        log_->warn("TRIAD at t = {} s failed ({}); waiting for the next pair", t, e.what());
      }
    }
    i = end;
  }
}

void EstimatorService::process_output(std::uint64_t k, EstimatorSummary& summary) {
  const double t_k = schedule_.time_of(k);
  const auto due_end = std::stable_partition(pending_.begin(), pending_.end(),
                                             [k](const messages::VectorMeasurement& m) { return m.header.tick <= k; });
  std::vector<messages::VectorMeasurement> due(pending_.begin(), due_end);
  pending_.erase(pending_.begin(), due_end);
  std::sort(due.begin(), due.end(), key_less);
  const auto gyro_end = std::stable_partition(pending_gyro_.begin(), pending_gyro_.end(),
                                              [k](const messages::GyroMeasurement& m) { return m.header.tick <= k; });
  std::vector<messages::GyroMeasurement> due_gyro(pending_gyro_.begin(), gyro_end);
  pending_gyro_.erase(pending_gyro_.begin(), gyro_end);
  std::sort(due_gyro.begin(), due_gyro.end(),
            [](const auto& a, const auto& b) { return a.header.tick < b.header.tick; });

  std::vector<estimation::VectorMeasurement> vectors;
  vectors.reserve(due.size());
  for (const messages::VectorMeasurement& m : due) {
    vectors.push_back(to_filter(m));
  }
  if (!engine_) {
    try_start(vectors, summary);
  }
  if (!engine_) {
    // Keep what a late partner could still complete into a pair; the rest is of no use.
    const double oldest = t_k - scenario_.estimator.max_lag_s;
    for (const messages::VectorMeasurement& m : due) {
      if (m.header.sim_time_s >= oldest) {
        pending_.push_back(m);
      } else {
        ++summary.counters.before_start;
      }
    }
    summary.counters.before_start += due_gyro.size();
    ++summary.outputs_without_estimate;
    if (worth_logging(summary.outputs_without_estimate)) {
      log_->warn("no estimate at tick {}: no TRIAD pair yet", k);
    }
    prune_seen(k);
    return;
  }

  const std::uint64_t failures_before = engine_->counters().filter_failures;
  push_inputs(k);
  // Vector batches before the gyro samples of the same ticks: a batch then waits for the gyro
  // sample that covers it instead of arriving "late" behind it.
  for (std::size_t i = 0; i < vectors.size();) {
    std::size_t end = i;
    while (end < vectors.size() && vectors[end].t_s == vectors[i].t_s) {
      ++end;
    }
    const std::uint64_t tick = due[i].header.tick;
    if (tick <= start_tick_) {
      summary.counters.before_start += end - i;
    } else {
      engine_->submit(std::span(vectors).subspan(i, end - i), tick, t_k);
    }
    i = end;
  }
  // Gyro samples exist only when a gyro is configured, and then the filter is the gyro-driven one.
  if (estimation::AsyncGyroEstimator* gyro = engine_->gyro()) {
    for (const messages::GyroMeasurement& g : due_gyro) {
      if (g.header.tick <= start_tick_) {
        ++summary.counters.before_start;
      } else {
        gyro->submit_gyro(g.header.tick, estimation::GyroMeasurement{g.header.sim_time_s, g.header.seq, g.omega_m_B});
      }
    }
    gyro->advance_to(k);
  }
  const std::uint64_t failures = engine_->counters().filter_failures;
  if (failures != failures_before) {
    const std::string text = "estimator: the filter could not apply input up to tick " + std::to_string(k) +
                             " (" + std::to_string(failures) + " failures so far); last good state kept";
    log_->error("{}", text);
    event_out_.write(
        make_event(messages::EventKind::error, messages::Severity::warning, EventCode::none, text, k, t_k));
  }
  prune_seen(k);

  const std::optional<EngineOutput> out = engine_->output(k, t_k);
  if (!out) {
    ++summary.publish_failures;
    log_->error("no estimate at tick {}: the prediction failed", k);
    return;
  }
  const EstimatorCounters c = engine_->counters();
  const estimation::NisStatistics& nis = engine_->nis();
  messages::AttitudeEstimate e;
  e.header.tick = k;
  e.header.sim_time_s = out->filter_time_s;
  e.q_BN = out->q_BN;
  e.omega_BN_B = out->omega_BN_B;
  e.gyro_bias_B = out->bias_B;
  e.covariance = out->P;
  e.is_prediction = out->is_prediction;
  e.last_nis = nis.last_dof > 0 ? nis.last : 0.0;
  e.nis_dof = nis.last_dof;
  e.updates = c.updates;
  e.measurements_used = c.measurements_used;
  e.measurements_late = c.late_replayed;
  e.measurements_dropped = c.dropped_late + c.duplicates + c.rejected_by_filter + summary.counters.duplicates +
                           total(summary.vector_rejected) + total(summary.gyro_rejected) +
                           vector_in_.stats().rejected_total() + (gyro_in_ ? gyro_in_->stats().rejected_total() : 0);
  if (!estimate_out_.write(e)) {
    ++summary.publish_failures;
    log_->error("estimate of tick {} was not published (refused: {})", k, estimate_out_.stats().refused_total());
    return;
  }
  ++summary.estimates_published;
  summary.predictions_published += out->is_prediction ? 1 : 0;
  summary.last_output_tick = k;
  log_->debug("estimate tick {}{}: |omega| = {:.6f} rad/s, {} updates", k, out->is_prediction ? " (prediction)" : "",
              out->omega_BN_B.norm(), c.updates);
}

void EstimatorService::take_commands(const std::vector<messages::ActuatorCommand>& commands) {
  for (const messages::ActuatorCommand& c : commands) {
    if (!commands_) {
      return;  // known inputs given up (command_history_lost)
    }
    const char* why = nullptr;
    if (c.wheel_torques.size() != static_cast<Eigen::Index>(scenario_.spacecraft.wheels.size())) {
      why = "not one wheel torque per wheel";
    } else if (c.apply_tick > schedule_.last_tick() ||
               std::abs(c.header.sim_time_s - schedule_.time_of(c.header.tick)) > 1e-9 * std::max(1.0, c.header.sim_time_s)) {
      why = "apply tick beyond the run, or sim time is not tick * h";
    }
    if (why != nullptr) {
      if (worth_logging(++commands_refused_)) {
        log_->warn("command of tick {} refused: {}", c.header.tick, why);
      }
      continue;
    }
    if (commands_taken_ == 0 && c.apply_tick > 0) {
      command_history_lost(c.apply_tick);
      return;
    }
    ++commands_taken_;
    if (const std::optional<std::uint64_t> changed = commands_->add(c)) {
      dirty_from_ = std::min(dirty_from_.value_or(*changed), *changed);
    } else if (worth_logging(++commands_refused_)) {
      log_->warn("command for tick {} came after the filter's window (tick {} on): ignored", c.apply_tick,
                 commands_->first_tick());
    }
    command_expected_->received(c.apply_tick);
  }
}

void EstimatorService::command_history_lost(std::uint64_t first_apply_tick) {
  // The wheels' momenta are the sum of every command from the first; without the first ones
  // (a rejoin after the writer's history was pruned, a real-time reader that matched late) they
  // are unknown, and a filter given wrong momenta is worse than a torque-free one.
  log_->warn("the first command received applies at tick {}, not 0: the wheel momenta before it are unknown; "
             "propagating torque-free from here (known inputs off)",
             first_apply_tick);
  commands_.reset();
  command_expected_.reset();
  dirty_from_.reset();
}

void EstimatorService::push_inputs(std::uint64_t k) {
  detail::DynamicsFilter* f = engine_->with_inputs();
  if (f == nullptr || !commands_) {
    return;
  }
  // The ticks before k (an output at t_k or a batch stamped ≤ t_k needs no later one): those not
  // given yet, and those a command changed since.
  const std::uint64_t first = std::max(std::min(dirty_from_.value_or(pushed_end_), pushed_end_), start_tick_);
  dirty_from_.reset();
  if (first >= k) {
    return;
  }
  const std::uint64_t from = std::max(first, commands_->first_tick());
  const std::vector<estimation::KnownInputs> u = commands_->inputs(from, k);
  if (f->set_inputs(from, u) == estimation::SubmitResult::replayed) {
    log_->debug("tick {}: a late command changed the inputs from tick {}: replayed", k, from);
  }
  pushed_end_ = k;
}

void EstimatorService::prune_seen(std::uint64_t k) {
  // Older than any input the filter could still take: a repeat is dropped as late anyway.
  const std::uint64_t keep_from = k > 2 * lag_ticks_ ? k - 2 * lag_ticks_ : 0;
  seen_.erase(seen_.begin(), seen_.lower_bound({keep_from, 0}));
  seen_gyro_.erase(seen_gyro_.begin(), seen_gyro_.lower_bound(keep_from));
  if (commands_) {
    // The filter's own window (its oldest checkpoint) is within max_lag of t_k: half of this.
    commands_->forget_before(std::min(keep_from, pushed_end_));
  }
}

core::Json to_json(const EstimatorSummary& s) { return core::write_fields(s); }

}  // namespace qvsim::services
