// paper::write_summary from runs made up here (no integration): every figure of the inputs appears
// in summary.md where it belongs and formatted as the tables say; the sentences follow the
// numbers (a VI at round-off or not, a method that went unstable, one stopped by a budget); the
// checkpoint table only for a run longer than kCheckpointSteps; the spec's values next to ours;
// the plots listed when made, the reason when not.
#include "experiments/paper_summary.hpp"

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/temp_dir.hpp"

namespace qvsim::experiments::paper {
namespace {

using test_support::TempDir;

FreeBodyRun free_body_run(const char* method, double energy, double momentum, double momentum_norm, double q_norm) {
  FreeBodyRun r;
  r.method = method;
  r.steps_planned = 600;
  r.outcome.steps_done = 600;
  r.outcome.wall_s = 0.25;
  r.full = {energy, momentum, momentum_norm, q_norm};
  r.t_end_s = 120.0;
  r.energy0 = 1.125;
  r.momentum0 = 2.5;
  return r;
}

std::vector<FreeBodyRun> section_a() {
  FreeBodyRun vi = free_body_run("vi", 1.5e-13, 2.5e-13, 3.5e-13, 4.5e-15);
  vi.energy_end_rel = -1.5e-13;
  vi.outcome.newton_iterations = 1200;
  FreeBodyRun rk4 = free_body_run("rk4", 0.2, 0.05, 0.04, 0.03);
  rk4.energy_end_rel = 0.15;
  rk4.rhs_evaluations = 2400;
  FreeBodyRun midpoint = free_body_run("midpoint", 1e-14, 3.7e-3, 2e-14, 1e-14);
  FreeBodyRun rk45 = free_body_run("rk45", 1e-6, 2e-6, 3e-6, 4e-6);
  rk45.outcome.steps_done = 2;
  rk45.outcome.stopped_by_observer = true;
  rk45.t_end_s = 0.4;
  rk45.internal_steps = 6;
  rk45.rhs_evaluations = 37;
  rk45.stop_reason = "its budget of 5 internal steps was used up at t = 0.4 s";
  return {vi, rk4, midpoint, rk45};
}

DamperRun damper_run(const char* method, double energy_end, double error) {
  DamperRun r;
  r.method = method;
  r.damping = 1.0;
  r.outcome.steps_done = kDamperSteps;
  r.energy_end = energy_end;
  r.max_abs_energy_error = error;
  r.t_end_s = kDamperSteps * kDamperStep_s;
  return r;
}

DamperCase damper_case(double damping) {
  DamperCase c;
  c.damping = damping;
  c.energy0 = 1.25;
  c.momentum0 = 2.375;
  c.energy_limit = 0.876;
  c.reference = damper_run("ref", 0.8759974647, 0.0);
  c.reference.internal_steps = 20000;
  c.reference.rhs_evaluations = 120000;
  DamperRun vi = damper_run("vi", 0.8760011111, 1.8e-2);
  vi.max_momentum_drift = 1.2e-12;
  vi.node_energy_rises = 1;
  vi.increment_energy_rises = 0;
  vi.outcome.newton_iterations = 3000;
  DamperRun rk45 = damper_run("rk45", 0.8758001, 1.3e-4);
  rk45.internal_steps = 600;
  rk45.rhs_evaluations = 4000;
  c.runs = {vi, rk45, damper_run("rk4", 0.8759777, 2e-5), damper_run("midpoint", 0.875997, 3e-6)};
  for (DamperRun& r : c.runs) {
    r.damping = damping;
  }
  return c;
}

class PaperSummary : public ::testing::Test {
 protected:
  PaperSummary() {
    s_.out_dir = dir_.path();
    s_.free_body_steps = 600;
    s_.free_body_every = 7;
  }
  std::string write(const std::vector<FreeBodyRun>& a, const std::vector<DamperCase>& b,
                    const PlotResult& plots = {false, false, "plots not made: no matplotlib"}) {
    write_summary(s_, a, b, plots, 12.34);
    std::ifstream in(dir_ / "summary.md");
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  TempDir dir_{"qvsim_paper_summary"};
  Settings s_;
};

#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << "missing: " << (part)
#define EXPECT_HAS_NOT(text, part) EXPECT_EQ((text).find(part), std::string::npos) << "present: " << (part)

TEST_F(PaperSummary, TheFreeBodyTableCarriesEveryFigureOfTheRuns) {
  const std::string md = write(section_a(), {damper_case(1.0)});
  EXPECT_HAS(md, "in 12.3 s wall time in total");
  EXPECT_HAS(md, "Mode: **full (1e6 free-body steps)**");
  EXPECT_HAS(md, "E0 = 1.125000000000 J, ‖h0‖ = 2.500000000000 N m s. 600 steps per fixed-step method (120 s).");
  EXPECT_HAS(md, "| vi | 600 | 120.0 | 1.50e-13 | 2.50e-13 | 3.50e-13 | 4.50e-15 | -1.50e-13 | – | 2.00 | 0.25 | "
                 "completed |\n");
  EXPECT_HAS(md, "| rk4 | 600 | 120.0 | 2.00e-01 | 5.00e-02 | 4.00e-02 | 3.00e-02 | +1.50e-01 | – / 2400 | – | 0.25 | "
                 "completed |\n");
  EXPECT_HAS(md, "| rk45 | 2 | 0.4 | 1.00e-06 | 2.00e-06 | 3.00e-06 | 4.00e-06 | +0.00e+00 | 6 / 37 | – | 0.25 | "
                 "**stopped**: its budget of 5 internal steps was used up at t = 0.4 s |\n");
  // 600 steps: no checkpoint table, and the spec comparison says what was not measured.
  EXPECT_HAS_NOT(md, "### (A) over the first");
  EXPECT_HAS(md, "| vi | max rel. energy error | 8.8e-12 / 8.7e-11 | not reached / not run (--quick) |\n");
  EXPECT_HAS(md, "| rk45 | internal steps / f-evals over the first 2e4 s | 23,891 / 167,462 | not reached |\n");
  EXPECT_HAS(md, "- `A_<method>.csv`: every 7-th step of (A); `A_<method>_first100s.csv`: every step of the first "
                 "100 s.\n");
}

TEST_F(PaperSummary, TheSentencesFollowTheNumbers) {
  std::vector<FreeBodyRun> a = section_a();
  std::string md = write(a, {damper_case(1.0)});
  EXPECT_HAS(md, "- **vi** completed; energy error 1.50e-13 and h drift 2.50e-13: round-off level, no secular drift "
                 "of either invariant.\n");
  EXPECT_HAS(md, "- **rk4 went unstable** within the span (the bounds did not stop it): its energy reached E_end = "
                 "1.15 E0 (max relative error 2.00e-01)");
  EXPECT_HAS(md, "- **midpoint** completed; it keeps the quadratic invariants E (error 1.00e-14) and ‖h‖ (change "
                 "2.00e-14), but not the direction of h: h drift 3.70e-03.\n");
  EXPECT_HAS(md, "- **rk45 was stopped by a budget** after 2 output steps: its budget of 5 internal steps");

  a[0].full.energy = 1e-6;  // a VI that drifts is called out
  a[1].full.energy = 0.01;  // an RK4 that did not blow up
  a[3].diverged = true;
  md = write(a, {damper_case(1.0)});
  EXPECT_HAS(md, "- **vi** completed; energy error 1.00e-06 and h drift 2.50e-13: NOT at round-off level");
  EXPECT_HAS(md, "- **rk4** completed without blowing up; E_end/E0 − 1 = +1.50e-01 (energy gained), h drift 5.00e-02.");
  EXPECT_HAS(md, "- **rk45 went unstable (its energy ran away) and was stopped** after 2 output steps");
}

TEST_F(PaperSummary, ARunPastTheCheckpointGetsItsTable) {
  s_.free_body_steps = 2 * kCheckpointSteps;
  std::vector<FreeBodyRun> a = section_a();
  a[0].reached_checkpoint = true;
  a[0].checkpoint = {8.5e-12, 4.25e-12, 1e-12, 2e-14};
  const std::string md = write(a, {damper_case(1.0)});
  EXPECT_HAS(md, "### (A) over the first 100000 steps (20000 s)");
  EXPECT_HAS(md, "| vi | 100000 | 20000 | 8.50e-12 | 4.25e-12 | 1.00e-12 | 2.00e-14 | – | – | – | – | (first 100000 "
                 "steps of the run above) |\n");
  EXPECT_HAS(md, "| rk4 | – | – | – | – | – | – | – | – | – | – | did not reach 100000 steps |\n");
  EXPECT_HAS(md, "| vi | max rel. energy error | 8.8e-12 / 8.7e-11 | 8.50e-12 / 1.50e-13 |\n");
  EXPECT_HAS(md, "| rk45 | max rel. energy error | 44.8 / run not completed | not reached / 1.00e-06 when stopped at "
                 "t = 0 s |\n");
}

TEST_F(PaperSummary, TheDamperTableAndTheSpecValuesNextToOurs) {
  const std::string md = write(section_a(), {damper_case(1.0)});
  EXPECT_HAS(md, "E0 = 1.250000000000 J, ‖h0‖ = 2.375000000000 N m s, E_∞ = ‖h0‖²/(2 λ_max(I_G + I_D 1)) = "
                 "0.876000000000 J.");
  EXPECT_HAS(md, "| 1 | ref | 1000 | 0.8759974647 | – | – | 0.00e+00 | 0 | – | 20000 / 120000 | – | 0.000 | "
                 "completed |\n");
  // max rel. energy error = 1.8e-2 / E0 = 1.44e-2.
  EXPECT_HAS(md, "| 1 | vi | 1000 | 0.8760011111 | 1.80e-02 | 1.44e-02 | 1.20e-12 | 1 | 0 | – | 3.00 | 0.000 | "
                 "completed |\n");
  EXPECT_HAS(md, "| 1 | rk45 | 1000 | 0.8758001000 | 1.30e-04 | 1.04e-04 | 0.00e+00 | 0 | – | 600 / 4000 | – |");
  EXPECT_HAS(md, "| 1 | E(300) vi | 0.8760018474 | 0.8760011111 |\n");
  EXPECT_HAS(md, "| 1 | E(300) reference | 0.8759974647 | 0.8759974647 |\n");
  EXPECT_HAS(md, "| 1 | max abs(E_vi − E_ref) | 1.80e-2 | 1.80e-02 |\n");
  EXPECT_HAS(md, "| 1 | rk45 E(300) / steps / f-evals | 0.8758673 / 524 / 4160 | 0.8758001 / 600 / 4000 |\n");
  EXPECT_HAS(md, "| 1 | rk4, h = 0.3 | stable, E(300) = 0.8759889 | stable, E(300) = 0.8759777 |\n");
  EXPECT_HAS(md, "| 1 | midpoint E(300), h = 0.3 | 0.8759976572 | 0.8759970000 |\n");
  EXPECT_HAS(md, "- Every method completed every case.\n");
  EXPECT_HAS(md, "- vi at C = 1: E(300) = 0.8760011111 (E_∞ = 0.8760000000), h drift 1.20e-12, E_d rose on 0 steps.\n");
  EXPECT_HAS_NOT(md, "| 0.1 | E(300) vi");  // only the cases that were run
}

TEST_F(PaperSummary, AnUnstableDamperRunIsSaidInWords) {
  DamperCase c = damper_case(10.0);
  c.runs[2].unstable = true;
  c.runs[2].stop_reason = "E = 12.3 E0 after step 1 (t = 0.3 s)";
  c.runs[2].outcome.steps_done = 1;
  c.runs[2].outcome.stopped_by_observer = true;
  c.runs[2].t_end_s = 0.3;
  c.runs[2].energy_end = 15.375;
  const std::string md = write(section_a(), {c});
  EXPECT_HAS(md, "| 10 | rk4 | 1 | – (E = 15.4 at t = 0.3 s) |");
  EXPECT_HAS(md, "**unstable**, stopped: E = 12.3 E0 after step 1 (t = 0.3 s) |\n");
  EXPECT_HAS(md, "| 10 | rk4, h = 0.3 | blows up, step 1 (E > 10E0) | blows up: E = 12.3 E0 after step 1 (t = 0.3 s) |\n");
  EXPECT_HAS(md, "- **rk4 at C = 10 went unstable**: E = 12.3 E0 after step 1 (t = 0.3 s).\n");
  EXPECT_HAS_NOT(md, "Every method completed every case");
}

TEST_F(PaperSummary, PlotsAreListedWhenMadeAndExplainedWhenNot) {
  std::string md = write(section_a(), {damper_case(1.0)});
  EXPECT_HAS(md, "**plots not made: no matplotlib.** The CSVs and this summary are complete.\n");
  for (const char* png : {"b_damper.png", "a_free_body.png"}) {
    std::ofstream(dir_ / png) << "png";
  }
  md = write(section_a(), {damper_case(1.0)}, {true, false, "plots made"});
  EXPECT_HAS(md, "## Plots\n\n- [a_free_body.png](a_free_body.png)\n- [b_damper.png](b_damper.png)\n");
  EXPECT_HAS_NOT(md, "plots not made");
}

}  // namespace
}  // namespace qvsim::experiments::paper
