#pragma once
// The run's tick schedule, derived once from the scenario (docs/services.md, "Lockstep"): tick k
// is at t_k = k·h; the run has ticks 0..last_tick (last_tick = duration/h; the dynamics publishes
// TruthState for each and steps from k to k+1 for k < last_tick); a service with period P acts
// on the ticks that are multiples of P/h. Every period of the scenario is here as whole ticks
// (the loader guarantees each is a whole multiple of h), so that no consumer converts seconds to
// ticks on its own and two services cannot disagree on a period (seconds become ticks by the rule
// of core/tick_grid.hpp).
#include <cstdint>
#include <optional>
#include <vector>

#include "core/sim_scenario.hpp"
#include "core/tick_grid.hpp"

namespace qvsim::core {

class TickSchedule final {
 public:
  explicit TickSchedule(const SimScenario& scenario);

  double tick_s() const { return tick_s_; }
  std::uint64_t last_tick() const { return last_tick_; }
  /// t_k = k·h (core::tick_time), computed the same way by every service so that stamps compare
  /// exactly.
  double time_of(std::uint64_t k) const { return tick_time(k, tick_s_); }
  /// The tick of a time on the grid (core::ticks_per: the nearest), e.g. a sample's stamp.
  std::uint64_t tick_of(double t_s) const { return ticks_per(t_s, tick_s_); }

  /// Ticks between samples of sensors.vectors[i].
  std::uint64_t vector_every(std::size_t i) const { return vector_every_.at(i); }
  /// Ticks between gyro samples, if the scenario has a gyro.
  std::optional<std::uint64_t> gyro_every() const { return gyro_every_; }
  /// Ticks between estimates (estimator.output_period_s).
  std::uint64_t estimate_every() const { return estimate_every_; }
  /// Ticks between commands (controller.period_s).
  std::uint64_t control_every() const { return control_every_; }
  /// Ticks between status samples (dynamics.status_period_s).
  std::uint64_t status_every() const { return status_every_; }
  /// Ticks between the ticks on which every sensor samples: the least common multiple of the
  /// vector and gyro periods (1 without sensors).
  std::uint64_t all_sensors_every() const { return all_sensors_every_; }

  /// Whether a service acting every `every` ticks acts on tick k.
  static bool due(std::uint64_t k, std::uint64_t every) { return k % every == 0; }
  /// The last tick ≤ k on which it acts.
  static std::uint64_t last_due(std::uint64_t k, std::uint64_t every) { return k - k % every; }

 private:
  double tick_s_;
  std::uint64_t last_tick_;
  std::vector<std::uint64_t> vector_every_;
  std::optional<std::uint64_t> gyro_every_;
  std::uint64_t estimate_every_;
  std::uint64_t control_every_;
  std::uint64_t status_every_;
  std::uint64_t all_sensors_every_ = 1;
};

}  // namespace qvsim::core
