#include "launch/fault_supervisor.hpp"

#include "common/run_events.hpp"

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

namespace qvsim::launch {
namespace {

using core::FaultSpec;
using Clock = std::chrono::steady_clock;

/// Error below which an estimate counts as converged (the requirement's 1°, as in run_command).
constexpr double kConvergedDeg = 1.0;
/// The watchdog learns each stream's normal gaps from this much history before the fault ...
constexpr std::chrono::seconds kWatchdogHistory{10};
/// ... and never fires on a silence shorter than this.
constexpr double kWatchdogMinS = 0.1;
constexpr double kWatchdogGapFactor = 3.0;

double seconds_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

const char* type_name(FaultSpec::Type t) { return core::fault_type_name(t); }

messages::FaultKind kind_of(FaultSpec::Type t) {
  switch (t) {
    case FaultSpec::Type::delay: return messages::FaultKind::delay;
    case FaultSpec::Type::drop: return messages::FaultKind::drop;
    case FaultSpec::Type::duplicate: return messages::FaultKind::duplicate;
    case FaultSpec::Type::reorder: return messages::FaultKind::reorder;
    case FaultSpec::Type::kill: return messages::FaultKind::kill;
    case FaultSpec::Type::pause: return messages::FaultKind::pause;
    case FaultSpec::Type::loss: return messages::FaultKind::loss;
    case FaultSpec::Type::partition: break;
  }
  return messages::FaultKind::partition;
}

bool is_service(const std::string& name) {
  return name == "dynamics" || name == "sensors" || name == "estimator" || name == "controller";
}

Clock::time_point after(Clock::time_point t, double s) {
  if (s <= 0.0 || !std::isfinite(s)) {
    return Clock::time_point::max();  // until cleared (or the end of the run)
  }
  return t + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

/// A service's DIR/<name>.json, if it wrote one.
std::optional<YAML::Node> load_summary(const std::string& dir, const std::string& name) {
  try {
    return YAML::LoadFile((std::filesystem::path(dir) / (name + ".json")).string());
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

/// Copies the listed counters of `node` under `prefix` (those that exist) into `out`.
void copy_counters(core::JsonObject& out, const std::optional<YAML::Node>& node,
                   std::initializer_list<std::string> prefix, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    std::vector<std::string> keys(prefix);
    keys.emplace_back(n);
    std::optional<double> v;
    if (node) {
      std::vector<YAML::Node> path{*node};
      bool ok = true;
      for (const std::string& k : keys) {
        if (!path.back().IsMap() || !path.back()[k]) {
          ok = false;
          break;
        }
        path.push_back(path.back()[k]);
      }
      if (ok) {
        try {
          v = path.back().as<double>();
        } catch (const std::exception&) {
        }
      }
    }
    if (v) {
      out.set(n, static_cast<std::int64_t>(std::llround(*v)));
    }
  }
}

}  // namespace

FaultSupervisor::FaultSupervisor(const core::SimScenario& scenario, const bus::Bus& bus, const RunMonitor& monitor,
                                 const Deployment* deployment, std::string out_dir)
    : scenario_(scenario),
      monitor_(monitor),
      deployment_(deployment),
      out_dir_(std::move(out_dir)),
      event_out_(bus.writer<messages::Event>()),
      fault_out_(bus.writer<messages::FaultCommand>()),
      fault_in_(bus.reader<messages::FaultCommand>({[this](const messages::FaultCommand& c) {
                                                      if (c.header.source == "launcher" || messages::is_topic_fault(c.kind)) {
                                                        return;  // our own, or the services' to apply
                                                      }
                                                      const std::lock_guard lock(inbox_mutex_);
                                                      inbox_.push_back(c);
                                                    },
                                                    nullptr})),
      hold_in_(bus.reader<messages::Event>({[this](const messages::Event& e) {
                                              if (e.header.source == "dynamics" &&
                                                  e.code == static_cast<std::uint32_t>(services::EventCode::fault_hold)) {
                                                const std::lock_guard lock(inbox_mutex_);
                                                holds_.insert(e.header.tick);
                                              }
                                            },
                                            nullptr})) {
  for (std::size_t i = 0; i < scenario.faults.size(); ++i) {
    Tracked f;
    f.spec = scenario.faults[i];
    f.hold_tick = core::lockstep_fault_tick(scenario, f.spec);
    f.fault_id = i + 1;
    faults_.push_back(f);
  }
  if (deployment_) {
    net_.emplace(*deployment_);
  }
}

void FaultSupervisor::publish(messages::EventKind kind, FaultEventCode code, const std::string& text) {
  process::print_line("[qvsim run] " + text);
  const MonitorProgress p = monitor_.progress();
  messages::Event e;
  e.header.tick = p.last_tick.value_or(0);
  e.header.sim_time_s = p.sim_time_s;
  e.kind = kind;
  e.severity = kind == messages::EventKind::error ? messages::Severity::error
               : kind == messages::EventKind::fault ? messages::Severity::warning
                                                     : messages::Severity::info;
  e.code = static_cast<std::uint32_t>(code);
  e.text = text.substr(0, messages::kMaxEventTextChars);
  event_out_.write(e);
}

bool FaultSupervisor::pending(const ServiceSlot& slot) const {
  return std::any_of(pending_.begin(), pending_.end(), [&](const Pending& p) { return p.service == slot.name; });
}

bool FaultSupervisor::on_exit(ServiceSlot& slot, int code, bool run_over) {
  slot.last_exit_code = code;
  const Clock::time_point now = Clock::now();
  const auto planned = std::find_if(kill_fault_of_.begin(), kill_fault_of_.end(),
                                    [&](const auto& entry) { return entry.first == slot.name; });
  const core::SupervisionConfig& policy = scenario_.supervision;
  const auto backoff = [&] {
    return std::min(policy.backoff_max_s, policy.backoff_s * std::pow(2.0, static_cast<double>(slot.restarts)));
  };
  const auto due_in = [&](double s) {
    return now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  };
  if (planned != kill_fault_of_.end()) {
    const std::size_t index = planned->second;
    kill_fault_of_.erase(planned);
    Tracked& f = faults_[index];
    if (run_over) {
      return true;
    }
    if (f.spec.restart_after_s) {
      pending_.push_back(Pending{slot.name, f.injected_at + std::chrono::duration_cast<Clock::duration>(
                                                                std::chrono::duration<double>(*f.spec.restart_after_s)),
                                 false, index});
    } else if (policy.restart_on_failure && slot.restarts < policy.max_restarts) {
      pending_.push_back(Pending{slot.name, due_in(backoff()), false, index});
    } else {
      f.dead = true;  // the run goes on without it (real time) or stops at a lockstep bound
    }
    return true;
  }
  if (code == 0 || run_over) {
    return false;  // the end of its run
  }
  if (!policy.restart_on_failure) {
    return false;
  }
  if (slot.restarts >= policy.max_restarts) {
    publish(messages::EventKind::error, FaultEventCode::gave_up,
            fmt::format("{} exited with code {}; {} restarts used, not restarting", slot.name, code, slot.restarts));
    return false;
  }
  const double delay_s = backoff();
  publish(messages::EventKind::fault, FaultEventCode::detected,
          fmt::format("{} exited with code {}; restart {} in {:.2f} s", slot.name, code, slot.restarts + 1, delay_s));
  pending_.push_back(Pending{slot.name, due_in(delay_s), false, std::nullopt});
  return true;
}

void FaultSupervisor::inject(Tracked& f, std::size_t index, std::vector<ServiceSlot>& slots,
                             std::optional<double> at_sim_s) {
  f.injected = true;
  f.injected_at = Clock::now();
  f.injected_sim_s = at_sim_s.value_or(monitor_.progress().sim_time_s);
  const auto sigmas = monitor_.attitude_sigmas();
  for (const auto& [t, sigma] : sigmas) {
    if (t <= f.injected_sim_s) {
      f.sigma_before_deg = sigma;
    }
  }
  // The watchdog's streams and bounds, from their behaviour before the fault.
  std::vector<Tracked::Watch> watches = {
      {"truth", [this] { return monitor_.truth_arrivals(); }, 0.0},
      {"estimate", [this] { return monitor_.estimate_arrivals(); }, 0.0},
      {f.spec.target + " status", [this, target = f.spec.target] { return monitor_.status_arrivals(target); }, 0.0}};
  for (Tracked::Watch& w : watches) {
    const auto arrivals = w.arrivals();
    w.bound_s = watchdog_bound_s(arrivals, f.injected_at);
    if (!arrivals.empty() && seconds_between(arrivals.back(), f.injected_at) <= w.bound_s) {
      f.watches.push_back(w);  // alive at the injection: its silence means something
    }
  }
  if (core::is_topic_fault(f.spec.type)) {
    arm_topic_faults();
    publish(messages::EventKind::fault, FaultEventCode::injected,
            fmt::format("fault '{}': {} on {} {} from sim {:.2f} s for {} s of sim time ({}; applied by {}'s shim by "
                        "sample tick)",
                        f.spec.name, type_name(f.spec.type), f.spec.target, f.spec.topic, f.spec.at_s, f.spec.duration_s,
                        f.spec.type == FaultSpec::Type::delay ? fmt::format("{} s", f.spec.delay_s)
                                                              : fmt::format("p = {}", f.spec.probability),
                        f.spec.target));
    return;
  }
  if (core::is_network_fault(f.spec.type)) {
    inject_network(f, index);
    return;
  }
  const auto slot = std::find_if(slots.begin(), slots.end(), [&](const ServiceSlot& s) { return s.name == f.spec.target; });
  if (slot == slots.end() || !slot->child || slot->child->poll() || pending(*slot)) {
    publish(messages::EventKind::fault, FaultEventCode::injected,
            fmt::format("fault '{}': {} {} skipped: not running", f.spec.name, type_name(f.spec.type), f.spec.target));
    f.dead = true;
    return;
  }
  if (f.spec.type == FaultSpec::Type::kill) {
    kill_fault_of_.emplace_back(f.spec.target, index);
    slot->child->signal(SIGKILL);
    publish(messages::EventKind::fault, FaultEventCode::injected,
            fmt::format("fault '{}': kill (SIGKILL) {} at sim {:.2f} s{}", f.spec.name, f.spec.target, f.injected_sim_s,
                        f.spec.restart_after_s ? fmt::format(", restart after {} s", *f.spec.restart_after_s) : ""));
  } else {
    slot->child->signal(SIGSTOP);
    pending_.push_back(Pending{f.spec.target, after(f.injected_at, f.spec.duration_s), true, index});
    publish(messages::EventKind::fault, FaultEventCode::injected,
            fmt::format("fault '{}': pause (SIGSTOP) {} at sim {:.2f} s {}", f.spec.name, f.spec.target,
                        f.injected_sim_s,
                        f.spec.duration_s > 0.0 ? fmt::format("for {} s", f.spec.duration_s) : "until cleared"));
  }
}

void FaultSupervisor::restart(ServiceSlot& slot, std::optional<std::size_t> fault) {
  slot.child.reset();  // reaped already; joins its log pump
  // A lockstep kill held the loop at its tick: the new process joins there (the dynamics resumes
  // from its checkpoint of that tick instead).
  const std::optional<std::uint64_t> rejoin =
      fault && slot.name != "dynamics" ? faults_[*fault].hold_tick : std::nullopt;
  slot.child = slot.spawn(slot.name == "dynamics", rejoin);
  ++slot.restarts;
  if (fault) {
    faults_[*fault].back_at = Clock::now();
    faults_[*fault].back_sim_s = monitor_.progress().sim_time_s;
  }
  publish(messages::EventKind::resumed, FaultEventCode::restarted,
          fmt::format("{} restarted (restart {}{})", slot.name, slot.restarts,
                      slot.name == "dynamics" ? ", resuming from its checkpoint" : ""));
}

double FaultSupervisor::watchdog_bound_s(const std::deque<Clock::time_point>& arrivals, Clock::time_point before) const {
  double largest = 0.0;
  for (std::size_t i = 1; i < arrivals.size(); ++i) {
    if (arrivals[i] <= before && arrivals[i - 1] >= before - kWatchdogHistory) {
      largest = std::max(largest, seconds_between(arrivals[i - 1], arrivals[i]));
    }
  }
  return std::max(kWatchdogMinS, kWatchdogGapFactor * largest);
}

void FaultSupervisor::track(Tracked& f, std::size_t index) {
  const Clock::time_point now = Clock::now();
  const auto truth = monitor_.truth_arrivals();
  const auto estimates = monitor_.estimate_arrivals();
  if (!f.detection_s) {
    std::optional<double> first;
    std::string by;
    for (const MonitorEvent& e : monitor_.service_events()) {
      if (e.received >= f.injected_at) {
        first = seconds_between(f.injected_at, e.received);
        by = "event from " + e.source + ": " + e.text;
        break;
      }
    }
    for (const Tracked::Watch& w : f.watches) {
      // The first silence longer than the bound since the injection (the stream may be back).
      std::optional<double> silent_at;
      Clock::time_point previous = f.injected_at;
      for (const Clock::time_point a : w.arrivals()) {
        if (a <= f.injected_at) {
          previous = a;
          continue;
        }
        if (seconds_between(previous, a) > w.bound_s) {
          break;
        }
        previous = a;
      }
      if (seconds_between(previous, now) > w.bound_s) {
        silent_at = seconds_between(f.injected_at, previous) + w.bound_s;
      }
      if (silent_at && (!first || *silent_at < *first)) {
        first = std::max(0.0, *silent_at);
        by = fmt::format("watchdog: {} silent for {:.3f} s", w.stream, w.bound_s);
      }
    }
    if (first) {
      f.detection_s = first;
      f.detected_by = by;
      publish(messages::EventKind::fault, FaultEventCode::detected,
              fmt::format("fault '{}' detected after {:.3f} s ({})", f.spec.name, *first, by));
    }
  }
  if (f.back_at && !f.recovery_s) {
    bool flowing = !truth.empty() && truth.back() > *f.back_at && !estimates.empty() && estimates.back() > *f.back_at;
    if (f.spec.type == FaultSpec::Type::partition) {
      // The cut-off host's writers must be back too (the streams above may never have stopped).
      flowing = flowing && (f.rematched_s || (!f.liveliness_lost_s && !f.unmatched_s));
    }
    bool estimate_good = true;
    if (f.spec.target == "estimator" || f.spec.target == "sensors") {
      const auto errors = monitor_.attitude_errors();
      estimate_good = std::any_of(errors.begin(), errors.end(), [&](const auto& e) {
        return e.first > f.back_sim_s && e.second < kConvergedDeg;
      });
    }
    if (flowing && estimate_good) {
      f.recovery_s = seconds_between(f.injected_at, now);
      publish(messages::EventKind::resumed, FaultEventCode::recovered,
              fmt::format("fault '{}': recovered {:.3f} s after the injection", f.spec.name, *f.recovery_s));
    }
  }
  (void)index;
}

void FaultSupervisor::serve_holds(std::vector<ServiceSlot>& slots) {
  std::set<std::uint64_t> holds;
  {
    const std::lock_guard lock(inbox_mutex_);
    holds.swap(holds_);
  }
  for (const std::uint64_t k : holds) {
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      if (!faults_[i].injected && faults_[i].hold_tick == k) {
        inject(faults_[i], i, slots, static_cast<double>(k) * scenario_.dynamics.tick_s);
      }
    }
    messages::Event release;
    release.header.tick = k;
    release.header.sim_time_s = static_cast<double>(k) * scenario_.dynamics.tick_s;
    release.kind = messages::EventKind::info;
    release.severity = messages::Severity::info;
    release.code = static_cast<std::uint32_t>(services::EventCode::fault_release);
    release.text = "fault hold at tick " + std::to_string(k) + " released";
    event_out_.write(release);
  }
}

void FaultSupervisor::step(std::vector<ServiceSlot>& slots, bool run_over) {
  const Clock::time_point now = Clock::now();
  const double sim_s = monitor_.progress().sim_time_s;
  if (!run_over) {
    take_commands(slots);
    arm_topic_faults();
    serve_holds(slots);
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      // Lockstep kills and pauses wait for the dynamics' hold at their tick (serve_holds).
      if (!faults_[i].injected && !faults_[i].hold_tick &&
          sim_s >= faults_[i].spec.at_s) {
        inject(faults_[i], i, slots);
      }
    }
  }
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].heal_due && (*faults_[i].heal_due <= now || run_over)) {
      heal(faults_[i], i);
    }
  }
  std::vector<Pending> due;
  std::erase_if(pending_, [&](const Pending& p) {
    // At the end of the run a paused service is resumed at once (so it can end); no restarts.
    if (p.due <= now || run_over) {
      due.push_back(p);
      return true;
    }
    return false;
  });
  for (const Pending& p : due) {
    const auto slot = std::find_if(slots.begin(), slots.end(), [&](const ServiceSlot& s) { return s.name == p.service; });
    if (slot == slots.end()) {
      continue;
    }
    if (p.resume_signal) {
      slot->child->signal(SIGCONT);
      if (p.fault) {
        faults_[*p.fault].back_at = Clock::now();
        faults_[*p.fault].back_sim_s = monitor_.progress().sim_time_s;
      }
      publish(messages::EventKind::resumed, FaultEventCode::resumed, p.service + " resumed (SIGCONT)");
    } else if (!run_over) {
      restart(*slot, p.fault);
    }
  }
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    Tracked& f = faults_[i];
    if (!f.injected || f.dead || !f.skipped.empty() || core::is_topic_fault(f.spec.type)) {
      continue;  // a topic fault's effects are counted by its receivers (to_json)
    }
    if (f.spec.type == FaultSpec::Type::partition) {
      track_network(f);
    }
    track(f, i);
  }
}

