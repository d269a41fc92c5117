#pragma once
// The run's tick schedule as every service derives it from the scenario (docs/services.md,
// "Lockstep"): tick k is at t_k = k·h; the run has ticks 0..last_tick (last_tick = duration/h;
// the dynamics publishes TruthState for each and steps from k to k+1 for k < last_tick); a
// service with period P acts on the ticks that are multiples of P/h.
#include <cstdint>

#include "core/sim_scenario.hpp"

namespace qvsim::services {

class TickSchedule final {
 public:
  explicit TickSchedule(const core::SimScenario& scenario);

  double tick_s() const { return tick_s_; }
  std::uint64_t last_tick() const { return last_tick_; }
  /// t_k = k·h, computed the same way by every service so that stamps compare exactly.
  double time_of(std::uint64_t k) const { return static_cast<double>(k) * tick_s_; }
  /// Ticks per period (the loader guarantees a whole number ≥ 1).
  std::uint64_t every(double period_s) const { return core::ticks_per(period_s, tick_s_); }

  /// Whether a service acting every `every` ticks acts on tick k.
  static bool due(std::uint64_t k, std::uint64_t every) { return k % every == 0; }
  /// The last tick ≤ k on which it acts.
  static std::uint64_t last_due(std::uint64_t k, std::uint64_t every) { return k - k % every; }

 private:
  double tick_s_;
  std::uint64_t last_tick_;
};

}  // namespace qvsim::services
