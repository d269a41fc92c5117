#include "experiments/paper_summary.hpp"

#include <algorithm>
#include <filesystem>
#include <string_view>

namespace qvsim::experiments::paper {
namespace {

namespace fs = std::filesystem;

std::string sci(double x) { return format("%.2e", x); }


// vi_spec §10.3 / §10.4: the numpy reference, as printed there (not computed here).
struct SpecFreeBody final {
  const char* method;
  const char* energy;    // max relative energy error at 1e5 / 1e6 steps
  const char* momentum;  // max ‖H − H0‖/‖H0‖ at 1e5 / 1e6 steps
  const char* q_norm;    // max |‖q‖ − 1| at 1e5 / 1e6 steps
};
constexpr SpecFreeBody kSpecFreeBody[] = {
    {"vi", "8.8e-12 / 8.7e-11", "4.5e-12 / 4.4e-11", "2.2e-14 / 6.5e-14"},
    {"rk4", "2.42e-3 / 2.33e-2", "1.11e-3 / 1.07e-2", "2.0e-3 / 1.9e-2"},
    {"midpoint", "1.1e-11 / 1.1e-10", "3.71e-3 / 3.71e-3", "1.1e-11 / 1.1e-10"},
    {"rk45", "44.8 / run not completed", "7.0 / –", "1.30 / –"},
};

struct SpecDamper final {
  double damping;
  const char* energy_vi;
  const char* energy_ref;
  const char* vi_error;
  const char* vi_node_rises;
  const char* vi_ed_rises;
  const char* vi_drift;
  const char* rk45;  // E(300) / steps / f-evals
  const char* rk45_error;
  const char* rk4;
  const char* midpoint;
};
constexpr SpecDamper kSpecDamper[] = {
    {0.1, "0.8759959598", "0.8759959312", "2.27e-2", "1 (step 0)", "0", "8.3e-13", "0.8746855 / 193 / 1202",
     "2.8e-3", "stable, E(300) = 0.8759819", "0.8759959316"},
    {1.0, "0.8760018474", "0.8759974647", "1.80e-2", "1 (step 0)", "0", "1.2e-12", "0.8758673 / 524 / 4160",
     "1.3e-4", "stable, E(300) = 0.8759889", "0.8759976572"},
    {10.0, "1.0462315860", "1.0428023295", "3.45e-3", "1 (step 0)", "0", "2.3e-14", "1.0428005 / 5427 / 36806",
     "6.1e-6", "blows up, step 1 (E > 10E0)", "1.0438715709"},
    {100.0, "1.2246233672", "1.2240161428", "9.7e-4", "432 (≤ 5.5e-4 rel.)", "0", "8.9e-14",
     "1.2240159 / 54367 / 379772", "1.2e-6", "blows up, step 1", "1.2241085426"},
};

const FreeBodyRun* find_run(const std::vector<FreeBodyRun>& runs, std::string_view method) {
  for (const FreeBodyRun& r : runs) {
    if (r.method == method) {
      return &r;
    }
  }
  return nullptr;
}

const DamperRun* find_run(const DamperCase& c, std::string_view method) {
  for (const DamperRun& r : c.runs) {
    if (r.method == method) {
      return &r;
    }
  }
  return nullptr;
}

std::string outcome_text(const RunOutcome& outcome, const std::string& stop_reason) {
  if (stop_reason.empty()) {
    return "completed";
  }
  return (outcome.failure ? "**failed**: " : "**stopped**: ") + stop_reason;
}

std::string newton_per_step(const RunOutcome& outcome) {
  if (outcome.newton_iterations == 0 || outcome.steps_done == 0) {
    return "–";
  }
  return format("%.2f", static_cast<double>(outcome.newton_iterations) / static_cast<double>(outcome.steps_done));
}

std::string rk_cost(long internal_steps, long rhs, bool adaptive) {
  if (rhs == 0) {
    return "–";
  }
  return adaptive ? format("%ld / %ld", internal_steps, rhs) : format("– / %ld", rhs);
}

void append_free_body_table(std::string& md, const std::vector<FreeBodyRun>& runs, bool at_checkpoint) {
  md += "| method | steps | span (s) | max rel. energy error | max rel. h drift ‖h−h0‖/‖h0‖ | max rel. ‖h‖ change | "
        "max abs(‖q‖−1) | E_end/E0 − 1 | internal steps / f-evals | Newton iters/step | wall time (s) | outcome |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const FreeBodyRun& r : runs) {
    if (at_checkpoint) {
      if (!r.reached_checkpoint) {
        md += format("| %s | – | – | – | – | – | – | – | – | – | – | did not reach %ld steps |\n", r.method.c_str(),
                     kCheckpointSteps);
        continue;
      }
      const Maxima& m = r.checkpoint;
      md += format("| %s | %ld | %.0f | %s | %s | %s | %s | – | %s | – | – | (first %ld steps of the run above) |\n",
                   r.method.c_str(), kCheckpointSteps, kCheckpointSteps * kFreeBodyStep_s, sci(m.energy).c_str(),
                   sci(m.momentum).c_str(), sci(m.momentum_norm).c_str(), sci(m.q_norm).c_str(),
                   rk_cost(r.checkpoint_internal_steps, r.checkpoint_rhs_evaluations, r.method == "rk45").c_str(),
                   kCheckpointSteps);
      continue;
    }
    const Maxima& m = r.full;
    md += format("| %s | %ld | %.1f | %s | %s | %s | %s | %+.2e | %s | %s | %.2f | %s |\n", r.method.c_str(),
                 r.outcome.steps_done, r.t_end_s, sci(m.energy).c_str(), sci(m.momentum).c_str(),
                 sci(m.momentum_norm).c_str(), sci(m.q_norm).c_str(), r.energy_end_rel,
                 rk_cost(r.internal_steps, r.rhs_evaluations, r.method == "rk45").c_str(),
                 newton_per_step(r.outcome).c_str(), r.outcome.wall_s, outcome_text(r.outcome, r.stop_reason).c_str());
  }
}

std::string measured_pair(const FreeBodyRun& r, double Maxima::*field, bool full_run) {
  const std::string at_checkpoint = r.reached_checkpoint ? sci(r.checkpoint.*field) : "not reached";
  std::string at_end;
  if (!full_run) {
    at_end = "not run (--quick)";
  } else if (r.stop_reason.empty()) {
    at_end = sci(r.full.*field);
  } else {
    at_end = format("%s when stopped at t = %.0f s", sci(r.full.*field).c_str(), r.t_end_s);
  }
  return at_checkpoint + " / " + at_end;
}

std::string damper_rk45_text(const DamperRun& r) {
  return format("%.7f / %ld / %ld", r.energy_end, r.internal_steps, r.rhs_evaluations);
}

std::string damper_outcome_text(const DamperRun& r) {
  return r.unstable ? "**unstable**, stopped: " + r.stop_reason : outcome_text(r.outcome, r.stop_reason);
}

std::string damper_rk4_text(const DamperRun& r) {
  if (r.unstable) {
    return "blows up: " + r.stop_reason;
  }
  if (!r.stop_reason.empty()) {
    return r.stop_reason;
  }
  return format("stable, E(300) = %.7f", r.energy_end);
}

void append_free_body_section(std::string& md, const Settings& s, const std::vector<FreeBodyRun>& a) {
  const FreeBodyRun& first = a.front();
  md += format("## (A) Free rigid body, h = %.1f s\n\n", kFreeBodyStep_s);
  md += format("E0 = %.12f J, ‖h0‖ = %.12f N m s. %ld steps per fixed-step method (%.0f s). rk45 runs over the same "
               "span unless a bound stops it first: relative energy error > %g, %ld internal steps, or %.0f s of wall "
               "time.\n\n",
               first.energy0, first.momentum0, s.free_body_steps, s.free_body_steps * kFreeBodyStep_s,
               s.rk45_energy_limit, s.rk45_internal_step_budget, s.rk45_wall_budget_s);
  append_free_body_table(md, a, false);
  const bool full_run = s.free_body_steps > kCheckpointSteps;
  if (full_run) {
    md += format("\n### (A) over the first %ld steps (%.0f s)\n\n", kCheckpointSteps,
                 kCheckpointSteps * kFreeBodyStep_s);
    append_free_body_table(md, a, true);
  }

  md += "\n### (A) next to vi_spec §10.3\n\n";
  md += "Entries are at 1e5 / 1e6 steps. The spec's numbers come from its numpy reference implementation (scipy's "
        "RK45 for rk45, which uses an RMS error norm, so its step sequence differs from ours); ours are measured "
        "by this run.\n\n";
  md += "| method | quantity | spec (numpy reference) | qvsim (measured) |\n|---|---|---|---|\n";
  for (const SpecFreeBody& spec : kSpecFreeBody) {
    const FreeBodyRun* r = find_run(a, spec.method);
    if (r == nullptr) {
      continue;
    }
    md += format("| %s | max rel. energy error | %s | %s |\n", spec.method, spec.energy,
                 measured_pair(*r, &Maxima::energy, full_run).c_str());
    md += format("| %s | max rel. h drift | %s | %s |\n", spec.method, spec.momentum,
                 measured_pair(*r, &Maxima::momentum, full_run).c_str());
    md += format("| %s | max abs(‖q‖−1) | %s | %s |\n", spec.method, spec.q_norm,
                 measured_pair(*r, &Maxima::q_norm, full_run).c_str());
  }
  if (const FreeBodyRun* r = find_run(a, "rk45"); r != nullptr) {
    md += format("| rk45 | internal steps / f-evals over the first 2e4 s | 23,891 / 167,462 | %s |\n",
                 r->reached_checkpoint
                     ? format("%ld / %ld", r->checkpoint_internal_steps, r->checkpoint_rhs_evaluations).c_str()
                     : "not reached");
  }

  md += "\n### (A) stability, in words\n\n";
  for (const FreeBodyRun& r : a) {
    const Maxima& m = r.full;
    if (!r.stop_reason.empty()) {
      const char* what = r.diverged ? "went unstable (its energy ran away) and was stopped"
                                    : (r.outcome.failure ? "failed" : "was stopped by a budget");
      md += format("- **%s %s** after %ld output steps: %s. By then its max relative energy error was %s and its h "
                   "drift %s (q is not renormalised: max abs(‖q‖−1) = %s).\n",
                   r.method.c_str(), what, r.outcome.steps_done, r.stop_reason.c_str(), sci(m.energy).c_str(),
                   sci(m.momentum).c_str(), sci(m.q_norm).c_str());
    } else if (r.method == "vi") {
      md += format("- **vi** completed; energy error %s and h drift %s: %s.\n", sci(m.energy).c_str(),
                   sci(m.momentum).c_str(),
                   m.energy < 1e-8 && m.momentum < 1e-8 ? "round-off level, no secular drift of either invariant"
                                                        : "NOT at round-off level, check the integrator");
    } else if (r.method == "midpoint") {
      md += format("- **midpoint** completed; it keeps the quadratic invariants E (error %s) and ‖h‖ (change %s), "
                   "but not the direction of h: h drift %s.\n",
                   sci(m.energy).c_str(), sci(m.momentum_norm).c_str(), sci(m.momentum).c_str());
    } else if (m.energy > 0.1) {
      md += format("- **%s went unstable** within the span (the bounds did not stop it): its energy reached "
                   "E_end = %.3g E0 (max relative error %s), h drift %s, max abs(‖q‖−1) = %s.\n",
                   r.method.c_str(), 1.0 + r.energy_end_rel, sci(m.energy).c_str(), sci(m.momentum).c_str(),
                   sci(m.q_norm).c_str());
    } else {
      md += format("- **%s** completed without blowing up; E_end/E0 − 1 = %+.2e (%s), h drift %s.\n",
                   r.method.c_str(), r.energy_end_rel, r.energy_end_rel < 0 ? "energy lost" : "energy gained",
                   sci(m.momentum).c_str());
    }
  }
}

void append_damper_section(std::string& md, const std::vector<DamperCase>& b) {
  const DamperCase& first = b.front();
  md += format("\n## (B) Kane damper, I_D = %.1f kg m², co-rotating start (ω_D0 = ω0), h = %.1f s, T = %.0f s\n\n",
               kDamperInertia, kDamperStep_s, kDamperSteps * kDamperStep_s);
  md += format("E0 = %.12f J, ‖h0‖ = %.12f N m s, E_∞ = ‖h0‖²/(2 λ_max(I_G + I_D 1)) = %.12f J. The energy error is "
               "against qvsim's own reference, Dormand–Prince 5(4) at rtol 1e-12, atol 1e-14 (row `ref`), sampled at "
               "the same 0.3 s output times. *node-E rises* counts steps with E_k > E_{k−1}; *E_d rises* the VI's "
               "increment energy (2/h²)(φ·I_Gφ + I_D γ·γ) rising from one step to the next. A run whose E exceeds "
               "%g E0 is stopped as unstable.\n\n",
               first.energy0, first.momentum0, first.energy_limit, kBlowUpFactor);
  md += "| C (N m s) | method | steps | E(300 s) | max abs(E − E_ref) | max rel. energy error | max rel. h drift "
        "‖h−h0‖/‖h0‖ | node-E rises | E_d rises | internal steps / f-evals | Newton iters/step | wall time (s) | "
        "outcome |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const DamperCase& c : b) {
    std::vector<const DamperRun*> rows = {&c.reference};
    for (const DamperRun& r : c.runs) {
      rows.push_back(&r);
    }
    for (const DamperRun* r : rows) {
      const bool is_ref = r->method == "ref";
      const bool adaptive = is_ref || r->method == "rk45";
      const std::string energy_end = r->stop_reason.empty()
                                         ? format("%.10f", r->energy_end)
                                         : format("– (E = %.3g at t = %.1f s)", r->energy_end, r->t_end_s);
      md += format("| %s | %s | %ld | %s | %s | %s | %s | %ld | %s | %s | %s | %.3f | %s |\n",
                   damping_label(c.damping).c_str(), r->method.c_str(), r->outcome.steps_done, energy_end.c_str(),
                   is_ref ? "–" : sci(r->max_abs_energy_error).c_str(),
                   is_ref ? "–" : sci(r->max_abs_energy_error / c.energy0).c_str(),
                   sci(r->max_momentum_drift).c_str(), r->node_energy_rises,
                   r->increment_energy_rises ? std::to_string(*r->increment_energy_rises).c_str() : "–",
                   rk_cost(r->internal_steps, r->rhs_evaluations, adaptive).c_str(),
                   newton_per_step(r->outcome).c_str(), r->outcome.wall_s, damper_outcome_text(*r).c_str());
    }
  }

