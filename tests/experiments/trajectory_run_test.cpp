// experiments::run_trajectory: the step times t0 + k·dt, the last state always written, the checks
// of RunPlan::check_results (physics/result_guard.hpp) and the count of split steps.
#include "experiments/trajectory_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "physics/rk4_integrator.hpp"
#include "physics/variational_integrator.hpp"

namespace qvsim::experiments {
namespace {

using physics::AttitudeState;
using physics::Vector3d;

physics::SpacecraftModel body() {
  physics::SpacecraftModel m;
  m.inertia_B = Vector3d(1, 2, 3).asDiagonal();
  return m;
}

AttitudeState spinning(const Vector3d& omega, double t_s = 0.0) {
  AttitudeState s;
  s.t_s = t_s;
  s.omega_BN_B = omega;
  return s;
}

// A CSV sink in memory: the rows' first column (t) and their count.
class Csv final {
 public:
  Csv() : file_(std::tmpfile()) {}
  Csv(const Csv&) = delete;
  Csv& operator=(const Csv&) = delete;
  ~Csv() { std::fclose(file_); }
  std::FILE* file() const { return file_; }
  std::vector<double> times() const {
    std::fflush(file_);
    std::rewind(file_);
    std::vector<double> t;
    char line[1024];
    bool header = true;
    while (std::fgets(line, sizeof line, file_)) {
      if (!header) {
        t.push_back(std::strtod(line, nullptr));
      }
      header = false;
    }
    return t;
  }

 private:
  std::FILE* file_;
};

TEST(TrajectoryRun, StepKEndsAtT0PlusKDt) {
  physics::VariationalIntegrator vi(body());
  vi.reset(spinning(Vector3d(0.1, 0.2, 0.3), 1.7));
  Csv csv;
  RunPlan plan;
  plan.dt_s = 0.1;
  plan.steps = 5000;
  plan.sinks = {CsvSink{csv.file(), 1}};
  const RunOutcome outcome = run_trajectory(vi, plan);
  ASSERT_EQ(outcome.steps_done, 5000);
  const std::vector<double> t = csv.times();
  ASSERT_EQ(t.size(), 5001u);
  double accumulated = 1.7;
  double accumulated_error = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    ASSERT_EQ(t[k], 1.7 + static_cast<double>(k) * 0.1) << k;
    accumulated_error = std::max(accumulated_error, std::abs(accumulated - t[k]));
    accumulated += 0.1;
  }
  EXPECT_GT(accumulated_error, 1e-12);  // what t += dt would have written
}

TEST(TrajectoryRun, TheLastStateIsWrittenWhateverEvery) {
  physics::VariationalIntegrator vi(body());
  vi.reset(spinning(Vector3d(0.1, 0.2, 0.3)));
  Csv all;
  Csv detail;
  RunPlan plan;
  plan.dt_s = 0.5;
  plan.steps = 23;
  plan.sinks = {CsvSink{all.file(), 5}, CsvSink{detail.file(), 1, 4}};
  run_trajectory(vi, plan);
  EXPECT_EQ(all.times(), (std::vector<double>{0, 2.5, 5, 7.5, 10, 11.5}));
  EXPECT_EQ(detail.times(), (std::vector<double>{0, 0.5, 1, 1.5, 2}));  // nothing after its last_step
  // A run an observer stops ends with the state it stopped at.
  Csv stopped;
  plan.sinks = {CsvSink{stopped.file(), 10}};
  vi.reset(spinning(Vector3d(0.1, 0.2, 0.3)));
  const RunOutcome outcome = run_trajectory(vi, plan, [](long step, const physics::Propagator&,
                                                         const physics::StepReport&) { return step < 13; });
  EXPECT_TRUE(outcome.stopped_by_observer);
  EXPECT_EQ(stopped.times(), (std::vector<double>{0, 5, 6.5}));
}

TEST(TrajectoryRun, ARefusedResultEndsTheRunAndIsNotWritten) {
  // RK4 spinning up about z (ω_z = t/2 on a spherical body): at dt = 0.5 a step passes
  // h|ω| = π/2 in step 13. The CSV ends with step 12; the propagator holds the refused state.
  physics::SpacecraftModel model;
  model.inertia_B = 2.0 * physics::Matrix3d::Identity();
  model.torque_ext_B = physics::Signal3::constant(Vector3d(0, 0, 1));
  physics::Rk4Integrator rk4(model);
  rk4.reset(spinning(Vector3d::Zero()));
  Csv csv;
  RunPlan plan;
  plan.dt_s = 0.5;
  plan.steps = 40;
  plan.sinks = {CsvSink{csv.file(), 5}};
  plan.check_results = true;
  const RunOutcome outcome = run_trajectory(rk4, plan);
  ASSERT_TRUE(outcome.failure);
  EXPECT_NE(outcome.failure->find("result refused: rk4: a step of h*|omega|"), std::string::npos) << *outcome.failure;
  EXPECT_EQ(outcome.steps_done, 12);
  EXPECT_EQ(outcome.failure_t_s, 6.0);
  EXPECT_EQ(csv.times(), (std::vector<double>{0, 2.5, 5, 6}));
  EXPECT_EQ(rk4.state().t_s, 6.5);
}

TEST(TrajectoryRun, AnUnusableInitialStateWritesNothing) {
  physics::VariationalIntegrator vi(body());
  vi.reset(spinning(Vector3d(1e154, 1e154, 1e154)));
  Csv csv;
  RunPlan plan;
  plan.dt_s = 0.1;
  plan.steps = 10;
  plan.sinks = {CsvSink{csv.file(), 1}};
  plan.check_results = true;
  const RunOutcome outcome = run_trajectory(vi, plan);
  EXPECT_TRUE(outcome.initial_state_refused);
  ASSERT_TRUE(outcome.failure);
  EXPECT_NE(outcome.failure->find("the initial state is not usable: vi: the kinetic energy is not finite"),
            std::string::npos);
  std::fseek(csv.file(), 0, SEEK_END);
  EXPECT_EQ(std::ftell(csv.file()), 0L);
}

TEST(TrajectoryRun, SplitStepsAreCounted) {
  // h|ω| = 1.1 about a principal axis is past the VI's fold: every step becomes 2 substeps.
  physics::VariationalIntegrator vi(body());
  vi.reset(spinning(Vector3d(0, 0, 1.1)));
  Csv csv;
  RunPlan plan;
  plan.dt_s = 1.0;
  plan.steps = 7;
  plan.sinks = {CsvSink{csv.file(), 1}};
  const RunOutcome outcome = run_trajectory(vi, plan);
  EXPECT_EQ(outcome.split_steps, 7);
  EXPECT_EQ(outcome.max_substeps, 2);
  vi.reset(spinning(Vector3d(0, 0, 0.9)));
  EXPECT_EQ(run_trajectory(vi, plan).split_steps, 0);
}

TEST(TrajectoryRun, AStepCountAboveTheBoundIsRefused) {
  physics::VariationalIntegrator vi(body());
  RunPlan plan;
  plan.dt_s = 0.1;
  plan.steps = kMaxTrajectorySteps + 1;
  EXPECT_THROW(run_trajectory(vi, plan), std::invalid_argument);
  plan.steps = 0;
  EXPECT_THROW(run_trajectory(vi, plan), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::experiments
