#pragma once
// The fixed-interval run loop shared by `qvsim propagate` and `qvsim paper`: advance a propagator
// by dt, N times; write the trajectory CSV (row 0 at t = 0, then every `every`-th step); let an
// observer look at every step (statistics, blow-up detection); show progress on stderr for long
// runs; and turn an IntegrationError into a recorded outcome, after the rows computed so far
// have been written.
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

void write_csv_header(std::FILE* out);
void write_csv_row(std::FILE* out, const physics::Propagator& propagator, int newton_iterations);

/// Where rows go: row 0 and every `every`-th step up to `last_step`.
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
  long steps = 0;
  std::vector<CsvSink> sinks;
  std::string progress_label;  ///< shown on stderr when the run takes longer than a second
};

struct RunOutcome final {
  long steps_done = 0;
  bool stopped_by_observer = false;
  std::optional<std::string> failure;  ///< IntegrationError::what() of the step that failed
  double failure_t_s = 0.0;            ///< start time of the failed step
  double wall_s = 0.0;
  long newton_iterations = 0;          ///< summed over all steps
};

/// Runs from the propagator's current state (the caller has reset() it).
RunOutcome run_trajectory(physics::Propagator& propagator, const RunPlan& plan, const StepObserver& observer = {});

}  // namespace qvsim::experiments