  md += "\n### (B) next to vi_spec §10.4\n\n";
  md += "The spec's reference is DOP853 at rtol 1e-12 and its RK45 is scipy's (RMS error norm); ours are qvsim's "
        "Dormand–Prince at rtol 1e-12 and MATLAB-norm RK45. Spec values are copied from vi_spec §10.4; qvsim values "
        "are measured by this run.\n\n";
  md += "| C | quantity | spec (numpy reference) | qvsim (measured) |\n|---|---|---|---|\n";
  for (const SpecDamper& spec : kSpecDamper) {
    const auto it = std::find_if(b.begin(), b.end(), [&](const DamperCase& c) { return c.damping == spec.damping; });
    if (it == b.end()) {
      continue;
    }
    const DamperCase& c = *it;
    const DamperRun* vi = find_run(c, "vi");
    const DamperRun* rk45 = find_run(c, "rk45");
    const DamperRun* rk4 = find_run(c, "rk4");
    const DamperRun* mid = find_run(c, "midpoint");
    const std::string label = damping_label(c.damping);
    auto row = [&](const char* quantity, const char* spec_value, const std::string& ours) {
      md += format("| %s | %s | %s | %s |\n", label.c_str(), quantity, spec_value, ours.c_str());
    };
    row("E(300) vi", spec.energy_vi, format("%.10f", vi->energy_end));
    row("E(300) reference", spec.energy_ref, format("%.10f", c.reference.energy_end));
    row("max abs(E_vi − E_ref)", spec.vi_error, sci(vi->max_abs_energy_error));
    row("vi node-E rises (steps)", spec.vi_node_rises, std::to_string(vi->node_energy_rises));
    row("vi E_d rises", spec.vi_ed_rises, std::to_string(vi->increment_energy_rises.value_or(-1)));
    row("vi h drift", spec.vi_drift, sci(vi->max_momentum_drift));
    row("rk45 E(300) / steps / f-evals", spec.rk45, damper_rk45_text(*rk45));
    row("rk45 max abs(E − E_ref)", spec.rk45_error, sci(rk45->max_abs_energy_error));
    row("rk4, h = 0.3", spec.rk4, damper_rk4_text(*rk4));
    row("midpoint E(300), h = 0.3", spec.midpoint,
        mid->stop_reason.empty() ? format("%.10f", mid->energy_end) : mid->stop_reason);
  }

