// The runs of `qvsim paper` on short settings, against references that are not the code's output:
//   (A) free rigid body, I = diag(1, 2, 3), ω0 = (π/4, −π/5, π/6): E0 and |H0| in closed form; the
//       VI keeps E = ½ ωᵀIω and H_N = R(q) I ω, recomputed here from every CSV row, at round-off,
//       where RK4 (the same check) visibly does not; the maxima the run reports are those of its
//       rows when every step is written; the CSVs hold the rows trajectory_run.hpp promises.
//   (B) Kane damper: E0, |H0| and E_∞ = |H0|²/(2 λ_max(I_G + I_D 1)) in closed form; the tight
//       reference dissipates monotonically, never below E_∞, and keeps |H_N|; every method's
//       max |E − E_ref| is the one of the two CSVs.
// The manifest names what was written, each file exists with its row count. format() and
// damping_label(). Each run is at most a few hundred ms (the full runs: tools_qvsim_paper_test).
#include "experiments/paper_runs.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/csv.hpp"
#include "../support/temp_dir.hpp"

namespace qvsim::experiments::paper {
namespace {

using core::IntegratorKind;
using physics::Vector3d;
using test_support::CsvTable;
using test_support::read_csv;
using test_support::TempDir;

const Vector3d kOmega0(std::numbers::pi / 4, -std::numbers::pi / 5, std::numbers::pi / 6);
const Vector3d kInertia(1.0, 2.0, 3.0);

physics::SpacecraftModel free_body() {
  physics::SpacecraftModel m;
  m.inertia_B = kInertia.asDiagonal();
  return m;
}

physics::AttitudeState start() {
  physics::AttitudeState x;
  x.omega_BN_B = kOmega0;
  return x;
}

Settings tiny(const TempDir& dir, long steps, long every) {
  Settings s;
  s.out_dir = dir.path();
  s.plots = false;
  s.free_body_steps = steps;
  s.free_body_every = every;
  return s;
}

Vector3d omega_of(const CsvTable& t, std::size_t row) {
  return {t.number(row, "wx"), t.number(row, "wy"), t.number(row, "wz")};
}

/// Free-body invariants of a CSV row from its state alone: E = ½ ωᵀIω, H_N = R(q) I ω.
struct Invariants final {
  double energy;
  Vector3d h_N;
};
Invariants free_body_invariants(const CsvTable& t, std::size_t row) {
  const Eigen::Quaterniond q(t.number(row, "qw"), t.number(row, "qx"), t.number(row, "qy"), t.number(row, "qz"));
  const Vector3d w = omega_of(t, row);
  const Vector3d Iw = kInertia.cwiseProduct(w);
  return {0.5 * w.dot(Iw), q.normalized().toRotationMatrix() * Iw};
}

/// Largest relative deviation of the recomputed E and H_N from their start, over the rows.
std::pair<double, double> largest_drifts(const CsvTable& t, double e0, const Vector3d& h0) {
  double e = 0.0;
  double h = 0.0;
  for (std::size_t row = 0; row < t.rows.size(); ++row) {
    const Invariants x = free_body_invariants(t, row);
    e = std::max(e, std::abs(x.energy - e0) / e0);
    h = std::max(h, (x.h_N - h0).norm() / h0.norm());
  }
  return {e, h};
}

using Fields = std::vector<std::string>;
Fields fields(const ManifestRow& m) { return {m.section, m.damping, m.method, m.file, m.detail_file, m.status}; }

double e0_free_body() { return 0.5 * kOmega0.dot(kInertia.cwiseProduct(kOmega0)); }
Vector3d h0_free_body() { return kInertia.cwiseProduct(kOmega0); }

TEST(PaperFreeBody, TheViKeepsEnergyAndMomentumAtRoundOff) {
  const TempDir dir("qvsim_paper_runs_vi");
  std::vector<ManifestRow> manifest;
  const FreeBodyRun run = run_free_body(tiny(dir, 600, 7), IntegratorKind::vi, free_body(), start(), manifest);

  EXPECT_EQ(run.method, "vi");
  EXPECT_EQ(run.outcome.steps_done, 600);
  EXPECT_TRUE(run.stop_reason.empty()) << run.stop_reason;
  EXPECT_DOUBLE_EQ(run.t_end_s, 600 * kFreeBodyStep_s);
  EXPECT_NEAR(run.energy0, e0_free_body(), 1e-15 * e0_free_body());
  EXPECT_NEAR(run.momentum0, h0_free_body().norm(), 1e-15 * h0_free_body().norm());

  // The detail file holds every step of the first kDetailSteps: row 0 and steps 1..500.
  const CsvTable detail = read_csv(dir / "A_vi_first100s.csv");
  ASSERT_EQ(detail.rows.size(), static_cast<std::size_t>(kDetailSteps + 1));
  EXPECT_DOUBLE_EQ(detail.number(kDetailSteps, "t"), kDetailSteps * kFreeBodyStep_s);
  const auto [energy, momentum] = largest_drifts(detail, e0_free_body(), h0_free_body());
  EXPECT_LT(energy, 1e-13);
  EXPECT_LT(momentum, 1e-13);
  // The run's own statistics agree: at round-off too.
  EXPECT_LT(run.full.energy, 1e-13);
  EXPECT_LT(run.full.momentum, 1e-13);
  EXPECT_LT(run.full.q_norm, 1e-13);
  EXPECT_FALSE(run.reached_checkpoint);  // 600 < kCheckpointSteps

  // The decimated file: row 0, every 7th step up to 595, and the last state (step 600).
  const CsvTable every7 = read_csv(dir / "A_vi.csv");
  ASSERT_EQ(every7.rows.size(), 600u / 7 + 2);
  for (std::size_t i = 0; i + 1 < every7.rows.size(); ++i) {
    EXPECT_DOUBLE_EQ(every7.number(i, "t"), static_cast<double>(7 * i) * kFreeBodyStep_s) << i;
  }
  EXPECT_DOUBLE_EQ(every7.number(every7.rows.size() - 1, "t"), 600 * kFreeBodyStep_s);
  EXPECT_LT(largest_drifts(every7, e0_free_body(), h0_free_body()).first, 1e-13);

  ASSERT_EQ(manifest.size(), 1u);
  EXPECT_EQ(fields(manifest[0]), (Fields{"A", "", "vi", "A_vi.csv", "A_vi_first100s.csv", "completed"}));
}

// The same check on RK4 finds its drift (vi_spec §10.3: 2.4e-3 after 1e5 steps), and with every
// step written the maxima the run reports are those of its rows.
TEST(PaperFreeBody, Rk4DriftsAndItsReportedMaximaAreThoseOfItsRows) {
  const TempDir dir("qvsim_paper_runs_rk4");
  std::vector<ManifestRow> manifest;
  const FreeBodyRun run = run_free_body(tiny(dir, 300, 1), IntegratorKind::rk4, free_body(), start(), manifest);
  const CsvTable rows = read_csv(dir / "A_rk4.csv");
  ASSERT_EQ(rows.rows.size(), 301u);
  const auto [energy, momentum] = largest_drifts(rows, e0_free_body(), h0_free_body());
  EXPECT_GT(energy, 1e-8);
  EXPECT_GT(momentum, 1e-8);
  EXPECT_NEAR(run.full.energy, energy, 1e-9 * energy);
  EXPECT_NEAR(run.full.momentum, momentum, 1e-9 * momentum);
  EXPECT_NEAR(run.energy_end_rel, free_body_invariants(rows, 300).energy / e0_free_body() - 1.0, 1e-12);
  EXPECT_EQ(manifest.at(0).status, "completed");
}

TEST(PaperFreeBody, Rk45IsStoppedByItsBoundsAndTheManifestSaysSo) {
  const TempDir dir("qvsim_paper_runs_rk45");
  std::vector<ManifestRow> manifest;
  Settings s = tiny(dir, 600, 1);
  s.rk45_energy_limit = 1e-9;  // default tolerances lose more than that in the first steps
  const FreeBodyRun diverged = run_free_body(s, IntegratorKind::rk45, free_body(), start(), manifest);
  EXPECT_TRUE(diverged.diverged);
  EXPECT_TRUE(diverged.outcome.stopped_by_observer);
  EXPECT_LT(diverged.outcome.steps_done, 600);
  EXPECT_NE(diverged.stop_reason.find("relative energy error exceeded 1e-09"), std::string::npos)
      << diverged.stop_reason;
  EXPECT_GT(diverged.full.energy, 1e-9);
  const CsvTable rows = read_csv(dir / "A_rk45.csv");
  EXPECT_DOUBLE_EQ(rows.number(rows.rows.size() - 1, "t"), diverged.t_end_s);  // the last state is written

  s = tiny(dir, 600, 1);
  s.rk45_internal_step_budget = 5;
  const FreeBodyRun budget = run_free_body(s, IntegratorKind::rk45, free_body(), start(), manifest);
  EXPECT_FALSE(budget.diverged);
  EXPECT_GT(budget.internal_steps, 5);
  EXPECT_NE(budget.stop_reason.find("budget of 5 internal steps"), std::string::npos) << budget.stop_reason;

  ASSERT_EQ(manifest.size(), 2u);
  EXPECT_EQ(manifest[0].status, "stopped");
  EXPECT_EQ(manifest[1].status, "stopped");
  EXPECT_EQ(manifest[1].file, "A_rk45.csv");
}

// (B) at C = 1 N m s: E0 = ½ ω0ᵀ(I_G + I_D 1)ω0 (co-rotating start), H0 = (I_G + I_D 1) ω0.
TEST(PaperDamper, TheReferenceDissipatesMonotonicallyTowardsTheMinimumEnergy) {
  const TempDir dir("qvsim_paper_runs_damper");
  std::vector<ManifestRow> manifest;
  const DamperCase c = run_damper_case(tiny(dir, 1, 1), 1.0, manifest);

  const Vector3d total_inertia = kInertia + Vector3d::Constant(kDamperInertia);
  const double e0 = 0.5 * kOmega0.dot(total_inertia.cwiseProduct(kOmega0));
  const Vector3d h0 = total_inertia.cwiseProduct(kOmega0);
  const double e_min = h0.squaredNorm() / (2.0 * total_inertia.maxCoeff());
  EXPECT_NEAR(c.energy0, e0, 1e-15 * e0);
  EXPECT_NEAR(c.momentum0, h0.norm(), 1e-15 * h0.norm());
  EXPECT_NEAR(c.energy_limit, e_min, 1e-15 * e_min);

  const CsvTable ref = read_csv(dir / "B_C1_ref.csv");
  ASSERT_EQ(ref.rows.size(), static_cast<std::size_t>(kDamperSteps + 1));
  EXPECT_DOUBLE_EQ(ref.number(kDamperSteps, "t"), kDamperSteps * kDamperStep_s);
  EXPECT_DOUBLE_EQ(ref.number(0, "energy"), c.energy0);
  long rises = 0;
  for (std::size_t k = 0; k < ref.rows.size(); ++k) {
    const double e = ref.number(k, "energy");
    EXPECT_GE(e, e_min * (1.0 - 1e-12)) << "below the minimum energy for |H0| at row " << k;
    if (k > 0) {
      rises += e > ref.number(k - 1, "energy") + 1e-14 * e0 ? 1 : 0;  // round-off of E itself
    }
    const Vector3d h(ref.number(k, "hx"), ref.number(k, "hy"), ref.number(k, "hz"));
    EXPECT_NEAR(h.norm(), h0.norm(), 1e-9 * h0.norm()) << k;  // no external torque
  }
  EXPECT_EQ(rises, 0);
  // After 300 s at C = 1 all but a trace of the energy above E_∞ is gone (4e-6 of it).
  EXPECT_LT(c.reference.energy_end - e_min, 1e-4 * (e0 - e_min));
  EXPECT_DOUBLE_EQ(c.reference.energy_end, ref.number(kDamperSteps, "energy"));
}

TEST(PaperDamper, EveryMethodsErrorIsTheOneOfItsRowsAndTheManifestNamesItsFile) {
  const TempDir dir("qvsim_paper_runs_methods");
  std::vector<ManifestRow> manifest;
  const DamperCase c = run_damper_case(tiny(dir, 1, 1), 1.0, manifest);
  const CsvTable ref = read_csv(dir / "B_C1_ref.csv");

  ASSERT_EQ(manifest.size(), 5u);
  const std::vector<std::string> methods = {"ref", "vi", "rk45", "rk4", "midpoint"};
  ASSERT_EQ(c.runs.size(), 4u);
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const std::string file = "B_C1_" + methods[i] + ".csv";
    // vi_spec §10.4: every method is stable at C = 1.
    EXPECT_EQ(fields(manifest[i]), (Fields{"B", "1", methods[i], file, "", "completed"}));
    const CsvTable rows = read_csv(dir / file);
    ASSERT_EQ(rows.rows.size(), static_cast<std::size_t>(kDamperSteps + 1)) << file;
    if (i == 0) {
      continue;
    }
    const DamperRun& run = c.runs[i - 1];
    EXPECT_EQ(run.method, methods[i]);
    double error = 0.0;
    for (std::size_t k = 0; k < rows.rows.size(); ++k) {
      error = std::max(error, std::abs(rows.number(k, "energy") - ref.number(k, "energy")));
    }
    EXPECT_DOUBLE_EQ(run.max_abs_energy_error, error) << methods[i];  // %.17g: the values round-trip
    EXPECT_DOUBLE_EQ(run.energy_end, rows.number(kDamperSteps, "energy")) << methods[i];
  }
  // The VI's discrete energy E_d decays at every step (vi_spec §10.4: E_d rises 0), and it keeps
  // |H_N| at round-off (spec: 1.2e-12 at C = 1; here 6e-15).
  const DamperRun& vi = c.runs[0];
  ASSERT_TRUE(vi.increment_energy_rises.has_value());
  EXPECT_EQ(*vi.increment_energy_rises, 0);
  EXPECT_LT(vi.max_momentum_drift, 1e-12);
  EXPECT_FALSE(c.runs[1].increment_energy_rises.has_value());  // rk45 has none
}

// At C = 10 RK4 with h = 0.3 blows up in its first step (vi_spec §10.4): stopped as unstable,
// its file ends with the state that tripped the test.
TEST(PaperDamper, AnUnstableMethodIsStoppedAndTheManifestSaysSo) {
  const TempDir dir("qvsim_paper_runs_unstable");
  std::vector<ManifestRow> manifest;
  const DamperCase c = run_damper_case(tiny(dir, 1, 1), 10.0, manifest);
  const DamperRun& rk4 = c.runs.at(2);
  ASSERT_EQ(rk4.method, "rk4");
  EXPECT_TRUE(rk4.unstable);
  EXPECT_EQ(rk4.stop_reason.rfind("E = ", 0), 0u) << rk4.stop_reason;
  EXPECT_GT(rk4.energy_end, kBlowUpFactor * c.energy0);
  EXPECT_EQ(fields(manifest.at(3)), (Fields{"B", "10", "rk4", "B_C10_rk4.csv", "", "stopped"}));
  const CsvTable rows = read_csv(dir / "B_C10_rk4.csv");
  EXPECT_LT(rows.rows.size(), static_cast<std::size_t>(kDamperSteps + 1));
  EXPECT_DOUBLE_EQ(rows.number(rows.rows.size() - 1, "energy"), rk4.energy_end);
  EXPECT_EQ(manifest.at(0).status, "completed");  // the reference
}

TEST(PaperManifest, OneRowPerRunUnderTheColumnsThePlotScriptReads) {
  const TempDir dir("qvsim_paper_manifest");
  const std::vector<ManifestRow> rows = {{"A", "", "vi", "A_vi.csv", "A_vi_first100s.csv", "completed"},
                                         {"B", "0.1", "rk4", "B_C0.1_rk4.csv", "", "stopped"}};
  write_manifest(tiny(dir, 1, 1), rows);
  const CsvTable t = read_csv(dir / "manifest.csv");
  EXPECT_EQ(t.header, (Fields{"section", "damping", "method", "file", "detail_file", "status"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0], fields(rows[0]));
  EXPECT_EQ(t.rows[1], fields(rows[1]));
}

TEST(PaperText, FormatIsPrintfIntoAString) {
  EXPECT_EQ(format("%s = %.3f (%ld)", "E", 1.25, 7L), "E = 1.250 (7)");
  EXPECT_EQ(format("%s", ""), "");
  const std::string long_text(5000, 'x');  // longer than any fixed buffer would be
  EXPECT_EQ(format("[%s]", long_text.c_str()), "[" + long_text + "]");
  EXPECT_EQ(format("%.2e", 8.7e-11), "8.70e-11");
}

TEST(PaperText, DampingLabelsAsInTheFileNames) {
  EXPECT_EQ(damping_label(0.1), "0.1");
  EXPECT_EQ(damping_label(1.0), "1");
  EXPECT_EQ(damping_label(10.0), "10");
  EXPECT_EQ(damping_label(100.0), "100");
  EXPECT_EQ(damping_label(2.5), "2.5");
}

TEST(PaperText, AnOutputFileThatCannotBeOpenedNamesItsPath) {
  const TempDir dir("qvsim_paper_output");
  try {
    OutputFile f(dir / "missing" / "x.csv");
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing/x.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace qvsim::experiments::paper
