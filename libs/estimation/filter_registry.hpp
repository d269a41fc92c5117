#pragma once
// The dynamics-driven MEKF variants of mekf_spec §6 (mekf.hpp), by the ids of the spec's tables:
// the one list that the live estimator (estimator.filter of a scenario), `qvsim fig9 --filters`,
// the benchmarks and the Fig. 9 experiment name their filters from. Each id picks the
// ErrorStatePropagator of the filter; everything else (update, process noise) is common.
//
//   id      propagator                                           transition matrix Φ
//   ekf-eu  q̂ ⊗ exp(ω̂Δt), explicit Euler (euler_propagator)      1 + FΔt
//   ekf-e1  one RK4 step (rk4_propagator)                         1 + FΔt
//   ekf-es  RK4 substeps ≤ h_max                                  1 + FΔt over the interval
//   ekf-d1  one RK4 step                                          variational RK4
//   ekf-ds  RK4 substeps ≤ h_max (the gold standard)              chained variational RK4
//   vi-1    one VI step per sample, split only where Newton fails exact VI (vi_propagator)
//   vi-s    VI substeps ≤ h_max and ≤ 0.5 rad of rotation         chained exact VI
#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "estimation/error_state_propagator.hpp"
#include "estimation/torque_free_model.hpp"

namespace qvsim::estimation {

enum class FilterId { ekf_eu, ekf_e1, ekf_es, ekf_d1, ekf_ds, vi_1, vi_s };

/// Every id once, in the order of the table above (and of the enum).
inline constexpr std::array kFilterIds = {FilterId::ekf_eu, FilterId::ekf_e1, FilterId::ekf_es, FilterId::ekf_d1,
                                          FilterId::ekf_ds, FilterId::vi_1,   FilterId::vi_s};

/// "ekf-eu", ..., "vi-s".
std::string_view filter_name(FilterId id);
/// The id named `name` (exactly, case-sensitive). Throws std::invalid_argument for any other
/// text, with a message that quotes it and lists the known names.
FilterId parse_filter(std::string_view name);
/// The known names joined by `separator` ("ekf-eu, ekf-e1, ..." by default), for messages and help.
std::string filter_names(std::string_view separator = ", ");

/// The propagator of a filter for the torque-free model; h_max bounds the substeps of ekf-es,
/// ekf-ds and vi-s and is ignored by the others. Throws std::invalid_argument for h_max ≤ 0 (those
/// three) or an id outside the enum.
std::unique_ptr<ErrorStatePropagator> make_propagator(FilterId id, const TorqueFreeModel& model, double h_max_s);

}  // namespace qvsim::estimation