std::optional<double> FaultSupervisor::reconverged_sim_s(const Tracked& f) const {
  if (!f.back_at) {
    return std::nullopt;
  }
  double window_end = std::numeric_limits<double>::infinity();
  for (const Tracked& other : faults_) {
    if (other.injected && other.injected_sim_s > f.injected_sim_s) {
      window_end = std::min(window_end, other.injected_sim_s);
    }
  }
  std::vector<std::pair<double, double>> errors = monitor_.attitude_errors();
  std::erase_if(errors, [&](const auto& e) { return e.first < f.back_sim_s || e.first >= window_end; });
  std::stable_sort(errors.begin(), errors.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t first_good = errors.size();
  while (first_good > 0 && errors[first_good - 1].second < kConvergedDeg) {
    --first_good;
  }
  if (first_good == errors.size()) {
    return std::nullopt;
  }
  return errors[first_good].first - f.back_sim_s;
}

double FaultSupervisor::sigma_max_during(const Tracked& f) const {
  double out = std::nan("");  // no estimate in the interval (a dead estimator)
  for (const auto& [t, sigma] : monitor_.attitude_sigmas()) {
    if (t >= f.injected_sim_s && (!f.back_at || t <= f.back_sim_s)) {
      out = std::isnan(out) ? sigma : std::max(out, sigma);
    }
  }
  return out;
}

void FaultSupervisor::arm_topic_faults() {
  const MonitorProgress p = monitor_.progress();
  if (!p.last_tick || fault_out_.stats().matched_readers < 4) {
    return;  // not started yet: the services' listeners may not be matched
  }
  const double tick_s = scenario_.dynamics.tick_s;
  for (Tracked& f : faults_) {
    if (f.armed || f.runtime || !core::is_topic_fault(f.spec.type)) {
      continue;
    }
    messages::FaultCommand c;
    c.header.tick = *p.last_tick;
    c.header.sim_time_s = p.sim_time_s;
    c.fault_id = f.fault_id;
    c.target = f.spec.target;
    c.topic = f.spec.topic;
    c.kind = kind_of(f.spec.type);
    c.magnitude = f.spec.type == FaultSpec::Type::delay ? f.spec.delay_s : f.spec.probability;
    c.start_tick = core::ticks_per(f.spec.at_s, tick_s);
    c.duration_ticks = core::ticks_per(f.spec.duration_s, tick_s);
    if (c.start_tick == 0) {
      c.start_tick = 1;  // 0 would mean "from the first sample after arrival"; tick 0 has passed
    }
    f.armed = fault_out_.write(c);
    process::print_line(fmt::format("[qvsim run] fault '{}': FaultCommand {} for {} {} ticks [{}, {}){}", f.spec.name,
                           f.fault_id, f.spec.target, f.spec.topic, c.start_tick, c.start_tick + c.duration_ticks,
                           f.armed ? "" : " NOT published"));
  }
}

void FaultSupervisor::inject_network(Tracked& f, std::size_t index) {
  const auto skip = [&](const std::string& why) {
    f.skipped = why;
    publish(messages::EventKind::info, FaultEventCode::skipped,
            fmt::format("fault '{}': {} skipped: {}", f.spec.name, type_name(f.spec.type), why));
  };
  if (!deployment_ || !net_) {
    skip("no --deployment (network faults need emulated hosts: qvsim hosts up 3, qvsim run --deployment FILE)");
    return;
  }
  const std::string host = deployment_->services.at(f.spec.target).host;
  f.status_before = monitor_.status_stats();
  try {
    if (f.spec.type == FaultSpec::Type::loss) {
      const std::string peer_host = deployment_->services.at(f.spec.peer).host;
      if (peer_host == host) {
        skip(fmt::format("{} and {} share host {}", f.spec.target, f.spec.peer, host));
        return;
      }
      net_->add_loss(index + 1, host, peer_host, f.spec.probability);
      publish(messages::EventKind::fault, FaultEventCode::injected,
              fmt::format("fault '{}': {:.0f}% packet loss between {} ({}) and {} ({}) at sim {:.2f} s for {} s",
                          f.spec.name, 100.0 * f.spec.probability, host, f.spec.target, peer_host, f.spec.peer,
                          f.injected_sim_s, f.spec.duration_s));
    } else {
      if (host == deployment_->launcher_host) {
        skip(fmt::format("{} is the launcher's host (the launcher would be cut off from the run)", host));
        return;
      }
      net_->add_partition(index + 1, host);
      publish(messages::EventKind::fault, FaultEventCode::injected,
              fmt::format("fault '{}': partition of host {} ({}) at sim {:.2f} s for {} s", f.spec.name, host,
                          f.spec.target, f.injected_sim_s, f.spec.duration_s));
    }
  } catch (const std::exception& e) {
    skip(e.what());
    net_->remove(index + 1);
    return;
  }
  // The fault starts when its rules are in (nft takes a few tens of ms per call); the watchdog
  // measures silences from here.
  f.injected_at = Clock::now();
  f.heal_due = after(f.injected_at, f.spec.duration_s);
}

void FaultSupervisor::heal(Tracked& f, std::size_t index) {
  f.heal_due.reset();
  f.dropped_packets = net_->dropped_packets(index + 1);
  try {
    net_->remove(index + 1);
  } catch (const std::exception& e) {
    process::print_line(std::string("[qvsim run] warning: ") + e.what());
  }
  f.back_at = Clock::now();
  f.back_sim_s = monitor_.progress().sim_time_s;
  publish(messages::EventKind::resumed, FaultEventCode::healed,
          fmt::format("fault '{}': {} removed after {:.2f} s ({} packets dropped)", f.spec.name, type_name(f.spec.type),
                      seconds_between(f.injected_at, *f.back_at), f.dropped_packets));
}

void FaultSupervisor::heal_all() {
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].heal_due) {
      heal(faults_[i], i);
    }
  }
  if (net_) {
    net_->remove_all();
  }
}

