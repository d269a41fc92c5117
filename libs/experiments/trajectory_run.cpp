#include "experiments/trajectory_run.hpp"

#include <unistd.h>

#include <chrono>
#include <utility>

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

void write_csv_row(std::FILE* out, const physics::Propagator& propagator, int newton_iterations) {
  const physics::AttitudeState& s = propagator.state();
  const physics::Vector4d q = physics::quat_to_xyzw(s.q_BN);
  const physics::Vector3d h = propagator.angular_momentum_N();
  std::fprintf(out, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", s.t_s, q[0], q[1],
               q[2], q[3], s.omega_BN_B[0], s.omega_BN_B[1], s.omega_BN_B[2], propagator.energy(), h[0], h[1], h[2],
               newton_iterations);
}

RunOutcome run_trajectory(physics::Propagator& propagator, const RunPlan& plan, const StepObserver& observer) {
  const Clock::time_point start = Clock::now();
  Progress progress(plan.progress_label, plan.steps);
  RunOutcome outcome;
  for (const CsvSink& sink : plan.sinks) {
    write_csv_header(sink.file);
    write_csv_row(sink.file, propagator, 0);
  }
  for (long step = 1; step <= plan.steps; ++step) {
    physics::StepReport report;
    try {
      report = propagator.advance(plan.dt_s);
    } catch (const physics::IntegrationError& e) {
      outcome.failure = e.what();
      outcome.failure_t_s = propagator.state().t_s;
      break;
    }
    outcome.steps_done = step;
    outcome.newton_iterations += report.newton_iterations;
    for (const CsvSink& sink : plan.sinks) {
      if (step % sink.every == 0 && step <= sink.last_step) {
        write_csv_row(sink.file, propagator, report.newton_iterations);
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
  outcome.wall_s = seconds_since(start);
  return outcome;
}

}  // namespace qvsim::experiments
