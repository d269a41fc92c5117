#pragma once
// Known inputs per dynamics tick (issue 15; mekf_spec §6.2): what the estimator knows the dynamics
// applied over each tick j, [t_j, t_{j+1}) with t_j = j·h — the held external torque τ_ext_B and
// the wheels' momentum G h(t_j) with its rate G τ_w (error_state_propagator.hpp, KnownInputs) —
// and the segments (mekf.hpp, InputSegment) of a prediction interval (t0, t1] split at the tick
// boundaries it crosses where the inputs change: consecutive ticks of one held command (the same
// τ and ḣ, the momentum continuing the same ramp to 1e-12 relative, the rounding of the wheels'
// own advance) are one segment, which the propagator substeps by its own h_max — as it does
// without inputs, so known inputs cost no more VI steps than the torque-free filter takes.
//
// A segment that starts inside tick j (t0 not on the grid) starts from the wheel momentum of that
// instant, h_wheels_B + ḣ_wheels_B (t0 − t_j). Boundaries within 1e-9·max(1, t) of an end are
// the end (a stamp k·h computed elsewhere is on the grid, not a sliver beside it). Ticks after the
// last one set hold its inputs, the wheel momentum going on along its ramp (the zero-order hold
// of the dynamics, as long as no wheel reaches a limit); ticks never set (an empty schedule) have
// zero inputs. Ticks before the first one kept (forget_before) are refused: they are needed only
// by a caller that lost track of its own window.
#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "estimation/mekf.hpp"

namespace qvsim::estimation {

class InputSchedule final {
 public:
  /// Throws std::invalid_argument for a tick length that is not finite and > 0.
  explicit InputSchedule(double tick_s);

  /// Sets ticks first, first + 1, … to `inputs` and drops every later tick set before. first may
  /// be at most end_tick() (no gap). Throws std::invalid_argument for a gap, for first below
  /// first_tick() when ticks are kept, or for non-finite inputs.
  void assign(std::uint64_t first_tick, std::span<const KnownInputs> inputs);
  /// Keeps ticks ≥ tick only (no-op for ticks not yet kept); the first tick kept is held anyway.
  void forget_before(std::uint64_t tick);

  /// [first_tick(), end_tick()): the ticks set; empty() when none is.
  std::uint64_t first_tick() const { return first_; }
  std::uint64_t end_tick() const { return first_ + ticks_.size(); }
  bool empty() const { return ticks_.empty(); }
  double tick_s() const { return tick_s_; }

  /// The inputs of tick j (held past the end, zero when empty). Throws std::out_of_range for a
  /// tick before first_tick().
  KnownInputs at(std::uint64_t tick) const;
  /// The segments of (t0, t1], t0 ≤ t1 (none for t0 = t1). Throws std::invalid_argument for
  /// t1 < t0 or a negative or non-finite time, std::out_of_range as at().
  std::vector<InputSegment> segments(double t0_s, double t1_s) const;

 private:
  bool continues(const InputSegment& s, double start_s, std::uint64_t tick) const;

  double tick_s_;
  std::uint64_t first_ = 0;
  std::deque<KnownInputs> ticks_;
};

}  // namespace qvsim::estimation