void FaultSupervisor::track_network(Tracked& f) {
  const bus::ReaderStats now = monitor_.status_stats();
  const double since = seconds_between(f.injected_at, Clock::now());
  if (!f.liveliness_lost_s && now.writers_alive < f.status_before.writers_alive) {
    f.liveliness_lost_s = since;
  }
  if (!f.unmatched_s && now.matched_writers < f.status_before.matched_writers) {
    f.unmatched_s = since;
  }
  if (f.back_at && !f.rematched_s && (f.liveliness_lost_s || f.unmatched_s) &&
      now.matched_writers >= f.status_before.matched_writers && now.writers_alive >= f.status_before.writers_alive) {
    f.rematched_s = seconds_between(*f.back_at, Clock::now());
    publish(messages::EventKind::resumed, FaultEventCode::recovered,
            fmt::format("fault '{}': every status writer matched and alive again {:.3f} s after the heal", f.spec.name,
                        *f.rematched_s));
  }
}

void FaultSupervisor::take_commands(std::vector<ServiceSlot>& slots) {
  std::vector<messages::FaultCommand> commands;
  {
    const std::lock_guard lock(inbox_mutex_);
    commands.swap(inbox_);
  }
  const double tick_s = scenario_.dynamics.tick_s;
  for (const messages::FaultCommand& c : commands) {
    const std::string kind = messages::fault_kind_name(c.kind);
    if (c.kind == messages::FaultKind::clear) {
      for (std::size_t i = 0; i < faults_.size(); ++i) {
        Tracked& f = faults_[i];
        const bool match = (c.fault_id == 0 || f.fault_id == c.fault_id) && (c.target == "*" || c.target == f.spec.target);
        if (match && f.heal_due) {
          heal(f, i);
        }
        for (Pending& p : pending_) {
          if (match && p.resume_signal && p.fault == i) {
            p.due = Clock::now();  // SIGCONT at once
          }
        }
      }
      process::print_line(fmt::format("[qvsim run] qvsim/fault: clear {} at {} applied", c.fault_id, c.target));
      continue;
    }
    Tracked f;
    f.runtime = true;
    f.fault_id = c.fault_id;
    f.spec.name = fmt::format("runtime-{}-{}", c.fault_id, kind);
    f.spec.target = c.target;
    f.spec.at_s = monitor_.progress().sim_time_s;
    const double duration_s = static_cast<double>(c.duration_ticks) * tick_s;  // wall clock, as in the scenario
    bool ok = is_service(c.target);
    switch (c.kind) {
      case messages::FaultKind::kill:
        f.spec.type = FaultSpec::Type::kill;
        if (c.magnitude > 0.0) {
          f.spec.restart_after_s = c.magnitude;
        }
        break;
      case messages::FaultKind::pause:
        f.spec.type = FaultSpec::Type::pause;
        f.spec.duration_s = duration_s;
        break;
      case messages::FaultKind::loss:
        f.spec.type = FaultSpec::Type::loss;
        f.spec.peer = c.topic;
        f.spec.probability = c.magnitude;
        f.spec.duration_s = duration_s;
        ok = ok && is_service(c.topic) && c.topic != c.target;
        break;
      case messages::FaultKind::partition:
        f.spec.type = FaultSpec::Type::partition;
        f.spec.duration_s = duration_s;
        break;
      default:
        ok = false;
        break;
    }
    if (!ok) {
      publish(messages::EventKind::info, FaultEventCode::skipped,
              fmt::format("qvsim/fault {}: {} for '{}'/'{}' refused (target and peer must be services)", c.fault_id,
                          kind, c.target, c.topic));
      continue;
    }
    process::print_line(fmt::format("[qvsim run] qvsim/fault from {}: {} {} (fault {})", c.header.source, kind, c.target,
                           c.fault_id));
    faults_.push_back(f);
    inject(faults_.back(), faults_.size() - 1, slots);
  }
}

