#pragma once
// The series and key figures of `qvsim report`, computed from a Recording (report_data.hpp).
//
// Matching. Samples are matched by header.tick. When a topic carries a tick more than once (a
// restarted service repeating ticks), the last one received counts. Vector measurements are one
// per (tick, sensor_id).
//
// Attitude error, estimate against truth of the same tick. The estimator's error state is the
// body-frame right error of mekf_spec.md ("error quaternion"): q = q̂ ⊗ exp(δθ), δθ in body axes,
// with physics/quaternion.hpp's convention (scalar last, Hamilton, q_BN body → inertial). So
//     δθ_B = log(q̂⁻¹ ⊗ q)        (physics::log_map: shortest rotation, q and −q agree)
// which is 2·vec(q̂⁻¹ ⊗ q) to first order and is the quantity whose covariance is the leading 3×3
// block of the estimate's covariance: its bounds are ±3 √P_ii (i = x, y, z). Reported: |δθ| at
// the last matched tick, its RMS over all matched ticks and over those in the second half of the
// run (t ≥ t_first + duration/2, after the start-up transient), its largest value, the per-axis
// RMS and the fraction of matched ticks with |δθ_i| ≤ 3σ_i.
//
// Measurement residual, each vector measurement against the estimate of its tick:
//     r_B = b_B − R(q̂)ᵀ r_N,
// in the units of r_N, with the measurement's σ alongside. A posterior residual when the estimate
// of that tick includes the measurement.
//
// Pointing error (when a target is given: the scenario's controller.target_q_RN, the attitude the
// controller drives q_BN to): the rotation angle of q_RN⁻¹ ⊗ q_BN of the truth.
//
// Energy and momentum drift relative to the first truth sample: (E − E₀)/E₀ and
// |H_N − H_N₀| / |H_N₀| (NaN when E₀ or |H_N₀| is 0). Wheel torques are internal, so with only
// wheels acting H_N is conserved and its drift measures the integrator; E changes with the
// work the wheels do.
//
// Per topic: rate = (n − 1) / (span of the topic's own samples), in simulated time (header.sim_time_s)
// and in recorder time (MCAP log time); latency = log time − publish time (ms), percentiles by
// nearest rank: the p-th of n sorted values is x[⌈p·n/100⌉ − 1]; sequence gaps = per writer
// (header.source) the header.seq values missing between its smallest and largest kept one.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "physics/quaternion.hpp"
#include "report/data.hpp"

namespace qvsim::report {

struct AttitudeErrorRow final {
  std::uint64_t tick = 0;
  double t_s = 0.0;  ///< the estimate's header.sim_time_s
  Eigen::Vector3d dtheta_B = Eigen::Vector3d::Zero();  ///< rad
  Eigen::Vector3d sigma3_B = Eigen::Vector3d::Zero();  ///< 3 √P_ii, rad (NaN without a usable P_ii)
  double angle_rad = 0.0;                              ///< |δθ|
};

struct ResidualRow final {
  std::uint64_t tick = 0;
  double t_s = 0.0;
  std::uint32_t sensor_id = 0;
  Eigen::Vector3d r_B = Eigen::Vector3d::Zero();
  double sigma = 0.0;
};

/// One truth sample per tick with its derived quantities.
struct TruthRow final {
  const Received<messages::TruthState>* state = nullptr;  ///< into the Recording
  double energy_drift = 0.0;    ///< (E − E₀)/E₀
  double momentum_drift = 0.0;  ///< |H − H₀| / |H₀|
  double pointing_error_rad = 0.0;  ///< NaN without a target
};

/// The time series, ordered by tick. Pointers refer into the Recording they were built from.
struct Series final {
  std::vector<TruthRow> truth;
  std::vector<const Received<messages::AttitudeEstimate>*> estimates;
  std::vector<const Received<messages::ActuatorCommand>*> commands;
  std::vector<AttitudeErrorRow> attitude_error;
  std::vector<ResidualRow> residuals;
  std::size_t estimates_without_truth = 0;       ///< no truth sample of their tick
  std::size_t measurements_without_estimate = 0; ///< no estimate of their tick
};

Series build_series(const Recording& recording, const std::optional<physics::Quat>& target_q_RN);

struct LatencyStats final {
  std::size_t count = 0;
  double p50_ms = 0.0;  ///< NaN when count is 0, as the others
  double p99_ms = 0.0;
  double max_ms = 0.0;
  double mean_ms = 0.0;
};
LatencyStats latency_stats(std::vector<double> latency_ms);

struct TopicFigures final {
  std::string topic;
  std::string schema_name;
  std::uint64_t messages = 0;
  std::uint64_t kept = 0;
  std::uint64_t decode_failures = 0;
  std::uint64_t invalid = 0;
  double rate_sim_hz = 0.0;   ///< NaN with fewer than 2 samples or no time span
  double rate_wall_hz = 0.0;  ///< over MCAP log time, all messages of the channel
  std::uint64_t sequence_gaps = 0;
  LatencyStats latency;
};

struct AttitudeFigures final {
  std::size_t matched = 0;
  std::uint64_t final_tick = 0;
  double final_rad = 0.0;
  double rms_rad = 0.0;
  double rms_second_half_rad = 0.0;  ///< NaN if no matched tick lies there
  double max_rad = 0.0;
  Eigen::Vector3d rms_axis_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d within_3sigma = Eigen::Vector3d::Zero();  ///< fraction of matched ticks, per axis
};

struct ResidualFigures final {
  std::uint32_t sensor_id = 0;
  std::size_t count = 0;
  Eigen::Vector3d rms_B = Eigen::Vector3d::Zero();
  double rms_norm = 0.0;
  double mean_sigma = 0.0;
};

struct Figures final {
  std::size_t ticks = 0;  ///< distinct truth ticks
  std::uint64_t first_tick = 0;
  std::uint64_t last_tick = 0;
  double duration_sim_s = 0.0;   ///< truth sim-time span (every kept sample's if there is no truth)
  double duration_wall_s = 0.0;  ///< MCAP log-time span of all messages
  std::vector<TopicFigures> topics;  ///< channel order
  std::optional<AttitudeFigures> attitude;
  std::optional<double> final_pointing_rad;
  std::optional<double> max_abs_energy_drift;
  std::optional<double> final_energy_drift;
  std::optional<double> max_momentum_drift;
  std::vector<ResidualFigures> residuals;  ///< by sensor id
};

Figures compute_figures(const Recording& recording, const Series& series);

}  // namespace qvsim::report
