#pragma once
// The fixed-interval run loop shared by `qvsim propagate` and `qvsim paper`: advance a propagator
// by dt, N times; write the trajectory CSV (row 0 at t = 0, then every `every`-th step, and always
// the last state computed); let an observer look at every step (statistics, blow-up detection);
// optionally refuse results that are not usable (physics/result_guard.hpp); show progress on
// stderr for long runs; and turn an IntegrationError or a refused result into a recorded outcome,
// after the rows computed so far have been written.
//
// Time: step k ends at t0 + k·dt, not at an accumulated t += dt (which drifts by k rounding
// errors): each advance() is given the step (t0 + k·dt) − t, which is dt to within an ulp of t
// and lands on t0 + k·dt exactly (Sterbenz: the subtraction is exact for t0 ≥ 0).
//
// A step the integrator had to split (a VI step past the fold, h·|ω| ≈ 1–1.22, vi_spec §7; a
// midpoint step whose Newton failed) is reported: a note on stderr at the first one, and the
// count in the outcome.
//
// CSV (issue text): header exactly kTrajectoryCsvHeader; numbers as %.17g (17 significant digits,
// round-trip exact). h = total inertial angular momentum, energy = total kinetic energy,
// newton_iters = Newton iterations of the step that produced the row (0 on row 0 and for the
// explicit methods).
#include <climits>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "physics/propagator.hpp"

namespace qvsim::experiments {

inline constexpr std::string_view kTrajectoryCsvHeader = "t,qx,qy,qz,qw,wx,wy,wz,energy,hx,hy,hz,newton_iters";

/// The most steps one run takes. The conserving methods' invariants and |q| drift by round-off,
/// ~1e-16 per step (vi_spec §10.3: the VI's energy 8.7e-11 and the midpoint rule's |q| 1.1e-10
/// after 1e6 steps); up to 1e9 steps that stays within 1e-6, their quaternion_norm_tolerance(),
/// so that every result is still a result. (1e9 VI steps are also some minutes of CPU time and,
/// written at every step, 150 GB of CSV.)
inline constexpr long kMaxTrajectorySteps = 1'000'000'000;

/// One CSV row: a state and the diagnostics written with it.
struct CsvRow final {
  physics::AttitudeState state;
  double energy = 0.0;
  physics::Vector3d h_N = physics::Vector3d::Zero();
  int newton_iterations = 0;
};
CsvRow csv_row(const physics::Propagator& propagator, int newton_iterations);

void write_csv_header(std::FILE* out);
void write_csv_row(std::FILE* out, const CsvRow& row);

/// Where rows go: row 0, every `every`-th step up to `last_step`, and the last state computed
/// (if it is not later than `last_step`).
struct CsvSink final {
  std::FILE* file = nullptr;
  long every = 1;
  long last_step = LONG_MAX;
};

/// Called after every successful step (step = 1, 2, ...); returning false ends the run there.
using StepObserver =
    std::function<bool(long step, const physics::Propagator& propagator, const physics::StepReport& report)>;

struct RunPlan final {
  double dt_s = 0.0;
  long steps = 0;  ///< 1 … kMaxTrajectorySteps
  std::vector<CsvSink> sinks;
  std::string progress_label;  ///< prefix of the stderr lines; progress when the run takes over a second
  /// Check the initial state and every result with physics::unusable_state / unusable_step: the
  /// run ends as failed at the first unusable one, which is not written (the propagator then
  /// holds it; the CSV ends with the last usable state, its energy and momentum from the model:
  /// for the VI, whose momenta are its own, equal to the step's row to round-off).
  bool check_results = false;
};

struct RunOutcome final {
  long steps_done = 0;
  bool stopped_by_observer = false;
  std::optional<std::string> failure;  ///< IntegrationError::what() of the step that failed, or why it was refused
  bool initial_state_refused = false;  ///< check_results refused the initial state: nothing was written
  double failure_t_s = 0.0;            ///< start time of the failed step
  double wall_s = 0.0;
  long newton_iterations = 0;          ///< summed over all steps
  long split_steps = 0;                ///< steps the integrator split into substeps (not for adaptive methods)
  int max_substeps = 1;                ///< the most substeps one of them took
};

/// Runs from the propagator's current state (the caller has reset() it). Throws
/// std::invalid_argument for a plan with dt ≤ 0 or steps outside 1 … kMaxTrajectorySteps.
RunOutcome run_trajectory(physics::Propagator& propagator, const RunPlan& plan, const StepObserver& observer = {});

}  // namespace qvsim::experiments
