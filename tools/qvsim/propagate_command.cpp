#include "propagate_command.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/cli_args.hpp"
#include "core/physics_scenario.hpp"
#include "core/yaml_config.hpp"
#include "experiments/trajectory_run.hpp"

namespace qvsim::cli {

using experiments::CsvSink;
using experiments::RunOutcome;
using experiments::RunPlan;
using experiments::run_trajectory;

namespace {

constexpr const char* kFooter =
    "Either --inertia, --omega0, --dt and --duration, or --scenario FILE.yaml (flags override the file).\n"
    "Writes t,qx,qy,qz,qw,wx,wy,wz,energy,hx,hy,hz,newton_iters (17 significant digits), first row\n"
    "at t = 0, row k at t = k*dt, and always the last state; h is the total inertial angular momentum,\n"
    "energy the total kinetic energy. At most 1e9 steps. Every result is checked before it is written:\n"
    "a non-finite value, |q| off 1 by more than the method's tolerance (1e-6 for vi and midpoint, 0.1\n"
    "for rk4 and rk45) or a fixed step that turns the body by more than 90 degrees ends the run (exit\n"
    "1); the CSV then ends with the last usable state. Steps the integrator split into substeps (vi\n"
    "past h*|omega| ~ 1) are reported on stderr.\n"
    "Exit codes: 0 ok, 1 integration or output failure, 2 bad input.";

struct Flags final {
  std::optional<std::vector<double>> inertia;
  std::optional<std::vector<double>> omega0;
  std::optional<std::vector<double>> q0;
  std::optional<std::string> integrator;
  std::optional<double> dt;
  std::optional<double> duration;
  std::optional<long> every;
  std::optional<std::string> out;
  std::optional<std::string> scenario;
};

struct Inputs final {
  physics::SpacecraftModel model;
  physics::AttitudeState initial;
  core::IntegratorKind kind = core::IntegratorKind::vi;
  core::IntegratorSettings settings;
  double dt_s = 0.0;
  long steps = 0;
  long every = 1;
};

// Where a setting came from, for messages: the flag, or the scenario key.
std::string origin(bool flag_given, std::string_view flag, const std::optional<std::string>& scenario_path,
                   std::string_view key) {
  if (flag_given || !scenario_path) {
    return std::string(flag);
  }
  return *scenario_path + ": key '" + std::string(key) + "'";
}

physics::Quat initial_attitude(const Flags& flags, const core::PhysicsScenario& scenario) {
  physics::Vector4d xyzw(0.0, 0.0, 0.0, 1.0);
  if (const auto& v = flags.q0) {
    xyzw = physics::Vector4d((*v)[0], (*v)[1], (*v)[2], (*v)[3]);
  } else if (scenario.q0_BN_xyzw) {
    xyzw = *scenario.q0_BN_xyzw;
  }
  const std::string where = origin(flags.q0.has_value(), "--q0", flags.scenario, "initial.q_BN");
  const double norm = xyzw.norm();
  if (!(norm > 0.0)) {
    throw UsageError(where, "must be a non-zero quaternion x,y,z,w");
  }
  if (std::abs(norm - 1.0) > 1e-6) {
    std::fprintf(stderr, "qvsim propagate: note: %s has norm %.17g; normalised to unit length\n", where.c_str(), norm);
  }
  return physics::normalized(physics::quat_from_xyzw(xyzw));
}

Inputs resolve_inputs(const Flags& flags) {
  core::PhysicsScenario scenario;
  if (flags.scenario) {
    scenario = core::load_physics_scenario(*flags.scenario);
  }

  Inputs in;
  in.settings = scenario.integrator;

  physics::Matrix3d inertia_B;
  if (flags.inertia) {
    inertia_B = core::inertia_from_components(*flags.inertia);
  } else if (scenario.inertia_B) {
    inertia_B = *scenario.inertia_B;
  } else {
    throw UsageError("--inertia", "required (or spacecraft.inertia_kg_m2 in the --scenario file)");
  }
  try {
    in.model = core::make_model(scenario, inertia_B);
  } catch (const std::invalid_argument& e) {
    throw UsageError(origin(flags.inertia.has_value(), "--inertia", flags.scenario, "spacecraft"), e.what());
  }

  physics::Vector3d omega0_B;
  if (const auto& w = flags.omega0) {
    omega0_B = physics::Vector3d((*w)[0], (*w)[1], (*w)[2]);
  } else if (scenario.omega0_B) {
    omega0_B = *scenario.omega0_B;
  } else {
    throw UsageError("--omega0", "required (or initial.omega_BN_B_rad_s in the --scenario file)");
  }
  in.initial = core::make_initial_state(scenario, initial_attitude(flags, scenario), omega0_B);

  if (const auto& name = flags.integrator) {
    const std::optional<core::IntegratorKind> kind = core::integrator_kind_from_name(*name);
    if (!kind) {
      throw UsageError("--integrator", "unknown method '" + *name + "' (known: vi, rk4, midpoint, rk45)");
    }
    in.kind = *kind;
  } else if (scenario.integrator.kind) {
    in.kind = *scenario.integrator.kind;
  }

  if (flags.dt) {
    in.dt_s = *flags.dt;
  } else if (scenario.integrator.dt_s) {
    in.dt_s = *scenario.integrator.dt_s;
  } else {
    throw UsageError("--dt", "required (or integrator.dt_s in the --scenario file)");
  }

  double duration_s = 0.0;
  if (flags.duration) {
    duration_s = *flags.duration;
  } else if (scenario.integrator.duration_s) {
    duration_s = *scenario.integrator.duration_s;
  } else {
    throw UsageError("--duration", "required (or integrator.duration_s in the --scenario file)");
  }
  // The tiny allowance makes e.g. 1/0.1 count as 10 steps despite rounding of the quotient.
  const double n = std::floor(duration_s / in.dt_s * (1.0 + 1e-12));
  const std::string duration_origin =
      origin(flags.duration.has_value(), "--duration", flags.scenario, "integrator.duration_s");
  if (n < 1.0) {
    throw UsageError(duration_origin, "shorter than one step of " + std::to_string(in.dt_s) + " s");
  }
  if (n > static_cast<double>(experiments::kMaxTrajectorySteps)) {
    char what[160];
    std::snprintf(what, sizeof what, "%.4g steps of %.17g s is more than the limit of %ld steps", n, in.dt_s,
                  experiments::kMaxTrajectorySteps);
    throw UsageError(duration_origin, what);
  }
  in.steps = static_cast<long>(n);

  if (flags.every) {
    in.every = *flags.every;
  } else if (scenario.integrator.every) {
    in.every = *scenario.integrator.every;
  }
  return in;
}

struct FileCloser final {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

int run(const Flags& flags) {
  Inputs in;
  try {
    in = resolve_inputs(flags);
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "qvsim propagate: %s\n", e.what());
    return kExitBadInput;
  }
  std::unique_ptr<std::FILE, FileCloser> file;
  if (flags.out) {
    file.reset(std::fopen(flags.out->c_str(), "w"));
    if (!file) {
      throw UsageError("--out", "cannot open '" + *flags.out + "' for writing: " + std::strerror(errno));
    }
  }

