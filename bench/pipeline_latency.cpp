#include "pipeline_latency.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "core/tick_schedule.hpp"

namespace qvsim::bench {
namespace {

constexpr double kNsToS = 1e-9;

/// Tick → stamp; for a tick heard more than once the latest stamp (the vector sensors of one
/// tick: the estimator's barrier waits for the last of them). Also counts samples per tick.
struct ByTick final {
  std::map<std::uint64_t, std::int64_t> latest;
  std::map<std::uint64_t, std::size_t> count;
};

template <class Stamp>
ByTick by_tick(const std::vector<Stamp>& series) {
  ByTick out;
  for (const Stamp& s : series) {
    auto [it, fresh] = out.latest.emplace(s.tick, s.wall_ns);
    if (!fresh) {
      it->second = std::max(it->second, s.wall_ns);
    }
    ++out.count[s.tick];
  }
  return out;
}

std::optional<std::int64_t> at(const ByTick& t, std::uint64_t k) {
  const auto it = t.latest.find(k);
  return it == t.latest.end() ? std::nullopt : std::optional<std::int64_t>(it->second);
}

}  // namespace

double quantile(std::vector<double> samples, double q) {
  if (samples.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples.size())));
  const std::size_t i = std::clamp<std::size_t>(rank, 1, samples.size()) - 1;
  std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(i), samples.end());
  return samples[i];
}

Percentiles Percentiles::of(const std::vector<double>& samples) {
  Percentiles p;
  p.count = samples.size();
  p.p50 = quantile(samples, 0.50);
  p.p90 = quantile(samples, 0.90);
  p.p99 = quantile(samples, 0.99);
  p.max = quantile(samples, 1.0);
  return p;
}

bus::BusConfig LatencyMonitor::with(bus::BusConfig config, const char* service, bus::QosSet set) {
  config.service = service;
  config.qos_set = set;
  return config;
}

template <class T>
bus::Reader<T> LatencyMonitor::record(const bus::Bus& bus, std::vector<Stamp> Stamps::*series) {
  return bus.reader<T>(bus::ReaderOptions<T>{[this, series](const T& s) {
                                               const std::lock_guard lock(mutex_);
                                               (stamps_.*series).push_back({s.header.tick, s.header.wall_time_ns});
                                             },
                                             {}});
}

LatencyMonitor::LatencyMonitor(const bus::BusConfig& base, bus::QosSet others)
    : state_bus_(with(base, "bench-state", bus::QosSet::realtime)),
      bus_(with(base, "bench", others)),
      state_in_(record<messages::TruthState>(state_bus_, &Stamps::state)),
      vector_in_(record<messages::VectorMeasurement>(bus_, &Stamps::vector)),
      estimate_in_(record<messages::AttitudeEstimate>(bus_, &Stamps::estimate)),
      command_in_(record<messages::ActuatorCommand>(bus_, &Stamps::command)) {}

LatencyReport LatencyMonitor::report(const core::SimScenario& scenario) const {
  Stamps s;
  {
    const std::lock_guard lock(mutex_);
    s = stamps_;
  }
  const ByTick state = by_tick(s.state);
  const ByTick vector = by_tick(s.vector);
  const ByTick estimate = by_tick(s.estimate);
  const ByTick command = by_tick(s.command);

  const core::TickSchedule schedule(scenario);
  const double h = schedule.tick_s();
  const std::uint64_t last_tick = schedule.last_tick();
  std::vector<std::uint64_t> sensor_every;
  for (std::size_t i = 0; i < scenario.sensors.vectors.size(); ++i) {
    sensor_every.push_back(schedule.vector_every(i));
  }
  const std::uint64_t control_every = schedule.control_every();
  const std::uint64_t state_every = scenario.dynamics.state_publish_every_ticks;

  LatencyReport r;
  r.heard_state = s.state.size();
  r.heard_vector = s.vector.size();
  r.heard_estimate = s.estimate.size();
  r.heard_command = s.command.size();
  for (std::uint64_t k = 1; k < last_tick; ++k) {
    const bool all_due =
        std::all_of(sensor_every.begin(), sensor_every.end(), [k](std::uint64_t n) { return k % n == 0; });
    if (!all_due || k % control_every != 0) {
      continue;
    }
    ++r.chains_expected;
    const auto t_state = at(state, k);
    const auto t_vector = at(vector, k);
    const auto t_estimate = at(estimate, k);
    const auto t_command = at(command, k);
    const auto t_next = at(state, k + state_every);  // the next state published
    const auto n_vectors = vector.count.find(k);
    if (!t_state || !t_vector || !t_estimate || !t_command || !t_next || n_vectors == vector.count.end() ||
        n_vectors->second != sensor_every.size()) {
      continue;
    }
    ++r.chains_complete;
    const auto d = [](std::int64_t a, std::int64_t b) { return static_cast<double>(b - a) * kNsToS; };
    r.state_to_vector_s.push_back(d(*t_state, *t_vector));
    r.vector_to_estimate_s.push_back(d(*t_vector, *t_estimate));
    r.estimate_to_command_s.push_back(d(*t_estimate, *t_command));
    r.state_to_command_s.push_back(d(*t_state, *t_command));
    r.round_trip_s.push_back(d(*t_state, *t_next));
  }
  const auto from = state.latest.lower_bound(last_tick / 10);
  if (from != state.latest.end()) {
    const auto [k0, w0] = *from;
    const auto [k1, w1] = *state.latest.rbegin();
    if (2 * (k1 - k0) >= last_tick && w1 > w0) {
      r.steady_speed = static_cast<double>(k1 - k0) * h / (static_cast<double>(w1 - w0) * kNsToS);
    }
  }
  return r;
}

StateLateness LatencyMonitor::state_lateness(double tick_s, std::uint64_t state_every) const {
  ByTick state;
  {
    const std::lock_guard lock(mutex_);
    state = by_tick(stamps_.state);
  }
  StateLateness out;
  out.ticks = state.latest.size();
  if (state.latest.empty()) {
    return out;
  }
  const auto offset = [tick_s](std::uint64_t k, std::int64_t wall_ns) {
    return static_cast<double>(wall_ns) * kNsToS - static_cast<double>(k) * tick_s;
  };
  double zero = std::numeric_limits<double>::infinity();
  for (const auto& [k, wall] : state.latest) {
    zero = std::min(zero, offset(k, wall));
  }
  std::optional<std::uint64_t> previous;
  double stall = 0.0;
  for (const auto& [k, wall] : state.latest) {
    const double late = offset(k, wall) - zero;
    const bool consecutive = previous && *previous + state_every == k;
    if (stall > 0.0 && (!consecutive || late <= tick_s)) {
      out.stall_sizes_s.push_back(stall);
      stall = 0.0;
    }
    if (late > tick_s) {
      ++out.late_ticks;
      if (stall == 0.0) {
        out.stall_ticks.push_back(k);
      }
      stall = std::max(stall, late);
    }
    previous = k;
  }
  if (stall > 0.0) {
    out.stall_sizes_s.push_back(stall);
  }
  out.stalls = out.stall_sizes_s.size();
  for (const double s : out.stall_sizes_s) {
    out.longest_stall_s = std::max(out.longest_stall_s, s);
  }
  return out;
}

}  // namespace qvsim::bench
