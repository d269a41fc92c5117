#include "experiments/paper_runs.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <memory>
#include <numbers>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "physics/variational_integrator.hpp"

namespace qvsim::experiments::paper {
namespace {

namespace fs = std::filesystem;
using core::IntegratorKind;
using physics::Vector3d;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::string run_status(const RunOutcome& outcome) {
  return outcome.failure ? "failed" : (outcome.stopped_by_observer ? "stopped" : "completed");
}

physics::SpacecraftModel damper_model(double damping) {
  physics::SpacecraftModel model;
  model.inertia_B = Vector3d(1.0, 2.0, 3.0).asDiagonal();
  model.damper = physics::KaneDamper{kDamperInertia, damping};
  return model;
}

DamperRun run_damper(const Settings& s, IntegratorKind kind, const core::IntegratorSettings& settings,
                     const std::string& label, DamperCase& c, std::vector<ManifestRow>& manifest) {
  const physics::SpacecraftModel model = damper_model(c.damping);
  physics::AttitudeState x0;
  x0.omega_BN_B = Vector3d(std::numbers::pi / 4, -std::numbers::pi / 5, std::numbers::pi / 6);
  x0.omega_DN_B = x0.omega_BN_B;  // co-rotating start
  const std::unique_ptr<physics::Propagator> p = core::make_propagator(kind, model, settings);
  p->reset(x0);
  const double e0 = p->energy();
  const Vector3d h0 = p->angular_momentum_N();
  const bool is_reference = label == "ref";
  if (is_reference) {
    c.energy0 = e0;
    c.momentum0 = h0.norm();
    const double lambda_max =
        Eigen::SelfAdjointEigenSolver<physics::Matrix3d>(model.inertia_B +
                                                         kDamperInertia * physics::Matrix3d::Identity())
            .eigenvalues()
            .maxCoeff();
    c.energy_limit = h0.squaredNorm() / (2.0 * lambda_max);
    c.reference_energy.assign(1, e0);
  }
  const auto* vi = dynamic_cast<const physics::VariationalIntegrator*>(p.get());

  DamperRun run;
  run.method = label;
  run.damping = c.damping;
  if (vi != nullptr) {
    run.increment_energy_rises = 0;
  }
  const std::string file = "B_C" + damping_label(c.damping) + "_" + label + ".csv";
  OutputFile csv(s.out_dir / file);
  RunPlan plan;
  plan.dt_s = kDamperStep_s;
  plan.steps = kDamperSteps;
  plan.sinks = {CsvSink{csv.get(), 1}};
  plan.progress_label = "qvsim paper (B) C = " + damping_label(c.damping) + " " + label;

  double e_prev = e0;
  double ed_prev = 0.0;
  const auto observer = [&](long step, const physics::Propagator& prop, const physics::StepReport& report) {
    const double e = prop.energy();
    run.internal_steps += report.substeps;
    run.rhs_evaluations += report.rhs_evaluations;
    if (is_reference) {
      c.reference_energy.push_back(e);
    } else {
      run.max_abs_energy_error =
          std::max(run.max_abs_energy_error, std::abs(e - c.reference_energy[static_cast<std::size_t>(step)]));
    }
    run.max_momentum_drift = std::max(run.max_momentum_drift, (prop.angular_momentum_N() - h0).norm() / h0.norm());
    run.node_energy_rises += e > e_prev ? 1 : 0;
    e_prev = e;
    if (vi != nullptr) {
      const double ed = vi->increment_energy();
      *run.increment_energy_rises += step > 1 && ed > ed_prev ? 1 : 0;
      ed_prev = ed;
    }
    if (!(e <= kBlowUpFactor * e0)) {
      run.stop_reason = format("E = %.3g E0 after step %ld (t = %.1f s)", e / e0, step, prop.state().t_s);
      run.unstable = true;
      return false;
    }
    return true;
  };
  run.outcome = run_trajectory(*p, plan, observer);
  csv.close();
  run.energy_end = p->energy();
  run.t_end_s = p->state().t_s;
  if (run.outcome.failure) {
    run.stop_reason = format("failed in step %ld (from t = %.1f s): %s", run.outcome.steps_done + 1,
                             run.outcome.failure_t_s, run.outcome.failure->c_str());
  }
  if (is_reference && (run.outcome.failure || run.outcome.stopped_by_observer)) {
    throw std::runtime_error("the reference run for C = " + damping_label(c.damping) + " did not complete: " +
                             run.stop_reason);
  }
  manifest.push_back({"B", damping_label(c.damping), label, file, "", run_status(run.outcome)});
  return run;
}

}  // namespace

std::string format(const char* fmt, ...) {
  std::va_list args;
  va_start(args, fmt);
  std::va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, copy);
  va_end(copy);
  std::string out(static_cast<std::size_t>(std::max(n, 0)), '\0');
  std::vsnprintf(out.data(), out.size() + 1, fmt, args);
  va_end(args);
  return out;
}

std::string damping_label(double damping) { return format("%g", damping); }

OutputFile::OutputFile(const fs::path& path) : path_(path), file_(std::fopen(path.c_str(), "w")) {
  if (file_ == nullptr) {
    throw std::runtime_error("cannot open " + path.string() + " for writing: " + std::strerror(errno));
  }
}

OutputFile::~OutputFile() {
  if (file_ != nullptr) {
    std::fclose(file_);
  }
}

