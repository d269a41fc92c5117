#include "estimation/input_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace qvsim::estimation {
namespace {

double tolerance(double t_s) { return 1e-9 * std::max(1.0, std::abs(t_s)); }

}  // namespace

InputSchedule::InputSchedule(double tick_s) : tick_s_(tick_s) {
  if (!std::isfinite(tick_s) || !(tick_s > 0.0)) {
    throw std::invalid_argument("input schedule: the tick must be finite and > 0");
  }
}

void InputSchedule::assign(std::uint64_t first_tick, std::span<const KnownInputs> inputs) {
  if (!ticks_.empty() && first_tick < first_) {
    throw std::invalid_argument("input schedule: tick " + std::to_string(first_tick) + " is before the first kept, " +
                                std::to_string(first_));
  }
  if (!ticks_.empty() && first_tick > end_tick()) {
    throw std::invalid_argument("input schedule: tick " + std::to_string(first_tick) + " leaves a gap after " +
                                std::to_string(end_tick()));
  }
  if (std::any_of(inputs.begin(), inputs.end(), [](const KnownInputs& u) { return !u.is_finite(); })) {
    throw std::invalid_argument("input schedule: inputs must be finite");
  }
  if (ticks_.empty()) {
    first_ = first_tick;
  }
  ticks_.resize(first_tick - first_);
  ticks_.insert(ticks_.end(), inputs.begin(), inputs.end());
}

void InputSchedule::forget_before(std::uint64_t tick) {
  while (ticks_.size() > 1 && first_ < tick) {
    ticks_.pop_front();
    ++first_;
  }
}

KnownInputs InputSchedule::at(std::uint64_t tick) const {
  if (ticks_.empty()) {
    return {};
  }
  if (tick < first_) {
    throw std::out_of_range("input schedule: tick " + std::to_string(tick) + " is before the first kept, " +
                            std::to_string(first_));
  }
  if (tick < end_tick()) {
    return ticks_[tick - first_];
  }
  KnownInputs held = ticks_.back();
  held.h_wheels_B += held.h_wheels_rate_B * (static_cast<double>(tick - (end_tick() - 1)) * tick_s_);
  return held;
}

bool InputSchedule::continues(const InputSegment& s, double start_s, std::uint64_t tick) const {
  const KnownInputs next = at(tick);
  const Eigen::Vector3d ramp = s.inputs.h_wheels_B + s.inputs.h_wheels_rate_B * (static_cast<double>(tick) * tick_s_ - start_s);
  // Relative to the momentum and to one tick's change of it (a ramp through zero).
  const double scale = std::max({1e-300, ramp.norm(), next.h_wheels_B.norm(), s.inputs.h_wheels_rate_B.norm() * tick_s_});
  return next.tau_ext_B == s.inputs.tau_ext_B && next.h_wheels_rate_B == s.inputs.h_wheels_rate_B &&
         (next.h_wheels_B - ramp).norm() <= 1e-12 * scale;
}

std::vector<InputSegment> InputSchedule::segments(double t0_s, double t1_s) const {
  if (!std::isfinite(t0_s) || !std::isfinite(t1_s) || t0_s < 0.0 || t1_s < t0_s) {
    throw std::invalid_argument("input schedule: the interval must be finite, >= 0 and forward");
  }
  std::vector<InputSegment> out;
  // The tick that t0 lies in: on the grid within the tolerance, else the one it is inside.
  const double nearest = std::round(t0_s / tick_s_);
  auto tick = static_cast<std::uint64_t>(std::abs(t0_s - nearest * tick_s_) <= tolerance(t0_s) ? nearest
                                                                                                : std::floor(t0_s / tick_s_));
  for (double start = t0_s; t1_s - start > tolerance(t1_s); ++tick) {
    const double tick_start = static_cast<double>(tick) * tick_s_;
    InputSegment s;
    s.inputs = at(tick);
    s.inputs.h_wheels_B += s.inputs.h_wheels_rate_B * std::max(0.0, start - tick_start);
    // One held command over several ticks is one segment (the propagator substeps it by its own
    // h_max, as it does without inputs): the next tick continues it if it has the same torque and
    // rate and its momentum lies on the same ramp (to the rounding of the wheels' advance).
    while (t1_s - static_cast<double>(tick + 1) * tick_s_ > tolerance(t1_s) && continues(s, start, tick + 1)) {
      ++tick;
    }
    const double tick_end = static_cast<double>(tick + 1) * tick_s_;
    s.t_end_s = t1_s - tick_end <= tolerance(t1_s) ? t1_s : tick_end;
    out.push_back(s);
    start = s.t_end_s;
  }
  if (out.empty() && t1_s > t0_s) {  // shorter than the tolerance: one segment all the same
    out.push_back({t1_s, at(tick)});
  }
  return out;
}

}  // namespace qvsim::estimation
