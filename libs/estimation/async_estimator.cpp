#include "estimation/async_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace qvsim::estimation {
namespace {

bool key_less(const VectorMeasurement& a, const VectorMeasurement& b) {
  return std::tie(a.t_s, a.sensor_id, a.seq) < std::tie(b.t_s, b.sensor_id, b.seq);
}

bool valid(const VectorMeasurement& m) {
  return std::isfinite(m.t_s) && m.b_B.allFinite() && m.r_N.allFinite() && std::isfinite(m.sigma) && m.sigma > 0.0;
}

bool valid_option(double x) { return std::isfinite(x) && x >= 0.0; }

bool same_inputs(const KnownInputs& a, const KnownInputs& b) {
  return a.tau_ext_B == b.tau_ext_B && a.h_wheels_B == b.h_wheels_B && a.h_wheels_rate_B == b.h_wheels_rate_B;
}

}  // namespace

AsyncEstimator::AsyncEstimator(Mekf filter, const AsyncEstimatorOptions& options)
    : filter_(std::move(filter)), options_(options) {
  if (!valid_option(options.max_lag_s) || !valid_option(options.same_stamp_tolerance_s) ||
      !valid_option(options.future_tolerance_s)) {
    throw std::invalid_argument("async estimator: options must be finite and >= 0");
  }
  history_.push_back({filter_.state(), {}, std::numeric_limits<double>::quiet_NaN()});
}

AsyncEstimator::AsyncEstimator(Mekf filter, const AsyncEstimatorOptions& options, InputSchedule inputs)
    : AsyncEstimator(std::move(filter), options) {
  inputs_ = std::move(inputs);
}

SubmitResult AsyncEstimator::set_inputs(std::uint64_t first_tick, std::span<const KnownInputs> inputs) {
  if (!inputs_) {
    throw std::logic_error("async estimator: constructed without known inputs");
  }
  // Ticks the schedule has forgotten (before the oldest checkpoint) can no longer change.
  bool too_late = false;
  if (!inputs_->empty() && first_tick < inputs_->first_tick()) {
    const std::size_t skip = std::min<std::uint64_t>(inputs.size(), inputs_->first_tick() - first_tick);
    inputs = inputs.subspan(skip);
    first_tick += skip;
    too_late = true;
  }
  // What the predictions have used so far for these ticks (past the end: the held last tick).
  std::vector<KnownInputs> before;
  before.reserve(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    before.push_back(inputs_->at(first_tick + i));
  }
  if (!inputs.empty()) {
    inputs_->assign(first_tick, inputs);
  }
  std::size_t same = 0;
  while (same < before.size() && same_inputs(before[same], inputs[same])) {
    ++same;
  }
  const double tol = options_.same_stamp_tolerance_s;
  const double t_change = static_cast<double>(first_tick + same) * inputs_->tick_s();
  if (same == inputs.size() || t_change >= state().t_s - tol) {
    counters_.inputs_too_late += too_late ? 1 : 0;
    return too_late ? SubmitResult::dropped_late : SubmitResult::applied;  // else only predictions beyond t_f see it
  }
  ++counters_.input_replays;
  std::size_t j = history_.size() - 1;  // the last checkpoint at or before the change
  while (j >= 1 && history_[j].posterior.t_s > t_change + tol) {
    --j;
  }
  too_late = too_late || (j == 0 && history_[0].posterior.t_s > t_change + tol);
  counters_.inputs_too_late += too_late ? 1 : 0;
  std::vector<std::vector<VectorMeasurement>> batches;
  for (std::size_t k = j + 1; k < history_.size(); ++k) {
    batches.push_back(std::move(history_[k].batch));
  }
  if (!batches.empty() && !replay_from(j + 1, std::move(batches))) {
    return SubmitResult::filter_failed;
  }
  return too_late ? SubmitResult::dropped_late : SubmitResult::replayed;
}

PredictStatus AsyncEstimator::predicted(const MekfState& from, double t_s, MekfState& out) const {
  return inputs_ ? filter_.predicted(from, inputs_->segments(from.t_s, t_s), out) : filter_.predicted(from, t_s, out);
}

