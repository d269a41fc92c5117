#include "launch/fault_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <map>
#include <utility>

#include <fmt/format.h>

#include "messages/topology.hpp"

namespace qvsim::launch {
namespace {

using core::FaultSpec;
using messages::ServiceId;
using Clock = ObservedRun::Clock;

std::string name_of(ServiceId service) { return std::string(messages::service_name(service)); }

double seconds_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

/// What `service`'s summary counts of its input `topic`; false for a service that counts none (the
/// sensors) or wrote no summary.
bool input_counters(core::Json& out, ServiceId service, messages::TopicId topic, const ServiceReports& reports) {
  switch (service) {
    case ServiceId::dynamics:
      if (const auto& d = reports.dynamics) {
        out = {{"commands_accepted", d->commands_accepted}, {"commands_applied", d->commands_applied},
               {"commands_late", d->commands_late}, {"stale_command_ticks", d->stale_command_ticks}};
        return true;
      }
      return false;
    case ServiceId::estimator:
      if (const auto& e = reports.estimator; e && topic == messages::TopicId::command) {  // known inputs
        out = {{"commands_taken", e->commands_taken}, {"commands_refused", e->commands_refused},
               {"input_replays", e->input_replays}, {"inputs_too_late", e->inputs_too_late}};
        return true;
      } else if (e) {
        out = {{"measurements_used", e->counters.measurements_used}, {"late_replayed", e->counters.late_replayed},
               {"gyro_late_replayed", e->counters.gyro_late_replayed}, {"dropped_late", e->counters.dropped_late},
               {"duplicates", e->counters.duplicates}, {"measurements_missing", e->measurements_missing},
               {"barrier_timeouts", e->barrier_timeouts}};
        return true;
      }
      return false;
    case ServiceId::controller:
      if (const auto& c = reports.controller) {
        out = {{"inputs_used", c->inputs_used}, {"inputs_out_of_order", c->inputs_out_of_order},
               {"stale_inputs", c->stale_inputs}, {"safe_entries", c->safe_entries}};
        return true;
      }
      return false;
    case ServiceId::sensors: break;
  }
  return false;
}

/// The recorder's counters of `topic` (none without its summary or the topic).
core::Json recorder_counters(const ServiceReports& reports, const std::string& topic) {
  if (!reports.recorder) {
    return core::Json::object();
  }
  const auto it = reports.recorder->topics.find(topic);
  if (it == reports.recorder->topics.end()) {
    return core::Json::object();
  }
  const services::TopicRecord& t = it->second;
  return {{"messages", t.messages}, {"lost", t.lost}, {"missing_allowed", t.missing_allowed}, {"late", t.late},
          {"duplicates", t.duplicates}};
}

/// The services' own counters of what fault `f` did (topic and loss faults).
core::Json outcome_json(const FaultRecord& f, const ServiceReports& reports) {
  core::Json out = core::Json::object();
  if (messages::is_topic_fault(f.spec.type)) {
    core::Json shim = core::Json::object();
    if (const auto& listener = reports.of(f.spec.target).fault_shim) {
      if (const auto it = listener->faults.find(std::to_string(f.fault_id)); it != listener->faults.end()) {
        shim = core::write_fields(it->second);
      }
    }
    out["shim"] = shim;
    core::Json receivers = core::Json::object();
    receivers[std::string(messages::kRecorderName)] = recorder_counters(reports, f.spec.topic);
    // The consumers are the services that take the topic as an input (messages/topology.hpp);
    // each with what its summary counts of its inputs.
    if (const std::optional<messages::TopicId> topic = messages::topic_from_name(f.spec.topic)) {
      for (const ServiceId service : messages::kServiceIds) {
        if (core::Json consumer; messages::subscribes(service, *topic) && input_counters(consumer, service, *topic, reports)) {
          receivers[name_of(service)] = consumer;
        }
      }
    }
    out["receivers"] = receivers;
  } else if (f.spec.type == messages::FaultKind::loss) {
    if (reports.controller) {
      out["commands_published"] = reports.controller->commands_published;
    }
    if (reports.dynamics) {
      out["commands_accepted"] = reports.dynamics->commands_accepted;
      out["commands_applied"] = reports.dynamics->commands_applied;
    }
    core::Json command = recorder_counters(reports, std::string(messages::topic_name(messages::TopicId::command)));
    command.erase("missing_allowed");
    out["recorder_command"] = command;
  }
  return out;
}

}  // namespace

double watchdog_bound_s(const std::deque<Clock::time_point>& arrivals, Clock::time_point before) {
  double largest = 0.0;
  for (std::size_t i = 1; i < arrivals.size(); ++i) {
    if (arrivals[i] <= before && arrivals[i - 1] >= before - kWatchdogHistory) {
      largest = std::max(largest, seconds_between(arrivals[i - 1], arrivals[i]));
    }
  }
  return std::max(kWatchdogMinS, kWatchdogGapFactor * largest);
}

std::optional<double> silence_detected_after_s(const std::deque<Clock::time_point>& arrivals, double bound_s,
                                               Clock::time_point since, Clock::time_point now) {
  Clock::time_point previous = since;
  for (const Clock::time_point a : arrivals) {
    if (a <= since) {
      previous = a;
      continue;
    }
    if (seconds_between(previous, a) > bound_s) {
      break;  // the first silence: the stream may be back, it was detectable all the same
    }
    previous = a;
  }
  if (seconds_between(previous, now) > bound_s) {
    return seconds_between(since, previous) + bound_s;
  }
  return std::nullopt;
}

std::optional<double> reconverged_after_s(std::vector<std::pair<double, double>> errors, double from_sim_s,
                                          double until_sim_s, double threshold_deg) {
  std::erase_if(errors, [&](const auto& e) { return e.first < from_sim_s || e.first >= until_sim_s; });
  std::stable_sort(errors.begin(), errors.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t first_good = errors.size();
  while (first_good > 0 && errors[first_good - 1].second < threshold_deg) {
    --first_good;
  }
  if (first_good == errors.size()) {
    return std::nullopt;
  }
  return errors[first_good].first - from_sim_s;
}

double sigma_at(const std::vector<std::pair<double, double>>& sigmas, double t_sim_s) {
  double out = 0.0;
  for (const auto& [t, sigma] : sigmas) {
    if (t <= t_sim_s) {
      out = sigma;
    }
  }
  return out;
}

double sigma_max_between(const std::vector<std::pair<double, double>>& sigmas, double from_sim_s,
                         std::optional<double> to_sim_s) {
  double out = std::nan("");  // no estimate in the interval (a dead estimator)
  for (const auto& [t, sigma] : sigmas) {
    if (t >= from_sim_s && (!to_sim_s || t <= *to_sim_s)) {
      out = std::isnan(out) ? sigma : std::max(out, sigma);
    }
  }
  return out;
}

std::deque<Clock::time_point> WatchedStream::arrivals(const ObservedRun& run) const {
  switch (source) {
    case Source::truth: return run.truth_arrivals();
    case Source::estimate: return run.estimate_arrivals();
    case Source::status: break;
  }
  return run.status_arrivals(service);
}

void FaultMetrics::start(std::size_t index, const FaultRecord& f, const ObservedRun& run) {
  if (measured_.size() <= index) {
    measured_.resize(index + 1);
  }
  FaultMeasurement& m = measured_[index];
  m = FaultMeasurement{};
  m.sigma_before_deg = sigma_at(run.attitude_sigmas(), f.injected_sim_s);
  // The watchdog's streams and bounds, from their behaviour before the fault.
  const std::vector<WatchedStream> streams = {
      {WatchedStream::Source::truth, "", "truth", 0.0},
      {WatchedStream::Source::estimate, "", "estimate", 0.0},
      {WatchedStream::Source::status, f.spec.target, f.spec.target + " status", 0.0}};
  for (WatchedStream w : streams) {
    const auto arrivals = w.arrivals(run);
    w.bound_s = watchdog_bound_s(arrivals, f.injected_at);
    if (!arrivals.empty() && seconds_between(arrivals.back(), f.injected_at) <= w.bound_s) {
      m.watches.push_back(w);  // alive at the injection: its silence means something
    }
  }
  if (messages::is_network_fault(f.spec.type)) {
    m.status_before = run.status_stats();
  }
}

const FaultMeasurement& FaultMetrics::measurement(std::size_t index) const {
  static const FaultMeasurement kNone;
  return index < measured_.size() ? measured_[index] : kNone;
}

std::vector<FaultNews> FaultMetrics::track(const std::vector<FaultRecord>& faults, Clock::time_point now,
                                           const ObservedRun& run) {
  std::vector<FaultNews> news;
  for (std::size_t i = 0; i < faults.size() && i < measured_.size(); ++i) {
    const FaultRecord& f = faults[i];
    if (!f.injected || f.lost || !f.skipped.empty() || messages::is_topic_fault(f.spec.type)) {
      continue;  // a topic fault's effects are counted by its receivers (to_json)
    }
    if (f.spec.type == messages::FaultKind::partition) {
      track_network(f, measured_[i], now, run, news);
    }
    track_fault(f, measured_[i], now, run, news);
  }
  return news;
}

void FaultMetrics::track_network(const FaultRecord& f, FaultMeasurement& m, Clock::time_point now,
                                 const ObservedRun& run, std::vector<FaultNews>& news) {
  const bus::ReaderStats stats = run.status_stats();
  const double since = seconds_between(f.injected_at, now);
  if (!m.liveliness_lost_s && stats.writers_alive < m.status_before.writers_alive) {
    m.liveliness_lost_s = since;
  }
  if (!m.unmatched_s && stats.matched_writers < m.status_before.matched_writers) {
    m.unmatched_s = since;
  }
  if (f.back_at && !m.rematched_s && (m.liveliness_lost_s || m.unmatched_s) &&
      stats.matched_writers >= m.status_before.matched_writers && stats.writers_alive >= m.status_before.writers_alive) {
    m.rematched_s = seconds_between(*f.back_at, now);
    news.push_back({messages::EventKind::resumed, messages::EventCode::recovered,
                    fmt::format("fault '{}': every status writer matched and alive again {:.3f} s after the heal",
                                f.spec.name, *m.rematched_s)});
  }
}

void FaultMetrics::track_fault(const FaultRecord& f, FaultMeasurement& m, Clock::time_point now,
                               const ObservedRun& run, std::vector<FaultNews>& news) {
  const auto truth = run.truth_arrivals();
  const auto estimates = run.estimate_arrivals();
  if (!m.detection_s) {
    std::optional<double> first;
    std::string by;
    for (const MonitorEvent& e : run.service_events()) {
      if (e.received >= f.injected_at) {
        first = seconds_between(f.injected_at, e.received);
        by = "event from " + e.source + ": " + e.text;
        break;
      }
    }
    for (const WatchedStream& w : m.watches) {
      const std::optional<double> silent_at = silence_detected_after_s(w.arrivals(run), w.bound_s, f.injected_at, now);
      if (silent_at && (!first || *silent_at < *first)) {
        first = std::max(0.0, *silent_at);
        by = fmt::format("watchdog: {} silent for {:.3f} s", w.name, w.bound_s);
      }
    }
    if (first) {
      m.detection_s = first;
      m.detected_by = by;
      news.push_back({messages::EventKind::fault, messages::EventCode::detected,
                      fmt::format("fault '{}' detected after {:.3f} s ({})", f.spec.name, *first, by)});
    }
  }
  if (f.back_at && !m.recovery_s) {
    bool flowing = !truth.empty() && truth.back() > *f.back_at && !estimates.empty() && estimates.back() > *f.back_at;
    if (f.spec.type == messages::FaultKind::partition) {
      // The cut-off host's writers must be back too (the streams above may never have stopped).
      flowing = flowing && (m.rematched_s || (!m.liveliness_lost_s && !m.unmatched_s));
    }
    bool estimate_good = true;
    if (const auto target = messages::service_from_name(f.spec.target);
        target == ServiceId::estimator || target == ServiceId::sensors) {
      const auto errors = run.attitude_errors();
      estimate_good = std::any_of(errors.begin(), errors.end(), [&](const auto& e) {
        return e.first > f.back_sim_s && e.second < kFaultConvergedDeg;
      });
    }
    if (flowing && estimate_good) {
      m.recovery_s = seconds_between(f.injected_at, now);
      news.push_back({messages::EventKind::resumed, messages::EventCode::recovered,
                      fmt::format("fault '{}': recovered {:.3f} s after the injection", f.spec.name, *m.recovery_s)});
    }
  }
}

std::optional<double> FaultMetrics::reconverged_sim_s(const std::vector<FaultRecord>& faults, std::size_t index,
                                                      const ObservedRun& run) const {
  const FaultRecord& f = faults[index];
  if (!f.back_at) {
    return std::nullopt;
  }
  double window_end = std::numeric_limits<double>::infinity();  // the next fault's injection
  for (const FaultRecord& other : faults) {
    if (other.injected && other.injected_sim_s > f.injected_sim_s) {
      window_end = std::min(window_end, other.injected_sim_s);
    }
  }
  return reconverged_after_s(run.attitude_errors(), f.back_sim_s, window_end, kFaultConvergedDeg);
}

core::Json FaultMetrics::to_json(const std::vector<FaultRecord>& faults, const ObservedRun& run,
                                 const ServiceReports& reports) const {
  core::Json out = core::Json::object();
  const auto opt = [](const std::optional<double>& v) { return v.value_or(std::nan("")); };
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultRecord& f = faults[i];
    const FaultMeasurement& m = measurement(i);
    core::Json j = core::Json::object();
    j["type"] = messages::fault_kind_name(f.spec.type);
    j["target"] = f.spec.target;
    j["at_s"] = f.spec.at_s;
    j["fault_id"] = f.fault_id;
    j["runtime"] = f.runtime;
    j["injected"] = f.injected;
    if (!f.skipped.empty()) {
      j["skipped"] = f.skipped;
    }
    if (f.spec.type == messages::FaultKind::kill) {
      j["restart_after_s"] = opt(f.spec.restart_after_s);
    } else {
      j["duration_s"] = f.spec.duration_s;
    }
    if (messages::is_topic_fault(f.spec.type)) {
      j["topic"] = f.spec.topic;
      j["armed"] = f.armed;
      if (f.spec.type == messages::FaultKind::delay) {
        j["delay_s"] = f.spec.delay_s;
      } else {
        j["probability"] = f.spec.probability;
      }
      if (f.injected) {
        j["time_s"] = f.injected_sim_s;
      }
      j.update(outcome_json(f, reports));
      out[f.spec.name] = j;
      continue;
    }
    if (f.spec.type == messages::FaultKind::loss) {
      j["peer"] = f.spec.peer;
      j["percent"] = 100.0 * f.spec.probability;
    }
    if (f.injected && f.skipped.empty()) {
      const auto sigmas = run.attitude_sigmas();
      j["time_s"] = f.injected_sim_s;
      j["detection_latency_s"] = opt(m.detection_s);
      j["detected_by"] = m.detected_by;
      j["back_after_s"] = f.back_at ? seconds_between(f.injected_at, *f.back_at) : std::nan("");
      j["back_sim_s"] = f.back_at ? f.back_sim_s : std::nan("");
      j["recovery_s"] = opt(m.recovery_s);
      j["reconverged_sim_s"] = opt(reconverged_sim_s(faults, i, run));
      j["attitude_sigma_deg_before"] = m.sigma_before_deg;
      const std::optional<double> back_sim_s = f.back_at ? std::optional<double>(f.back_sim_s) : std::nullopt;
      j["attitude_sigma_deg_max_during"] = sigma_max_between(sigmas, f.injected_sim_s, back_sim_s);
      j["service_lost"] = f.lost;
      if (messages::is_network_fault(f.spec.type)) {
        j["dropped_packets"] = f.dropped_packets;
        j.update(outcome_json(f, reports));
      }
      if (f.spec.type == messages::FaultKind::partition) {
        j["liveliness_lost_after_s"] = opt(m.liveliness_lost_s);
        j["unmatched_after_s"] = opt(m.unmatched_s);
        j["rematched_after_heal_s"] = opt(m.rematched_s);
      }
    }
    out[f.spec.name] = j;
  }
  return out;
}

}  // namespace qvsim::launch