core::JsonObject FaultSupervisor::outcome_json(const Tracked& f) const {
  core::JsonObject out;
  const auto recorder = load_summary(out_dir_, "recorder");
  if (core::is_topic_fault(f.spec.type)) {
    core::JsonObject shim;
    copy_counters(shim, load_summary(out_dir_, f.spec.target), {"fault_shim", "faults", std::to_string(f.fault_id)},
                  {"routed", "dropped", "delayed", "duplicated", "reordered", "discarded"});
    out.set("shim", shim);
    core::JsonObject receivers;
    core::JsonObject rec;
    copy_counters(rec, recorder, {"topics", f.spec.topic}, {"messages", "lost", "missing_allowed", "late", "duplicates"});
    receivers.set("recorder", rec);
    core::JsonObject consumer;
    if (f.spec.topic == "qvsim/measurement/vector" || f.spec.topic == "qvsim/measurement/gyro") {
      const auto est = load_summary(out_dir_, "estimator");
      copy_counters(consumer, est, {"counters"},
                    {"measurements_used", "late_replayed", "gyro_late_replayed", "dropped_late", "duplicates"});
      copy_counters(consumer, est, {}, {"measurements_missing", "barrier_timeouts"});
      receivers.set("estimator", consumer);
    } else if (f.spec.topic == "qvsim/command") {
      copy_counters(consumer, load_summary(out_dir_, "dynamics"), {},
                    {"commands_accepted", "commands_applied", "commands_late", "stale_command_ticks"});
      receivers.set("dynamics", consumer);
    } else if (f.spec.topic == "qvsim/estimate") {
      copy_counters(consumer, load_summary(out_dir_, "controller"), {},
                    {"inputs_used", "inputs_out_of_order", "stale_inputs", "safe_entries"});
      receivers.set("controller", consumer);
    }
    out.set("receivers", receivers);
  } else if (f.spec.type == FaultSpec::Type::loss) {
    copy_counters(out, load_summary(out_dir_, "controller"), {}, {"commands_published"});
    copy_counters(out, load_summary(out_dir_, "dynamics"), {}, {"commands_accepted", "commands_applied"});
    core::JsonObject rec;
    copy_counters(rec, recorder, {"topics", "qvsim/command"}, {"messages", "lost", "late", "duplicates"});
    out.set("recorder_command", rec);
  }
  return out;
}

