#include "launch/fault_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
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

/// A service's DIR/<name>.json, if it wrote one that reads as JSON (a service killed while
/// writing leaves a broken file: its counters are then missing, as if it wrote none).
std::optional<core::Json> load_summary(const std::string& dir, const std::string& name) {
  try {
    return core::read_json_file_if_present(std::filesystem::path(dir) / (name + ".json"));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

/// The services' summary files of one run, each read at most once (a run's faults share them).
class ServiceFiles final {
 public:
  explicit ServiceFiles(std::string dir) : dir_(std::move(dir)) {}
  const std::optional<core::Json>& of(const std::string& name) {
    auto it = files_.find(name);
    if (it == files_.end()) {
      it = files_.emplace(name, load_summary(dir_, name)).first;
    }
    return it->second;
  }

 private:
  std::string dir_;
  std::map<std::string, std::optional<core::Json>> files_;
};

/// Copies the listed counters of `node` under `prefix` (those that exist) into `out`.
void copy_counters(core::Json& out, const std::optional<core::Json>& node, std::initializer_list<std::string> prefix,
                   std::initializer_list<const char*> names) {
  if (!node) {
    return;
  }
  core::Json::json_pointer at;
  for (const std::string& p : prefix) {
    at /= p;
  }
  for (const char* n : names) {
    if (const core::Json::json_pointer counter = at / n; node->contains(counter) && node->at(counter).is_number()) {
      out[n] = static_cast<std::int64_t>(std::llround(node->at(counter).get<double>()));
    }
  }
}

/// Copies what `service`'s summary counts of its inputs into `out`; false for a service that
/// counts none (the sensors).
bool copy_input_counters(core::Json& out, ServiceId service, ServiceFiles& files) {
  const auto& file = files.of(name_of(service));
  switch (service) {
    case ServiceId::dynamics:
      copy_counters(out, file, {}, {"commands_accepted", "commands_applied", "commands_late", "stale_command_ticks"});
      return true;
    case ServiceId::estimator:
      copy_counters(out, file, {"counters"},
                    {"measurements_used", "late_replayed", "gyro_late_replayed", "dropped_late", "duplicates"});
      copy_counters(out, file, {}, {"measurements_missing", "barrier_timeouts"});
      return true;
    case ServiceId::controller:
      copy_counters(out, file, {}, {"inputs_used", "inputs_out_of_order", "stale_inputs", "safe_entries"});
      return true;
    case ServiceId::sensors: break;
  }
  return false;
}

/// The services' own counters of what fault `f` did (topic and loss faults).
core::Json outcome_json(const FaultRecord& f, ServiceFiles& files) {
  core::Json out = core::Json::object();
  const auto& recorder = files.of("recorder");
  if (messages::is_topic_fault(f.spec.type)) {
    core::Json shim = core::Json::object();
    copy_counters(shim, files.of(f.spec.target), {"fault_shim", "faults", std::to_string(f.fault_id)},
                  {"routed", "dropped", "delayed", "duplicated", "reordered", "discarded"});
    out["shim"] = shim;
    core::Json receivers = core::Json::object();
    core::Json rec = core::Json::object();
    copy_counters(rec, recorder, {"topics", f.spec.topic}, {"messages", "lost", "missing_allowed", "late", "duplicates"});
    receivers["recorder"] = rec;
    // The consumers are the services that take the topic as an input (messages/topology.hpp);
    // each with what its summary counts of its inputs.
    if (const std::optional<messages::TopicId> topic = messages::topic_from_name(f.spec.topic)) {
      for (const ServiceId service : messages::kServiceIds) {
        if (messages::subscribes(service, *topic)) {
          core::Json consumer = core::Json::object();
          if (copy_input_counters(consumer, service, files)) {
            receivers[name_of(service)] = consumer;
          }
        }
      }
    }
    out["receivers"] = receivers;
  } else if (f.spec.type == messages::FaultKind::loss) {
    copy_counters(out, files.of(name_of(ServiceId::controller)), {}, {"commands_published"});
    copy_counters(out, files.of(name_of(ServiceId::dynamics)), {}, {"commands_accepted", "commands_applied"});
    core::Json rec = core::Json::object();
    copy_counters(rec, recorder, {"topics", "qvsim/command"}, {"messages", "lost", "late", "duplicates"});
    out["recorder_command"] = rec;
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
                                       const std::string& out_dir) const {
  core::Json out = core::Json::object();
  ServiceFiles files(out_dir);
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
      j.update(outcome_json(f, files));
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
        j.update(outcome_json(f, files));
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