void OutputFile::close() {
  const bool failed = std::ferror(file_) != 0;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed || close_failed) {
    throw std::runtime_error("writing " + path_.string() + " failed");
  }
}

FreeBodyRun run_free_body(const Settings& s, IntegratorKind kind, const physics::SpacecraftModel& model,
                          const physics::AttitudeState& x0, std::vector<ManifestRow>& manifest) {
  FreeBodyRun run;
  run.method = core::integrator_name(kind);
  run.steps_planned = s.free_body_steps;
  const std::unique_ptr<physics::Propagator> p = core::make_propagator(kind, model, core::IntegratorSettings{});
  p->reset(x0);
  const double e0 = p->energy();
  const Vector3d h0 = p->angular_momentum_N();
  run.energy0 = e0;
  run.momentum0 = h0.norm();
  const std::string file = "A_" + run.method + ".csv";
  const std::string detail_file = "A_" + run.method + "_first100s.csv";
  OutputFile csv(s.out_dir / file);
  OutputFile detail(s.out_dir / detail_file);
  RunPlan plan;
  plan.dt_s = kFreeBodyStep_s;
  plan.steps = s.free_body_steps;
  plan.sinks = {CsvSink{csv.get(), s.free_body_every}, CsvSink{detail.get(), 1, kDetailSteps}};
  plan.progress_label = "qvsim paper (A) " + run.method;

  const bool bounded = kind == IntegratorKind::rk45;
  const Clock::time_point start = Clock::now();
  const auto observer = [&](long step, const physics::Propagator& prop, const physics::StepReport& report) {
    const double rel_e = std::abs(prop.energy() - e0) / e0;
    const Vector3d h = prop.angular_momentum_N();
    Maxima& m = run.full;
    m.energy = std::max(m.energy, rel_e);
    m.momentum = std::max(m.momentum, (h - h0).norm() / h0.norm());
    m.momentum_norm = std::max(m.momentum_norm, std::abs(h.norm() - h0.norm()) / h0.norm());
    m.q_norm = std::max(m.q_norm, std::abs(prop.state().q_BN.norm() - 1.0));
    run.internal_steps += report.substeps;
    run.rhs_evaluations += report.rhs_evaluations;
    if (step == kCheckpointSteps) {
      run.checkpoint = m;
      run.reached_checkpoint = true;
      run.checkpoint_internal_steps = run.internal_steps;
      run.checkpoint_rhs_evaluations = run.rhs_evaluations;
    }
    if (!bounded) {
      return true;
    }
    const double t = prop.state().t_s;
    if (!(rel_e <= s.rk45_energy_limit)) {
      run.stop_reason = format("its relative energy error exceeded %g at t = %.1f s (E = %.1f E0)",
                               s.rk45_energy_limit, t, prop.energy() / e0);
      run.diverged = true;
      return false;
    }
    if (run.internal_steps > s.rk45_internal_step_budget) {
      run.stop_reason = format("its budget of %ld internal steps was used up at t = %.1f s (relative energy error "
                               "%.3g)", s.rk45_internal_step_budget, t, rel_e);
      return false;
    }
    if ((step & 63) == 0 && seconds_since(start) > s.rk45_wall_budget_s) {
      run.stop_reason = format("its wall-time budget of %.0f s was used up at t = %.1f s (relative energy error "
                               "%.3g)", s.rk45_wall_budget_s, t, rel_e);
      return false;
    }
    return true;
  };
  run.outcome = run_trajectory(*p, plan, observer);
  csv.close();
  detail.close();
  run.t_end_s = p->state().t_s;
  run.energy_end_rel = p->energy() / e0 - 1.0;
  if (run.outcome.failure) {
    run.stop_reason = format("the integrator failed at t = %.1f s: %s", run.outcome.failure_t_s,
                             run.outcome.failure->c_str());
  }
  manifest.push_back({"A", "", run.method, file, detail_file, run_status(run.outcome)});
  return run;
}

DamperCase run_damper_case(const Settings& s, double damping, std::vector<ManifestRow>& manifest) {
  DamperCase c;
  c.damping = damping;
  core::IntegratorSettings reference;
  reference.rk45.relative_tolerance = 1e-12;
  reference.rk45.absolute_tolerance = 1e-14;
  c.reference = run_damper(s, IntegratorKind::rk45, reference, "ref", c, manifest);
  for (const IntegratorKind kind : {IntegratorKind::vi, IntegratorKind::rk45, IntegratorKind::rk4,
                                    IntegratorKind::midpoint}) {
    c.runs.push_back(run_damper(s, kind, core::IntegratorSettings{}, std::string(core::integrator_name(kind)), c,
                                manifest));
  }
  return c;
}

void write_manifest(const Settings& s, const std::vector<ManifestRow>& manifest) {
  OutputFile out(s.out_dir / "manifest.csv");
  std::fprintf(out.get(), "section,damping,method,file,detail_file,status\n");
  for (const ManifestRow& m : manifest) {
    std::fprintf(out.get(), "%s,%s,%s,%s,%s,%s\n", m.section.c_str(), m.damping.c_str(), m.method.c_str(),
                 m.file.c_str(), m.detail_file.c_str(), m.status.c_str());
  }
  out.close();
}

}  // namespace qvsim::experiments::paper
