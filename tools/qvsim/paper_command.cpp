#include "paper_command.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "cli/cli_args.hpp"
#include "plot_script.hpp"
#include "experiments/paper_runs.hpp"
#include "experiments/paper_summary.hpp"

namespace qvsim::cli {
namespace {

namespace fs = std::filesystem;
using core::IntegratorKind;
using physics::Vector3d;
using Clock = std::chrono::steady_clock;
using experiments::paper::DamperCase;
using experiments::paper::DamperRun;
using experiments::paper::FreeBodyRun;
using experiments::paper::ManifestRow;
using experiments::paper::PlotResult;
using experiments::paper::Settings;
using experiments::paper::damping_label;
using experiments::paper::format;
using experiments::paper::kCheckpointSteps;
using experiments::paper::kDampings;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

constexpr const char* kFooter =
    "Reproduces the seed's numerical examples 9A (free rigid body, h = 0.2 s, 1e6 steps) and 9B\n"
    "(Kane damper, C = 0.1, 1, 10, 100, h = 0.3 s) with I = diag(1,2,3): CSVs, PNG plots and\n"
    "DIR/summary.md (per method: energy error, momentum drift, steps, wall time).\n"
    "Exit codes: 0 ok (also when the plots were skipped), 1 an output or the plot script failed, 2 bad flags.";

struct Flags final {
  std::optional<std::string> out;
  bool quick = false;
  bool no_plots = false;
  std::optional<std::string> python;
  std::optional<std::string> plot_script;
};

// Plots of an earlier run in the same DIR would otherwise pass for this run's.
void remove_old_plots(const fs::path& dir) {
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".png" && (name.rfind("A_", 0) == 0 || name.rfind("B_", 0) == 0)) {
      fs::remove(e.path());
    }
  }
}

PlotResult make_plots(const Settings& s) {
  remove_old_plots(s.out_dir);
  if (!s.plots) {
    return {false, false, "plots skipped: --no-plots was given"};
  }
  std::fprintf(stderr, "qvsim paper: plotting with %s %s (log: %s)\n", s.python.c_str(), s.plot_script.c_str(),
               (s.out_dir / "plots.log").c_str());
  const PlotScriptResult r = run_plot_script(s.python, s.plot_script, s.out_dir);
  switch (r.outcome) {
    case PlotScriptResult::Outcome::written:
      return {true, false, "plots written (log: plots.log)"};
    case PlotScriptResult::Outcome::skipped:
      return {false, false, "plots skipped: " + r.reason};
    case PlotScriptResult::Outcome::failed:
      break;
  }
  return {false, true, "the plot script failed with " + r.reason};
}

Settings settings_of(const Flags& flags) {
  Settings s;
  s.out_dir = *flags.out;
  s.quick = flags.quick;
  s.plots = !flags.no_plots;
  s.python = flags.python.value_or(s.python);
  s.plot_script = flags.plot_script.value_or(QVSIM_PAPER_PLOT_SCRIPT);
  if (s.quick) {
    s.free_body_steps = kCheckpointSteps;
    s.free_body_every = 10;
    s.rk45_wall_budget_s = 20.0;
  }
  return s;
}

int run(const Flags& flags) {
  const Settings s = settings_of(flags);
  std::error_code ec;
  fs::create_directories(s.out_dir, ec);
  if (ec || !fs::is_directory(s.out_dir)) {
    throw UsageError("--out", "cannot create the directory '" + s.out_dir.string() + "': " + ec.message());
  }

  const Clock::time_point start = Clock::now();
  try {
    std::vector<ManifestRow> manifest;
    physics::SpacecraftModel free_body;
    free_body.inertia_B = Vector3d(1.0, 2.0, 3.0).asDiagonal();
    physics::AttitudeState x0;
    x0.omega_BN_B = Vector3d(std::numbers::pi / 4, -std::numbers::pi / 5, std::numbers::pi / 6);
    std::vector<FreeBodyRun> a;
    for (const IntegratorKind kind :
         {IntegratorKind::vi, IntegratorKind::rk4, IntegratorKind::midpoint, IntegratorKind::rk45}) {
      a.push_back(experiments::paper::run_free_body(s, kind, free_body, x0, manifest));
      std::fprintf(stderr, "qvsim paper: (A) %-8s %ld steps, %.2f s wall, max rel. energy error %.2e%s%s\n",
                   a.back().method.c_str(), a.back().outcome.steps_done, a.back().outcome.wall_s,
                   a.back().full.energy, a.back().stop_reason.empty() ? "" : "; stopped: ",
                   a.back().stop_reason.c_str());
    }
    std::vector<DamperCase> b;
    for (const double c : kDampings) {
      b.push_back(experiments::paper::run_damper_case(s, c, manifest));
      for (const DamperRun& r : b.back().runs) {
        std::fprintf(stderr, "qvsim paper: (B) C = %-4s %-8s E(end) = %.10f, max abs(E - E_ref) = %.2e%s%s\n",
                     damping_label(c).c_str(), r.method.c_str(), r.energy_end, r.max_abs_energy_error,
                     r.stop_reason.empty() ? "" : (r.unstable ? "; unstable: " : "; failed: "), r.stop_reason.c_str());
      }
    }
    experiments::paper::write_manifest(s, manifest);
    const PlotResult plots = make_plots(s);
    std::fprintf(stderr, "qvsim paper: %s\n", plots.note.c_str());
    experiments::paper::write_summary(s, a, b, plots, seconds_since(start));
    std::fprintf(stderr, "qvsim paper: wrote %s in %.1f s\n", (s.out_dir / "summary.md").c_str(),
                 seconds_since(start));
    return plots.script_crashed ? kExitFailed : kExitOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim paper: %s\n", e.what());
    return kExitFailed;
  }
}

}  // namespace

Verb add_paper_command(Command qvsim) {
  Command app = add_command(qvsim, "paper", "reproduce the paper's numerical examples 9A/9B: CSVs, plots, summary.md");
  app.footer(kFooter);
  const auto flags = std::make_shared<Flags>();
  add_text(app, "--out", flags->out, "DIR", "output directory, created if missing").required();
  add_switch(app, "--quick", flags->quick, "short run for tests: 1e5 free-body steps (2e4 s) instead of 1e6");
  add_switch(app, "--no-plots", flags->no_plots, "write the CSVs and summary.md only");
  add_text(app, "--python", flags->python, "PATH", "Python with matplotlib for the plots (default /usr/bin/python3)");
  add_text(app, "--plot-script", flags->plot_script, "PATH",
           "plotting script (default: tools/plots/paper_plots.py of the source tree)");
  return {app, [flags] { return run(*flags); }};
}

}  // namespace qvsim::cli
