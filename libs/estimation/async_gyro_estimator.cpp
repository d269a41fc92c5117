#include "estimation/async_gyro_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace qvsim::estimation {
namespace {

bool valid_option(double x) { return std::isfinite(x) && x >= 0.0; }

}  // namespace

AsyncGyroEstimator::AsyncGyroEstimator(const GyroMekf& start, std::uint64_t start_tick,
                                       const AsyncGyroEstimatorOptions& options)
    : options_(options) {
  if (!(std::isfinite(options.tick_s) && options.tick_s > 0.0) || !valid_option(options.max_lag_s) ||
      !valid_option(options.gyro_period_s)) {
    throw std::invalid_argument(
        "async gyro estimator: the tick must be > 0, max_lag and the gyro period finite and >= 0");
  }
  history_.push_back({start_tick, start, Eigen::Vector3d::Zero(), true});
}

void AsyncGyroEstimator::submit(std::span<const VectorMeasurement> batch, std::uint64_t tick) {
  if (batch.empty()) {
    return;
  }
  const bool late = tick <= history_.back().tick;
  if (late && !acceptable(tick, batch.front().t_s)) {
    counters_.dropped_late += batch.size();
    return;
  }
  Batch& b = vectors_[tick];
  std::size_t added = 0;
  for (const VectorMeasurement& m : batch) {
    const bool dup = std::any_of(b.measurements.begin(), b.measurements.end(),
                                 [&](const VectorMeasurement& x) { return x.sensor_id == m.sensor_id; });
    if (dup) {
      ++counters_.duplicates;
      continue;
    }
    b.measurements.insert(std::upper_bound(b.measurements.begin(), b.measurements.end(), m,
                                           [](const auto& x, const auto& y) {
                                             return std::tie(x.sensor_id, x.seq) < std::tie(y.sensor_id, y.seq);
                                           }),
                          m);
    ++added;
  }
  if (added == 0) {
    return;  // b was not empty: it held the originals
  }
  if (late) {
    counters_.late_replayed += added;
    roll_back_to([tick](std::uint64_t c) { return c < tick; });
  }
  run_forward();
}

void AsyncGyroEstimator::submit_gyro(std::uint64_t tick, const GyroMeasurement& sample) {
  if (gyro_.contains(tick)) {
    ++counters_.duplicates;
    return;
  }
  const bool late = tick <= history_.back().tick;
  if (late && !acceptable(tick, sample.t_s)) {
    ++counters_.dropped_late;
    return;
  }
  // Events after the previous gyro sample propagated with a later one: replay from there.
  const auto next = gyro_.lower_bound(tick);
  const std::uint64_t previous = next == gyro_.begin() ? history_.front().tick : std::prev(next)->first;
  gyro_.emplace(tick, sample.omega_m_B);
  ++counters_.gyro_used;
  if (late) {
    ++counters_.gyro_late_replayed;
    roll_back_to([previous](std::uint64_t c) { return c <= previous; });
  }
  run_forward();
}

void AsyncGyroEstimator::advance_to(std::uint64_t tick) {
  now_s_ = std::max(now_s_, time_of(tick));
  run_forward();
}

std::optional<GyroEstimate> AsyncGyroEstimator::output(std::uint64_t tick) {
  const Checkpoint& c = history_.back();
  const GyroMekfState& s = c.filter.state();
  const double t_f = time_of(c.tick);
  if (c.tick == tick && c.updated) {
    return GyroEstimate{t_f, s.q_BN, c.omega_m_B - s.bias_B, s.bias_B, s.P, false};
  }
  GyroMekf f = c.filter;  // predict-only copy, the last rate held
  if (!f.predict(c.omega_m_B, std::max(0.0, time_of(tick) - s.t_s))) {
    ++counters_.filter_failures;
    return std::nullopt;
  }
  const GyroMekfState& p = f.state();
  return GyroEstimate{t_f, p.q_BN, c.omega_m_B - p.bias_B, p.bias_B, p.P, true};
}

bool AsyncGyroEstimator::acceptable(std::uint64_t tick, double t_s) const {
  return tick > history_.front().tick && time_of(history_.back().tick) - t_s <= options_.max_lag_s;
}

template <class Keep>
void AsyncGyroEstimator::roll_back_to(Keep keep) {
  while (history_.size() > 1 && !keep(history_.back().tick)) {
    history_.pop_back();
  }
}

void AsyncGyroEstimator::run_forward() {
  for (;;) {
    const std::uint64_t now = history_.back().tick;
    const auto g = gyro_.upper_bound(now);
    const auto v = vectors_.upper_bound(now);
    if (g == gyro_.end() && v == vectors_.end()) {
      break;
    }
    const std::uint64_t e = v == vectors_.end()  ? g->first
                            : g == gyro_.end() ? v->first
                                               : std::min(g->first, v->first);
    const auto cover = gyro_.lower_bound(e);
    const bool hold = cover == gyro_.end();
    if (hold && time_of(e) >= now_s_ - options_.max_lag_s) {
      break;  // beyond the newest gyro sample: wait for it
    }
    const Eigen::Vector3d omega_m_B = hold ? history_.back().omega_m_B : cover->second;
    GyroMekf f = history_.back().filter;
    const double dt = std::max(0.0, time_of(e) - f.state().t_s);
    if (!f.predict(omega_m_B, dt)) {
      ++counters_.filter_failures;  // the inputs of this event are not kept
      gyro_.erase(e);
      vectors_.erase(e);
      continue;
    }
    bool updated = false;
    if (v != vectors_.end() && v->first == e) {
      Batch& b = v->second;
      double nis = 0.0;
      if (f.update(b.measurements, &nis) == UpdateStatus::applied) {
        updated = true;
        const bool grown = b.counted < b.measurements.size();
        if (b.counted == 0) {
          ++counters_.updates;
        }
        counters_.measurements_used += b.measurements.size() - b.counted;
        b.counted = b.measurements.size();
        nis_.record(nis, b.measurements.size(), grown);
      } else {
        ++counters_.filter_failures;
        vectors_.erase(v);
      }
    }
    history_.push_back({e, std::move(f), omega_m_B, updated});
  }
  prune();
}

void AsyncGyroEstimator::prune() {
  const double keep_from = time_of(history_.back().tick) - options_.max_lag_s - options_.gyro_period_s;
  while (history_.size() >= 2 && time_of(history_[1].tick) < keep_from) {
    history_.pop_front();
  }
  const std::uint64_t base = history_.front().tick;
  gyro_.erase(gyro_.begin(), gyro_.upper_bound(base));
  vectors_.erase(vectors_.begin(), vectors_.upper_bound(base));
}

}  // namespace qvsim::estimation