core::JsonObject FaultSupervisor::to_json() const {
  core::JsonObject out;
  const auto opt = [](const std::optional<double>& v) { return v.value_or(std::nan("")); };
  for (const Tracked& f : faults_) {
    core::JsonObject j;
    j.set("type", type_name(f.spec.type)).set("target", f.spec.target).set("at_s", f.spec.at_s);
    j.set("fault_id", f.fault_id).set("runtime", f.runtime).set("injected", f.injected);
    if (!f.skipped.empty()) {
      j.set("skipped", f.skipped);
    }
    if (f.spec.type == FaultSpec::Type::kill) {
      j.set("restart_after_s", opt(f.spec.restart_after_s));
    } else {
      j.set("duration_s", f.spec.duration_s);
    }
    if (core::is_topic_fault(f.spec.type)) {
      j.set("topic", f.spec.topic).set("armed", f.armed);
      if (f.spec.type == FaultSpec::Type::delay) {
        j.set("delay_s", f.spec.delay_s);
      } else {
        j.set("probability", f.spec.probability);
      }
      if (f.injected) {
        j.set("time_s", f.injected_sim_s);
      }
      j.append(outcome_json(f));
      out.set(f.spec.name, j);
      continue;
    }
    if (f.spec.type == FaultSpec::Type::loss) {
      j.set("peer", f.spec.peer).set("percent", 100.0 * f.spec.probability);
    }
    if (f.injected && f.skipped.empty()) {
      j.set("time_s", f.injected_sim_s)
          .set("detection_latency_s", opt(f.detection_s))
          .set("detected_by", f.detected_by)
          .set("back_after_s", f.back_at ? seconds_between(f.injected_at, *f.back_at) : std::nan(""))
          .set("back_sim_s", f.back_at ? f.back_sim_s : std::nan(""))
          .set("recovery_s", opt(f.recovery_s))
          .set("reconverged_sim_s", opt(reconverged_sim_s(f)))
          .set("attitude_sigma_deg_before", f.sigma_before_deg)
          .set("attitude_sigma_deg_max_during", sigma_max_during(f))
          .set("service_lost", f.dead);
      if (core::is_network_fault(f.spec.type)) {
        j.set("dropped_packets", f.dropped_packets);
        j.append(outcome_json(f));
      }
      if (f.spec.type == FaultSpec::Type::partition) {
        j.set("liveliness_lost_after_s", opt(f.liveliness_lost_s))
            .set("unmatched_after_s", opt(f.unmatched_s))
            .set("rematched_after_heal_s", opt(f.rematched_s));
      }
    }
    out.set(f.spec.name, j);
  }
  return out;
}

}  // namespace qvsim::launch