SubmitResult AsyncEstimator::submit(const VectorMeasurement& packet, double host_time_s) {
  if (!valid(packet)) {
    ++counters_.rejected_invalid;
    return SubmitResult::rejected_invalid;
  }
  if (packet.t_s > host_time_s + options_.future_tolerance_s) {
    ++counters_.rejected_future;
    return SubmitResult::rejected_future;
  }
  const double tol = options_.same_stamp_tolerance_s;
  const double t = packet.t_s;
  if (state().t_s - t > options_.max_lag_s || t <= history_.front().posterior.t_s + tol) {
    ++counters_.dropped_late;
    return SubmitResult::dropped_late;
  }

  // The last checkpoint whose stamp is not after t's stamp (index 0 is the base and never matches).
  std::size_t j = history_.size() - 1;
  while (j >= 1 && history_[j].posterior.t_s > t + tol) {
    --j;
  }
  std::vector<std::vector<VectorMeasurement>> batches;
  std::size_t first;
  if (j >= 1 && history_[j].posterior.t_s >= t - tol) {
    std::vector<VectorMeasurement> batch = history_[j].batch;
    const bool duplicate = std::any_of(batch.begin(), batch.end(), [&](const VectorMeasurement& m) {
      return m.sensor_id == packet.sensor_id && m.seq == packet.seq;
    });
    if (duplicate) {
      ++counters_.duplicates;
      return SubmitResult::duplicate;
    }
    batch.insert(std::upper_bound(batch.begin(), batch.end(), packet, key_less), packet);
    first = j;
    batches.push_back(std::move(batch));
  } else {
    first = j + 1;
    batches.push_back({packet});
  }
  if (first == history_.size()) {
    if (!apply(std::move(batches.front()))) {
      return SubmitResult::filter_failed;
    }
    ++counters_.applied;
    return SubmitResult::applied;
  }
  for (std::size_t k = j + 1; k < history_.size(); ++k) {
    batches.push_back(std::move(history_[k].batch));
  }
  ++counters_.replayed;
  return replay_from(first, std::move(batches)) ? SubmitResult::replayed : SubmitResult::filter_failed;
}

bool AsyncEstimator::replay_from(std::size_t first, std::vector<std::vector<VectorMeasurement>> batches) {
  history_.resize(first);
  filter_.set_state(history_.back().posterior);
  bool first_applied = false;
  for (std::size_t i = 0; i < batches.size(); ++i) {
    const bool applied = apply(std::move(batches[i]));
    if (i == 0) {
      first_applied = applied;
    }
  }
  return first_applied;
}

bool AsyncEstimator::apply(std::vector<VectorMeasurement> batch) {
  const MekfState before = filter_.state();
  const PredictStatus predicted =
      inputs_ ? filter_.predict_to(inputs_->segments(before.t_s, batch.front().t_s)) : filter_.predict_to(batch.front().t_s);
  if (predicted != PredictStatus::ok) {
    ++counters_.filter_failures;
    return false;
  }
  double nis = 0.0;
  if (filter_.update(batch, &nis) != UpdateStatus::applied) {
    filter_.set_state(before);
    ++counters_.filter_failures;
    return false;
  }
  history_.push_back({filter_.state(), std::move(batch), nis});
  prune();
  return true;
}

void AsyncEstimator::prune() {
  // history_[1] can serve as the base for every packet still acceptable: drop history_[0].
  const double oldest_needed = state().t_s - options_.max_lag_s - options_.same_stamp_tolerance_s;
  while (history_.size() >= 2 && history_[1].posterior.t_s < oldest_needed) {
    history_.pop_front();
  }
  if (inputs_) {
    inputs_->forget_before(static_cast<std::uint64_t>(std::floor(history_.front().posterior.t_s / inputs_->tick_s())));
  }
}

PredictStatus AsyncEstimator::predict_at(double t_s, MekfState& out) const {
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    if (it->posterior.t_s <= t_s) {
      return predicted(it->posterior, t_s, out);
    }
  }
  throw std::out_of_range("async estimator: time is before the oldest retained checkpoint");
}

}  // namespace qvsim::estimation
