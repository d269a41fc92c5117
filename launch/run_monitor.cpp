#include "launch/run_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <thread>

#include "common/run_events.hpp"
#include "core/tick_schedule.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::launch {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr std::size_t kArrivalsKept = 256;
/// Ticks of truth kept to compare a resumed dynamics' replay with (a checkpoint is older than this
/// only with checkpoint_every_ticks above it).
constexpr std::uint64_t kTruthKeptTicks = 20000;

void remember(std::deque<std::chrono::steady_clock::time_point>& arrivals) {
  arrivals.push_back(std::chrono::steady_clock::now());
  if (arrivals.size() > kArrivalsKept) {
    arrivals.pop_front();
  }
}

}  // namespace

RunMonitor::RunMonitor(const core::SimScenario& scenario, const bus::Bus& state_bus, const bus::Bus& bus, bool estimates)
    : target_q_RN_(scenario.controller.target_q_RN),
      estimate_every_(core::TickSchedule(scenario).estimate_every()),
      tick_s_(scenario.dynamics.tick_s),
      truth_in_(state_bus.reader<messages::TruthState>({[this](const messages::TruthState& s) { on_truth(s); }, {}})),
      event_in_(bus.reader<messages::Event>({[this](const messages::Event& e) { on_event(e); }, {}})),
      status_in_(bus.reader<messages::ServiceStatus>(
          {[this](const messages::ServiceStatus& s) { on_status(s); }, {}})) {
  if (estimates) {
    subscribe_estimates(bus);
  }
}

void RunMonitor::subscribe_estimates(const bus::Bus& bus) {
  if (!estimate_in_) {  // not under mutex_: the reader's first callback may come before it returns
    estimate_in_.emplace(
        bus.reader<messages::AttitudeEstimate>({[this](const messages::AttitudeEstimate& e) { on_estimate(e); }, {}}));
  }
}

void RunMonitor::on_status(const messages::ServiceStatus& s) {
  const std::lock_guard lock(mutex_);
  remember(status_arrivals_[s.header.source]);
}

void RunMonitor::on_truth(const messages::TruthState& s) {
  const std::uint64_t k = s.header.tick;
  const double pointing_deg = physics::angle_between(s.q_BN, target_q_RN_) * kDegPerRad;
  const std::lock_guard lock(mutex_);
  remember(truth_arrivals_);
  if (progress_.last_tick && k <= *progress_.last_tick) {
    // A resumed dynamics replays the ticks since its checkpoint: they must be the same state.
    ++continuity_.replayed_ticks;
    if (const auto it = recent_truth_.find(k); it != recent_truth_.end()) {
      continuity_.replay_max_angle_rad =
          std::max(continuity_.replay_max_angle_rad, physics::angle_between(it->second, s.q_BN));
    }
    return;
  }
  if (progress_.last_tick) {
    continuity_.max_forward_gap_ticks = std::max(continuity_.max_forward_gap_ticks, k - *progress_.last_tick);
  }
  recent_truth_.emplace_hint(recent_truth_.end(), k, s.q_BN);
  if (k > kTruthKeptTicks) {
    recent_truth_.erase(recent_truth_.begin(), recent_truth_.lower_bound(k - kTruthKeptTicks));
  }
  ++truth_samples_;
  progress_.last_tick = k;
  progress_.sim_time_s = s.header.sim_time_s;
  progress_.pointing_error_deg = pointing_deg;
  pointing_sum_sq_ += pointing_deg * pointing_deg;
  if (k % estimate_every_ != 0) {
    return;
  }
  // Both streams come in tick order, so an estimate older than this truth will never be matched.
  estimate_pending_.erase(estimate_pending_.begin(), estimate_pending_.lower_bound(k));
  if (const auto it = estimate_pending_.find(k); it != estimate_pending_.end()) {
    const double e = physics::angle_between(s.q_BN, it->second) * kDegPerRad;
    attitude_errors_deg_.emplace_back(s.header.sim_time_s, e);
    progress_.attitude_error_deg = e;
    estimate_pending_.erase(it);
  } else {
    truth_pending_.emplace(k, s.q_BN);
  }
}

