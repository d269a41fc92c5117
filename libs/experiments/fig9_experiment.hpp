#pragma once
// The Fig. 9 experiment of Manchester & Peck (2016) as specified in mekf_spec §2 and §9: a
// torque-free body J = diag(1, 2, 3) kg m² from q₀ = 1, ω₀ = [4, −5, 6] deg/s, sun and magnetometer
// vectors (σ = 0.01 per component, not renormalised) at every sample t_k = kΔt, filters
// initialised from TRIAD on the first pair (used for TRIAD only, not as an update) and
// ω̂₀ = ω₀ + N(0, σ_ω0²), run for 400 s; metrics over t ≥ 200 s at the measurement times.
//
// Truth: physics::Rk4Integrator with steps ≤ 0.01 s between samples (the spec: RK4 at h ≤ 0.01 s
// matches DOP853 at 1e-12 to ≪ 1e-9 rad), computed once per sample period and shared.
// Per (seed, period) every filter sees the same measurements and the same ω̂₀. Random streams
// derive from the seed only (derive_seed(seed, 1|2|3) for sun, magnetometer, ω̂₀), and the runs
// are spread over `threads` workers with results stored per job, so the table is bit-identical
// whatever the thread count.
//
// Metrics per (filter, period), pooled over the runs that did not diverge:
//   rms_deg = √(mean of e²), e = attitude error angle of the posterior (deg),
//   nees    = mean of δxᵀ P⁻¹ δx, δx = [log(q̂† ⊗ q_true); ω_true − ω̂].
// A run diverges if its final error exceeds the threshold (10°) or on any failure of the filter
// (propagation failure, update failure, P not positive definite); it then stops.
#include <cstdint>
#include <functional>
#include <numbers>
#include <vector>

#include <Eigen/Core>

#include "estimation/filter_registry.hpp"
#include "estimation/mekf_update.hpp"

namespace qvsim::experiments {

using estimation::FilterId;
using estimation::UpdateMode;

/// ekf-eu, ekf-e1, ekf-es, ekf-ds, vi-1, vi-s (the comparison set; filter_registry.hpp).
std::vector<FilterId> fig9_default_filters();

struct Fig9Scenario final {
  Eigen::Matrix3d inertia_B = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
  Eigen::Vector3d omega0_B = Eigen::Vector3d(4.0, -5.0, 6.0) * (std::numbers::pi / 180.0);
  Eigen::Vector3d sun_N = Eigen::Vector3d(1.0, 0.0, 0.0);
  Eigen::Vector3d mag_N = Eigen::Vector3d(0.5, 0.5, 0.70710678118654752440);
  double sigma = 0.01;                                            ///< per component
  double sigma_omega0 = 0.5 * std::numbers::pi / 180.0;    ///< rad/s
  double duration_s = 400.0;
  double metrics_start_s = 200.0;
  double truth_step_s = 0.01;
};

struct Fig9Config final {
  Fig9Scenario scenario;
  std::vector<FilterId> filters = fig9_default_filters();
  std::vector<double> periods_s = {0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0};
  int seeds = 20;
  std::uint64_t first_seed = 0;
  double process_noise_psd = 1e-10;  ///< q_w (rad²/s³)
  double h_max_s = 0.1;
  UpdateMode update_mode = UpdateMode::batch;
  double divergence_threshold_deg = 10.0;
  int threads = 2;
};

struct Fig9Cell final {
  FilterId filter = FilterId::ekf_ds;
  double period_s = 0.0;
  double rms_deg = 0.0;  ///< NaN if every run diverged
  double nees = 0.0;     ///< NaN if every run diverged
  int diverged = 0;
  int runs = 0;
};

/// progress(done, total) is called after each (seed, period) job, from the worker threads but
/// never concurrently.
using Fig9Progress = std::function<void(int done, int total)>;

/// Cells in the order filters × periods (filter-major). Throws std::invalid_argument for a bad
/// configuration (no filters or periods, period ≤ 0 or > duration, seeds < 1, threads < 1).
std::vector<Fig9Cell> run_fig9(const Fig9Config& config, const Fig9Progress& progress = {});

}  // namespace qvsim::experiments