  md += "\n### (B) stability, in words\n\n";
  bool any = false;
  for (const DamperCase& c : b) {
    for (const DamperRun& r : c.runs) {
      if (!r.stop_reason.empty()) {
        md += format("- **%s at C = %s %s**: %s.\n", r.method.c_str(), damping_label(c.damping).c_str(),
                     r.unstable ? "went unstable" : "failed", r.stop_reason.c_str());
        any = true;
      }
    }
  }
  if (!any) {
    md += "- Every method completed every case.\n";
  }
  for (const DamperCase& c : b) {
    const DamperRun* vi = find_run(c, "vi");
    if (vi != nullptr && vi->stop_reason.empty()) {
      md += format("- vi at C = %s: E(300) = %.10f (E_∞ = %.10f), h drift %s, E_d rose on %ld steps.\n",
                   damping_label(c.damping).c_str(), vi->energy_end, c.energy_limit,
                   sci(vi->max_momentum_drift).c_str(), vi->increment_energy_rises.value_or(-1));
    }
  }
}

}  // namespace

void write_summary(const Settings& s, const std::vector<FreeBodyRun>& a, const std::vector<DamperCase>& b,
                   const PlotResult& plots, double total_wall_s) {
  std::string md;
  md += "# qvsim paper: the seed's numerical examples 9A and 9B\n\n";
  md += format("Generated by `qvsim paper%s` in %.1f s wall time in total (one process, one thread, %s). Mode: "
               "**%s**.\n\n",
               s.quick ? " --quick" : "", total_wall_s,
#ifdef NDEBUG
               "optimised build",
#else
               "**debug build**, times not representative",
#endif
               s.quick ? "quick (1e5 free-body steps, for tests)" : "full (1e6 free-body steps)");
  md += "Common setup: I = diag(1, 2, 3) kg m², ω0 = [π/4, −π/5, π/6] rad/s (body axes), q0 = [0, 0, 0, 1].\n\n";
  md += "Definitions: *max rel. energy error* = max over all steps of |E_k − E_0|/E_0 (in (B) |E_k − E_ref(t_k)|/E_0); "
        "*max rel. h drift* = max ‖h_k − h_0‖/‖h_0‖, h the total angular momentum in the inertial frame (from the "
        "normalised q; the VI's from its carried momenta); *‖h‖ change* = max |‖h_k‖ − ‖h_0‖|/‖h_0‖. The maxima run "
        "over every step, not only over the rows kept in the decimated CSVs. *steps* counts steps of h (for rk45: "
        "output intervals of h; its own adaptive steps and f-evals are listed separately). rk45 is Dormand–Prince "
        "5(4) with MATLAB ode45's max-norm error test and default tolerances (rtol 1e-3, atol 1e-6). Wall time is "
        "per run, CSV output included.\n\n";
  append_free_body_section(md, s, a);
  append_damper_section(md, b);

  md += "\n## Plots\n\n";
  if (plots.made) {
    std::vector<std::string> pngs;
    for (const fs::directory_entry& e : fs::directory_iterator(s.out_dir)) {
      if (e.path().extension() == ".png") {
        pngs.push_back(e.path().filename().string());
      }
    }
    std::sort(pngs.begin(), pngs.end());
    for (const std::string& png : pngs) {
      md += "- [" + png + "](" + png + ")\n";
    }
  } else {
    md += "**" + plots.note + ".** The CSVs and this summary are complete.\n";
  }
  md += "\n## Files\n\n";
  md += format("- `A_<method>.csv`: every %ld-th step of (A); `A_<method>_first100s.csv`: every step of the first "
               "%.0f s.\n",
               s.free_body_every, kDetailSteps * kFreeBodyStep_s);
  md += "- `B_C<C>_<method>.csv`: every step of (B); `ref` is the tight-tolerance reference.\n";
  md += "- `manifest.csv`: the runs and their outcome (read by tools/plots/paper_plots.py).\n";
  md += "- Columns: t,qx,qy,qz,qw,wx,wy,wz,energy,hx,hy,hz,newton_iters (as `qvsim propagate`).\n";

  OutputFile out(s.out_dir / "summary.md");
  std::fputs(md.c_str(), out.get());
  out.close();
}

}  // namespace qvsim::experiments::paper