void RunMonitor::on_estimate(const messages::AttitudeEstimate& est) {
  const std::uint64_t k = est.header.tick;
  const double sigma_deg = std::sqrt(std::max(0.0, est.covariance.topLeftCorner(3, 3).trace())) * kDegPerRad;
  const std::lock_guard lock(mutex_);
  remember(estimate_arrivals_);
  sigmas_deg_.emplace_back(static_cast<double>(k) * tick_s_, sigma_deg);
  truth_pending_.erase(truth_pending_.begin(), truth_pending_.lower_bound(k));
  if (const auto it = truth_pending_.find(k); it != truth_pending_.end()) {
    const double e = physics::angle_between(it->second, est.q_BN) * kDegPerRad;
    attitude_errors_deg_.emplace_back(est.header.sim_time_s, e);
    progress_.attitude_error_deg = e;
    truth_pending_.erase(it);
  } else {
    estimate_pending_.emplace(k, est.q_BN);
  }
}

void RunMonitor::on_event(const messages::Event& e) {
  const std::lock_guard lock(mutex_);
  if (services::is_run_complete(e)) {
    progress_.run_complete = true;
  }
  if (e.severity == messages::Severity::error || e.severity == messages::Severity::fatal) {
    progress_.errors.push_back(e.header.source + ": " + e.text);
  }
  if (e.header.source != "launcher" && e.kind != messages::EventKind::info) {
    events_.push_back(MonitorEvent{std::chrono::steady_clock::now(), e.header.source, e.kind, e.text});
  }
}

MonitorProgress RunMonitor::progress() const {
  const std::lock_guard lock(mutex_);
  return progress_;
}

MonitorFigures RunMonitor::figures(double converged_threshold_deg) const {
  const std::lock_guard lock(mutex_);
  MonitorFigures f;
  f.truth_samples = truth_samples_;
  f.estimates_matched = attitude_errors_deg_.size();
  f.pointing_error_deg_final = progress_.pointing_error_deg;
  if (truth_samples_ > 0) {
    f.pointing_error_deg_rms = std::sqrt(pointing_sum_sq_ / static_cast<double>(truth_samples_));
  }
  if (attitude_errors_deg_.empty()) {
    return f;
  }
  std::vector<std::pair<double, double>> series = attitude_errors_deg_;
  std::stable_sort(series.begin(), series.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  double sum_sq = 0.0;
  double max = 0.0;
  for (const auto& [t, e] : series) {
    sum_sq += e * e;
    max = std::max(max, e);
  }
  f.attitude_error_deg_final = series.back().second;
  f.attitude_error_deg_rms = std::sqrt(sum_sq / static_cast<double>(series.size()));
  f.attitude_error_deg_max = max;
  // Scan back from the end while the error stays below the threshold.
  std::size_t first_good = series.size();
  while (first_good > 0 && series[first_good - 1].second < converged_threshold_deg) {
    --first_good;
  }
  if (first_good < series.size()) {
    f.attitude_converged_s = series[first_good].first;
  }
  return f;
}

}  // namespace qvsim::launch

namespace qvsim::launch {

std::deque<RunMonitor::Clock::time_point> RunMonitor::truth_arrivals() const {
  const std::lock_guard lock(mutex_);
  return truth_arrivals_;
}

std::deque<RunMonitor::Clock::time_point> RunMonitor::estimate_arrivals() const {
  const std::lock_guard lock(mutex_);
  return estimate_arrivals_;
}

std::deque<RunMonitor::Clock::time_point> RunMonitor::status_arrivals(const std::string& source) const {
  const std::lock_guard lock(mutex_);
  const auto it = status_arrivals_.find(source);
  return it == status_arrivals_.end() ? std::deque<Clock::time_point>{} : it->second;
}

std::vector<MonitorEvent> RunMonitor::service_events() const {
  const std::lock_guard lock(mutex_);
  return events_;
}

std::vector<std::pair<double, double>> RunMonitor::attitude_errors() const {
  const std::lock_guard lock(mutex_);
  return attitude_errors_deg_;
}

std::vector<std::pair<double, double>> RunMonitor::attitude_sigmas() const {
  const std::lock_guard lock(mutex_);
  return sigmas_deg_;
}

TruthContinuity RunMonitor::continuity() const {
  const std::lock_guard lock(mutex_);
  return continuity_;
}

}  // namespace qvsim::launch
