#include "experiments/trajectory_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>
#include <utility>

#include "physics/result_guard.hpp"

namespace qvsim::experiments {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Prints "label: step k/N (p %)" at most once a second, starting after the first second, so short
// runs stay silent. On a terminal the line is rewritten in place; in a log it is one line each.
class Progress final {
 public:
  Progress(std::string label, long total) : label_(std::move(label)), total_(total), tty_(isatty(2) == 1) {}
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress() {
    if (printed_ && tty_) {
      std::fputc('\n', stderr);
    }
  }

  void update(long step, double t_s) {
    const double elapsed = seconds_since(start_);
    if (elapsed < next_report_s_) {
      return;
    }
    next_report_s_ = elapsed + 1.0;
    std::fprintf(stderr, "%s%s: step %ld/%ld (%.0f %%), t = %.6g s, %.0f s elapsed%s", tty_ ? "\r" : "",
                 label_.c_str(), step, total_, 100.0 * static_cast<double>(step) / static_cast<double>(total_), t_s,
                 elapsed, tty_ ? "   " : "\n");
    std::fflush(stderr);
    printed_ = true;
  }

 private:
  std::string label_;
  long total_;
  bool tty_;
  bool printed_ = false;
  Clock::time_point start_ = Clock::now();
  double next_report_s_ = 1.0;
};

}  // namespace

void write_csv_header(std::FILE* out) {
  std::fprintf(out, "%.*s\n", static_cast<int>(kTrajectoryCsvHeader.size()), kTrajectoryCsvHeader.data());
}

CsvRow csv_row(const physics::Propagator& propagator, int newton_iterations) {
  return {propagator.state(), propagator.energy(), propagator.angular_momentum_N(), newton_iterations};
}

void write_csv_row(std::FILE* out, const CsvRow& row) {
  const physics::AttitudeState& s = row.state;
  const physics::Vector4d q = physics::quat_to_xyzw(s.q_BN);
  const physics::Vector3d& h = row.h_N;
  std::fprintf(out, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", s.t_s, q[0], q[1],
               q[2], q[3], s.omega_BN_B[0], s.omega_BN_B[1], s.omega_BN_B[2], row.energy, h[0], h[1], h[2],
               row.newton_iterations);
}

RunOutcome run_trajectory(physics::Propagator& propagator, const RunPlan& plan, const StepObserver& observer) {
  if (!(plan.dt_s > 0.0) || plan.steps < 1 || plan.steps > kMaxTrajectorySteps) {
    throw std::invalid_argument("run_trajectory: need dt > 0 and 1 to " + std::to_string(kMaxTrajectorySteps) +
                                " steps");
  }
  const Clock::time_point start = Clock::now();
  RunOutcome outcome;
  if (plan.check_results) {
    if (std::optional<std::string> reason = physics::unusable_state(propagator)) {
      outcome.failure = "the initial state is not usable: " + *reason;
      outcome.initial_state_refused = true;
      return outcome;
    }
  }
  Progress progress(plan.progress_label, plan.steps);
  std::vector<long> last_written(plan.sinks.size(), 0);
  for (const CsvSink& sink : plan.sinks) {
    write_csv_header(sink.file);
    write_csv_row(sink.file, csv_row(propagator, 0));
  }
  const double t0 = propagator.state().t_s;
  // A refused result has replaced the last usable state in the propagator: its row is formed from
  // the state before the refused step (what the step was given) and the model.
  std::optional<CsvRow> last_usable;
  int last_newton_iterations = 0;
  for (long step = 1; step <= plan.steps; ++step) {
    const physics::AttitudeState before = propagator.state();
    const double dt = (t0 + static_cast<double>(step) * plan.dt_s) - before.t_s;
    if (!(dt > 0.0)) {
      outcome.failure = "the step is below the resolution of t: t + dt == t at t = " + std::to_string(before.t_s) + " s";
      outcome.failure_t_s = before.t_s;
      break;
    }
    physics::StepReport report;
    try {
      report = propagator.advance(dt);
    } catch (const physics::IntegrationError& e) {
      outcome.failure = e.what();
      outcome.failure_t_s = before.t_s;
      break;
    }
    if (plan.check_results) {
      if (std::optional<std::string> reason = physics::unusable_step(before, propagator, report)) {
        outcome.failure = "result refused: " + *reason;
        outcome.failure_t_s = before.t_s;
        last_usable = CsvRow{before, physics::kinetic_energy(propagator.model(), before),
                             physics::angular_momentum_N(propagator.model(), before), last_newton_iterations};
        break;
      }
    }
    outcome.steps_done = step;
    outcome.newton_iterations += report.newton_iterations;
    last_newton_iterations = report.newton_iterations;
    if (!propagator.adaptive() && report.substeps > 1) {
      if (outcome.split_steps == 0) {
        std::fprintf(stderr,
                     "%s: note: step %ld (from t = %.17g s, h*|omega| = %.3g rad) was split into %d substeps: the "
                     "whole step failed (for the VI: past the fold of its step equation, h*|omega| ~ 1-1.22 rad, "
                     "vi_spec 7); the summary counts the split steps\n",
                     plan.progress_label.empty() ? "run_trajectory" : plan.progress_label.c_str(), step, before.t_s,
                     dt * before.omega_BN_B.norm(), report.substeps);
      }
      ++outcome.split_steps;
      outcome.max_substeps = std::max(outcome.max_substeps, report.substeps);
    }
    for (std::size_t i = 0; i < plan.sinks.size(); ++i) {
      const CsvSink& sink = plan.sinks[i];
      if (step % sink.every == 0 && step <= sink.last_step) {
        write_csv_row(sink.file, csv_row(propagator, report.newton_iterations));
        last_written[i] = step;
      }
    }
    if (observer && !observer(step, propagator, report)) {
      outcome.stopped_by_observer = true;
      break;
    }
    if ((step & 255) == 0) {
      progress.update(step, propagator.state().t_s);
    }
  }
  // The last state computed, wherever the run ended: a refused result is not written, and the
  // propagator holds the last usable one in every other case.
  const CsvRow last = last_usable ? *last_usable : csv_row(propagator, last_newton_iterations);
  for (std::size_t i = 0; i < plan.sinks.size(); ++i) {
    if (outcome.steps_done > last_written[i] && outcome.steps_done <= plan.sinks[i].last_step) {
      write_csv_row(plan.sinks[i].file, last);
    }
  }
  outcome.wall_s = seconds_since(start);
  return outcome;
}

}  // namespace qvsim::experiments
