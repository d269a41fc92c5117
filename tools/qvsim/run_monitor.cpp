#include "run_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/run_events.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::cli {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

}  // namespace

RunMonitor::RunMonitor(const core::SimScenario& scenario, const bus::Bus& state_bus, const bus::Bus& bus)
    : target_q_RN_(scenario.controller.target_q_RN),
      estimate_every_(core::ticks_per(scenario.estimator.output_period_s, scenario.dynamics.tick_s)),
      truth_in_(state_bus.reader<messages::TruthState>({[this](const messages::TruthState& s) { on_truth(s); }, {}})),
      estimate_in_(
          bus.reader<messages::AttitudeEstimate>({[this](const messages::AttitudeEstimate& e) { on_estimate(e); }, {}})),
      event_in_(bus.reader<messages::Event>({[this](const messages::Event& e) { on_event(e); }, {}})) {}

void RunMonitor::on_truth(const messages::TruthState& s) {
  const std::uint64_t k = s.header.tick;
  const double pointing_deg = physics::angle_between(s.q_BN, target_q_RN_) * kDegPerRad;
  const std::lock_guard lock(mutex_);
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
  const std::lock_guard lock(mutex_);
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

}  // namespace qvsim::cli