  std::FILE* out = file ? file.get() : stdout;
  std::unique_ptr<physics::Propagator> propagator = core::make_propagator(in.kind, in.model, in.settings);
  propagator->reset(in.initial);

  RunPlan plan;
  plan.dt_s = in.dt_s;
  plan.steps = in.steps;
  plan.sinks.push_back(CsvSink{out, in.every});
  plan.progress_label = "qvsim propagate (" + std::string(core::integrator_name(in.kind)) + ")";
  plan.check_results = true;
  const RunOutcome outcome = run_trajectory(*propagator, plan);
  if (outcome.initial_state_refused) {
    const std::string inputs = flags.scenario ? "the initial rates and the inertia (--omega0, --inertia, " +
                                                    *flags.scenario + ")"
                                              : std::string("--omega0 and --inertia");
    std::fprintf(stderr, "qvsim propagate: %s: %s\n", inputs.c_str(), outcome.failure->c_str());
    return kExitBadInput;
  }

  const bool write_failed = std::fflush(out) != 0 || std::ferror(out) != 0;
  if (file && std::fclose(file.release()) != 0) {
    std::fprintf(stderr, "qvsim propagate: --out: closing '%s' failed: %s\n", flags.out->c_str(), std::strerror(errno));
    return kExitFailed;
  }
  if (write_failed) {
    std::fprintf(stderr, "qvsim propagate: writing the CSV failed: %s\n", std::strerror(errno));
    return kExitFailed;
  }
  if (outcome.split_steps > 0) {
    std::fprintf(stderr, "qvsim propagate: %ld of %ld steps were split into substeps (at most %d substeps per step)\n",
                 outcome.split_steps, outcome.steps_done, outcome.max_substeps);
  }
  if (outcome.failure) {
    std::fprintf(stderr,
                 "qvsim propagate: integration failed in step %ld of %ld (from t = %.17g s, dt = %.17g s): %s\n"
                 "qvsim propagate: the CSV ends with the last usable state, step %ld at t = %.17g s\n",
                 outcome.steps_done + 1, in.steps, outcome.failure_t_s, in.dt_s, outcome.failure->c_str(),
                 outcome.steps_done, outcome.failure_t_s);
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace

Verb add_propagate_command(Command qvsim) {
  Command app = add_command(qvsim, "propagate", "integrate one attitude trajectory to CSV");
  app.footer(kFooter);
  const auto flags = std::make_shared<Flags>();
  add_numbers(app, "--inertia", flags->inertia, {3, 6}, "Ixx,Iyy,Izz[,Ixy,Ixz,Iyz]",
              "inertia matrix entries (kg m^2), symmetric positive definite");
  add_numbers(app, "--omega0", flags->omega0, {3}, "wx,wy,wz", "initial body rate omega_BN_B (rad/s, body frame)");
  add_numbers(app, "--q0", flags->q0, {4}, "x,y,z,w", "initial attitude q_BN, scalar last (default 0,0,0,1)");
  add_text(app, "--integrator", flags->integrator, "vi|rk4|midpoint|rk45", "method (default vi)");
  add_number(app, "--dt", flags->dt, core::Bound::positive, "SECONDS", "fixed step; for rk45 the output interval");
  add_number(app, "--duration", flags->duration, core::Bound::positive, "SECONDS",
             "span; the run takes floor(duration/dt) steps");
  add_integer(app, "--every", flags->every, 1, std::numeric_limits<long>::max(), "N",
              "write every N-th step (default 1); row 0 and the last state are always written");
  add_text(app, "--out", flags->out, "FILE.csv", "output file (default stdout)");
  add_text(app, "--scenario", flags->scenario, "FILE.yaml",
           "rotors, external torque, damper, defaults (see scenarios/README.md)");
  return {app, [flags] { return run(*flags); }};
}

}  // namespace qvsim::cli
