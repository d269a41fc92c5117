// `qvsim propagate`, run as the real binary: the CSV contract of the issue (header, first row = the
// inputs, 17 significant digits, row count), every integrator, conservation through the CLI, and
// one bad input per flag and per kind of YAML error (non-zero exit, message naming flag/file:line).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "../support/shell.hpp"

namespace {

namespace fs = std::filesystem;
using qvsim::testing::ProcessResult;
using qvsim::testing::run_captured;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr const char* kHeader = "t,qx,qy,qz,qw,wx,wy,wz,energy,hx,hy,hz,newton_iters";
enum Column { T, QX, QY, QZ, QW, WX, WY, WZ, ENERGY, HX, HY, HZ, NEWTON, COLUMNS };

::testing::AssertionResult has_substr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

class QvsimPropagate : public ::testing::Test {
 protected:
  void SetUp() override {
    char dir_template[] = "/tmp/qvsim_propagate_test_XXXXXX";
    ASSERT_NE(mkdtemp(dir_template), nullptr);
    dir_ = dir_template;
  }
  void TearDown() override { fs::remove_all(dir_); }

  ProcessResult qvsim(const std::string& args) const { return run_captured(QVSIM_BINARY, args, dir_); }

  fs::path write_file(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }

  fs::path dir_;
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    lines.push_back(line);
  }
  return lines;
}

std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) {
    fields.push_back(field);
  }
  return fields;
}

// Data rows (header checked and dropped), parsed to doubles.
std::vector<std::vector<double>> rows_of(const std::string& csv) {
  const std::vector<std::string> lines = lines_of(csv);
  EXPECT_FALSE(lines.empty());
  if (lines.empty()) {
    return {};
  }
  EXPECT_EQ(lines[0], kHeader);
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<double> row;
    for (const std::string& f : fields_of(lines[i])) {
      row.push_back(std::strtod(f.c_str(), nullptr));
    }
    EXPECT_EQ(row.size(), static_cast<std::size_t>(COLUMNS)) << lines[i];
    rows.push_back(row);
  }
  return rows;
}

// Significant digits of a %g-formatted number: the digits of its mantissa, leading zeros dropped.
int significant_digits(const std::string& number) {
  std::string mantissa = number.substr(0, number.find_first_of("eE"));
  std::string digits;
  for (char c : mantissa) {
    if (c >= '0' && c <= '9') {
      digits += c;
    }
  }
  digits.erase(0, digits.find_first_not_of('0'));
  return static_cast<int>(digits.size());
}

Vector3d columns(const std::vector<double>& row, int first) { return {row[first], row[first + 1], row[first + 2]}; }

const std::string kPaperOmega = "0.7853981633974483,-0.6283185307179586,0.5235987755982988";

TEST_F(QvsimPropagate, HeaderAndFirstRowAreTheInputs) {
  const ProcessResult run = qvsim("propagate --inertia 1,2,3 --omega0 0.1,-0.2,0.3 --q0 0,0,0.6,0.8 --dt 0.1 --duration 1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(lines_of(run.out).at(0), kHeader);
  const std::vector<std::vector<double>> rows = rows_of(run.out);
  ASSERT_FALSE(rows.empty());
  const std::vector<double>& r0 = rows[0];
  EXPECT_EQ(r0[T], 0.0);
  EXPECT_EQ(columns(r0, WX), Vector3d(0.1, -0.2, 0.3));
  EXPECT_NEAR(r0[QX], 0.0, 1e-16);
  EXPECT_NEAR(r0[QY], 0.0, 1e-16);
  EXPECT_NEAR(r0[QZ], 0.6, 1e-16);
  EXPECT_NEAR(r0[QW], 0.8, 1e-16);
  EXPECT_EQ(r0[NEWTON], 0.0);
  // Independent: E = ½ ωᵀIω and h_N = R(q) I ω, R a 73.74° turn about z.
  const Vector3d w(0.1, -0.2, 0.3);
  const Matrix3d inertia = Vector3d(1, 2, 3).asDiagonal();
  EXPECT_NEAR(r0[ENERGY], 0.5 * w.dot(inertia * w), 1e-16);
  const Eigen::Quaterniond q(0.8, 0.0, 0.0, 0.6);  // (w, x, y, z)
  EXPECT_LT((columns(r0, HX) - q.toRotationMatrix() * inertia * w).norm(), 1e-15);
}

TEST_F(QvsimPropagate, NumbersCarrySeventeenSignificantDigitsAndRoundTrip) {
  const ProcessResult run = qvsim("propagate --inertia 1,2,3 --omega0 0.1,-0.2,0.3 --dt 0.1 --duration 0.5");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::string> lines = lines_of(run.out);
  ASSERT_GE(lines.size(), 3u);
  const std::vector<std::string> first = fields_of(lines[1]);
  // 0.1, −0.2, 0.3 are not binary fractions: exactly 17 digits are needed, and they restore the double.
  EXPECT_EQ(first[WX], "0.10000000000000001");
  EXPECT_EQ(first[WY], "-0.20000000000000001");
  EXPECT_EQ(first[WZ], "0.29999999999999999");
  // Every number is the %.17g form of the double it parses to (17 significant digits, trailing
  // zeros dropped), so nothing was rounded to fewer digits.
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = fields_of(lines[i]);
    for (int c = T; c <= HZ; ++c) {
      char canonical[40];
      std::snprintf(canonical, sizeof canonical, "%.17g", std::strtod(f[c].c_str(), nullptr));
      EXPECT_EQ(f[c], canonical);
      EXPECT_LE(significant_digits(f[c]), 17) << f[c];
    }
  }
}

TEST_F(QvsimPropagate, RowCountFollowsDurationDtAndEvery) {
  struct Case {
    const char* args;
    std::size_t rows;
  };
  // steps = floor(duration/dt); rows = 1 + ceil(steps/every): every `every`-th step and the last.
  for (const Case& c : {Case{"--dt 0.1 --duration 2 --every 3", 1 + 7}, Case{"--dt 0.1 --duration 1.05", 11},
                        Case{"--dt 0.25 --duration 10 --every 8", 1 + 40 / 8}, Case{"--dt 1 --duration 1", 2},
                        Case{"--dt 0.1 --duration 1 --every 20", 2}}) {
    const ProcessResult run = qvsim(std::string("propagate --inertia 1,2,3 --omega0 0.1,0.2,0.3 ") + c.args);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const std::vector<std::vector<double>> rows = rows_of(run.out);
    EXPECT_EQ(rows.size(), c.rows) << c.args;
  }
  // Steps 0, 3, ..., 18 and the last state, step 20, which --every 3 does not divide.
  const ProcessResult run = qvsim("propagate --inertia 1,2,3 --omega0 0.1,0.2,0.3 --dt 0.1 --duration 2 --every 3");
  const std::vector<std::vector<double>> rows = rows_of(run.out);
  ASSERT_EQ(rows.size(), 8u);
  for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
    EXPECT_EQ(rows[k][T], static_cast<double>(3 * k) * 0.1);
  }
  EXPECT_EQ(rows.back()[T], 20 * 0.1);
  EXPECT_GT(rows.back()[NEWTON], 0.0);  // a step's row, with its Newton count
}

TEST_F(QvsimPropagate, TimeIsTheStepCountTimesDtNotAnAccumulatedSum) {
  // Row k is at t = k·dt exactly (one rounding), where t += dt would be off by k roundings.
  const ProcessResult run = qvsim("propagate --inertia 1,2,3 --omega0 0.1,0.2,0.3 --dt 0.1 --duration 100");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::vector<double>> rows = rows_of(run.out);
  ASSERT_EQ(rows.size(), 1001u);
  double sum = 0.0;
  int sum_differs = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k][T], static_cast<double>(k) * 0.1) << "row " << k;
    sum_differs += sum != static_cast<double>(k) * 0.1 ? 1 : 0;
    sum += 0.1;
  }
  EXPECT_GT(sum_differs, 900);  // the accumulated sum would have been wrong in most rows
}

// Every number of a CSV is finite, and the text holds no inf or nan.
void expect_all_finite(const std::string& csv, const std::string& what) {
  EXPECT_EQ(csv.find("inf"), std::string::npos) << what;
  EXPECT_EQ(csv.find("nan"), std::string::npos) << what;
  for (const std::vector<double>& row : rows_of(csv)) {
    for (double x : row) {
      EXPECT_TRUE(std::isfinite(x)) << what;
    }
  }
}

TEST_F(QvsimPropagate, AnInitialStateWithInfiniteEnergyIsRefusedBeforeAnyRow) {
  // ω₀ ≈ 1e154 is finite, but ½ ω·I ω overflows: no integrator may write that first row.
  for (const std::string method : {"vi", "rk4", "midpoint", "rk45"}) {
    const ProcessResult run =
        qvsim("propagate --inertia 1,2,3 --omega0 1e154,1e154,1e154 --dt 0.1 --duration 1 --integrator " + method);
    EXPECT_EQ(run.exit_code, 2) << method;
    EXPECT_TRUE(run.out.empty()) << method;
    EXPECT_TRUE(has_substr(run.err, "--omega0 and --inertia")) << method;
    EXPECT_TRUE(has_substr(run.err, "the kinetic energy is not finite")) << method;
  }
}

TEST_F(QvsimPropagate, HostileNumbersStopTheRunWithAReasonAndNeverReachTheCsv) {
  struct Case {
    std::string args;
    std::string reason;
  };
  const std::string huge = "--inertia 1,2,3 --omega0 1e150,1e150,1e150 --dt 0.1 --duration 1 --integrator ";
  // Far past the stability limits: h|ω| = 10 (RK4's limit for the rotation is h|ω| ≈ 5.7; the
  // midpoint rule stays stable but turns by 4 atan(h|ω|/4), here 273° instead of 573°).
  const std::string past = "--inertia 1,2,3 --omega0 10,1,0 --dt 1 --duration 100 --integrator ";
  const std::vector<Case> cases = {
      {huge + "vi", "after 8 subdivisions"},
      {huge + "rk4", "rk4: state became non-finite"},
      {huge + "midpoint", "Newton did not converge"},
      {past + "rk4", "rk4: |q| = "},
      {past + "midpoint", "midpoint: a step of h*|omega| = 10.1 rad"},
  };
  for (const Case& c : cases) {
    const ProcessResult run = qvsim("propagate " + c.args);
    EXPECT_EQ(run.exit_code, 1) << c.args;
    EXPECT_TRUE(has_substr(run.err, "integration failed in step 1 of")) << c.args;
    EXPECT_TRUE(has_substr(run.err, c.reason)) << c.args;
    EXPECT_TRUE(has_substr(run.err, "the CSV ends with the last usable state, step 0 at t = 0 s")) << c.args;
    expect_all_finite(run.out, c.args);
    EXPECT_EQ(rows_of(run.out).size(), 1u) << c.args;
  }
}

TEST_F(QvsimPropagate, ARunThatLeavesTheAccuracyLimitMidwayEndsWithItsLastUsableState) {
  // Spin-up about the z axis of a spherical body: ω_z = t/2, so at dt = 0.5 the step passes
  // h|ω| = π/2 after t = 2π, in step 13. RK4 and the midpoint rule stop there; --every 5 still
  // writes the last usable state, step 12.
  const fs::path yaml = write_file("spinup.yaml",
                                   "spacecraft:\n"
                                   "  inertia_kg_m2: [2, 2, 2]\n"
                                   "  torque_ext_N_m: [0, 0, 1]\n"
                                   "initial: {omega_BN_B_rad_s: [0, 0, 0]}\n");
  for (const std::string method : {"rk4", "midpoint"}) {
    const ProcessResult run = qvsim("propagate --scenario '" + yaml.string() +
                                    "' --dt 0.5 --duration 20 --every 5 --integrator " + method);
    EXPECT_EQ(run.exit_code, 1) << method;
    EXPECT_TRUE(has_substr(run.err, "integration failed in step 13 of 40")) << method << run.err;
    EXPECT_TRUE(has_substr(run.err, "more than 90 deg per step")) << method;
    const std::vector<std::vector<double>> rows = rows_of(run.out);
    ASSERT_EQ(rows.size(), 4u) << method;  // steps 0, 5, 10 and 12
    EXPECT_EQ(rows.back()[T], 6.0) << method;
    EXPECT_NEAR(rows.back()[WZ], 3.0, 1e-9) << method;
    expect_all_finite(run.out, method);
  }
}

TEST_F(QvsimPropagate, ATinyBodyMovesExactlyLikeTheUnitBody) {
  // I = 1e-15·diag(1, 2, 3): the same ω(t) and q(t) as diag(1, 2, 3). With the old absolute Newton
  // stop (1e-14 in units of (h/2)·momentum) Newton did not iterate at all at this size.
  const std::string rest = " --omega0 " + kPaperOmega + " --dt 0.2 --duration 400";
  const ProcessResult tiny = qvsim("propagate --inertia 1e-15,2e-15,3e-15" + rest);
  const ProcessResult unit = qvsim("propagate --inertia 1,2,3" + rest);
  ASSERT_EQ(tiny.exit_code, 0) << tiny.err;
  ASSERT_EQ(unit.exit_code, 0) << unit.err;
  const std::vector<std::vector<double>> a = rows_of(tiny.out);
  const std::vector<std::vector<double>> b = rows_of(unit.out);
  ASSERT_EQ(a.size(), 2001u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 1; k < a.size(); ++k) {
    ASSERT_GE(a[k][NEWTON], 2.0) << k;
    EXPECT_LT((columns(a[k], WX) - columns(b[k], WX)).norm(), 1e-10) << k;
    for (int c = QX; c <= QW; ++c) {
      EXPECT_NEAR(a[k][c], b[k][c], 1e-10) << k;
    }
    EXPECT_NEAR(a[k][ENERGY] / b[k][ENERGY], 1e-15, 1e-25) << k;
  }
}

TEST_F(QvsimPropagate, StepsSplitPastTheFoldAreReported) {
  // h|ω| = 1.1 about a principal axis: past the VI's fold (sin θ = hω has no solution for hω > 1),
  // so every step is taken as 2 substeps; the run is fine and says so.
  const ProcessResult run = qvsim("propagate --inertia 1,2,3 --omega0 0,0,1.1 --dt 1 --duration 10");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(has_substr(run.err, "note: step 1 (from t = 0 s, h*|omega| = 1.1 rad) was split into 2 substeps"));
  EXPECT_TRUE(has_substr(run.err, "10 of 10 steps were split into substeps (at most 2 substeps per step)"));
  EXPECT_EQ(rows_of(run.out).size(), 11u);
  const ProcessResult calm = qvsim("propagate --inertia 1,2,3 --omega0 0,0,0.9 --dt 1 --duration 10");
  ASSERT_EQ(calm.exit_code, 0) << calm.err;
  EXPECT_FALSE(has_substr(calm.err, "split"));
}

TEST_F(QvsimPropagate, EveryIntegratorRunsAndAgreesWithTheOthers) {
  std::vector<Vector3d> final_omega;
  for (const std::string method : {"vi", "rk4", "midpoint", "rk45"}) {
    const fs::path out = dir_ / (method + ".csv");
    const ProcessResult run = qvsim("propagate --inertia 1,2,3 --omega0 " + kPaperOmega + " --dt 0.01 --duration 2 --integrator " +
                          method + " --out '" + out.string() + "'");
    ASSERT_EQ(run.exit_code, 0) << method << ": " << run.err;
    EXPECT_TRUE(run.out.empty()) << "--out must keep stdout free";
    const std::vector<std::vector<double>> rows = rows_of(qvsim::testing::read_text(out));
    ASSERT_EQ(rows.size(), 201u) << method;
    EXPECT_NEAR(rows.back()[T], 2.0, 1e-12) << method;
    const bool implicit = method == "vi" || method == "midpoint";
    EXPECT_EQ(rows.back()[NEWTON] > 0.0, implicit) << method << ": newton_iters " << rows.back()[NEWTON];
    final_omega.push_back(columns(rows.back(), WX));
  }
  // Four different methods on the same problem: at h|ω| ≈ 0.01 all are far more accurate than this.
  for (const Vector3d& w : final_omega) {
    EXPECT_LT((w - final_omega[1]).norm(), 1e-3);
  }
}

TEST_F(QvsimPropagate, FreeBodyVariationalRunConservesInertialMomentum) {
  const ProcessResult run = qvsim("propagate --inertia 1,2,3 --omega0 " + kPaperOmega + " --dt 0.2 --duration 400");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::vector<double>> rows = rows_of(run.out);
  ASSERT_EQ(rows.size(), 2001u);
  const Vector3d h0 = columns(rows[0], HX);
  double max_drift = 0.0;
  double max_energy_error = 0.0;
  for (const std::vector<double>& r : rows) {
    max_drift = std::max(max_drift, (columns(r, HX) - h0).norm() / h0.norm());
    max_energy_error = std::max(max_energy_error, std::abs(r[ENERGY] / rows[0][ENERGY] - 1.0));
  }
  EXPECT_LT(max_drift, 1e-12);
  EXPECT_LT(max_energy_error, 1e-12);
  // ...while the body rates really move (this is not a trivial constant solution).
  EXPECT_GT(std::abs(rows[100][WX] - rows[0][WX]), 0.1);
}

TEST_F(QvsimPropagate, NonUnitQuaternionIsNormalisedWithANote) {
  const ProcessResult run = qvsim("propagate --inertia 1,2,3 --omega0 0.1,0.2,0.3 --q0 0,0,0,2 --dt 0.1 --duration 0.1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(has_substr(run.err, "--q0"));
  EXPECT_TRUE(has_substr(run.err, "normalised"));
  EXPECT_EQ(rows_of(run.out).at(0)[QW], 1.0);
}

TEST_F(QvsimPropagate, EachBadFlagExitsNonZeroNamingTheFlag) {
  const std::string ok = " --dt 0.1 --duration 1";
  struct Case {
    std::string args;
    std::string flag;
    std::string reason;
  };
  const std::vector<Case> cases = {
      {"--inertia 1,2 --omega0 1,2,3" + ok, "--inertia", "expected 3 or 6"},
      {"--inertia 1,x,3 --omega0 1,2,3" + ok, "--inertia", "not a finite number"},
      {"--inertia 1,-2,3 --omega0 1,2,3" + ok, "--inertia", "not positive definite"},
      {"--inertia 1,1,1,2,0,0 --omega0 1,2,3" + ok, "--inertia", "not positive definite"},
      {"--omega0 1,2,3" + ok, "--inertia", "required"},
      {"--inertia 1,2,3 --omega0 1,2" + ok, "--omega0", "expected 3"},
      {"--inertia 1,2,3 --omega0 1,nan,3" + ok, "--omega0", "not a finite number"},
      {"--inertia 1,2,3" + ok, "--omega0", "required"},
      {"--inertia 1,2,3 --omega0 1,2,3 --q0 0,0,0,0" + ok, "--q0", "non-zero"},
      {"--inertia 1,2,3 --omega0 1,2,3 --q0 0,0,1" + ok, "--q0", "expected 4"},
      {"--inertia 1,2,3 --omega0 1,2,3 --integrator euler" + ok, "--integrator", "unknown method 'euler'"},
      {"--inertia 1,2,3 --omega0 1,2,3 --dt 0 --duration 1", "--dt", "must be > 0"},
      {"--inertia 1,2,3 --omega0 1,2,3 --dt -0.1 --duration 1", "--dt", "must be > 0"},
      {"--inertia 1,2,3 --omega0 1,2,3 --dt 0.1s --duration 1", "--dt", "is not a number"},
      {"--inertia 1,2,3 --omega0 1,2,3 --duration 1", "--dt", "required"},
      {"--inertia 1,2,3 --omega0 1,2,3 --dt 0.1 --duration 0", "--duration", "must be > 0"},
      {"--inertia 1,2,3 --omega0 1,2,3 --dt 0.1 --duration 0.05", "--duration", "shorter than one step"},
      {"--inertia 1,2,3 --omega0 1,2,3 --dt 1e-6 --duration 1e4", "--duration",
       "1e+10 steps of 9.9999999999999995e-07 s is more than the limit of 1000000000 steps"},
      {"--inertia 1,2,3 --omega0 1,2,3" + ok + " --every 0", "--every", "must be >= 1"},
      {"--inertia 1,2,3 --omega0 1,2,3" + ok + " --every 1.5", "--every", "not an integer"},
      {"--inertia 1,2,3 --omega0 1,2,3" + ok + " --out /nonexistent-dir/x.csv", "--out", "cannot open"},
      {"--inertia 1,2,3 --omega0 1,2,3" + ok + " --scenario /nonexistent-dir/s.yaml", "/nonexistent-dir/s.yaml",
       "cannot open"},
      {"--inertia 1,2,3 --omega0 1,2,3" + ok + " --bogus 1", "--bogus", "unknown flag"},
      {"--inertia 1,2,3 --omega0 1,2,3" + ok + " --dt 0.2", "--dt", "more than once"},
      {"--inertia 1,2,3 --omega0 1,2,3 --duration 1 --dt", "--dt", "missing value"},
  };
  for (const Case& c : cases) {
    const ProcessResult run = qvsim("propagate " + c.args);
    EXPECT_NE(run.exit_code, 0) << c.args;
    EXPECT_TRUE(has_substr(run.err, c.flag)) << c.args;
    EXPECT_TRUE(has_substr(run.err, c.reason)) << c.args;
    EXPECT_TRUE(run.out.empty()) << c.args;
  }
}

TEST_F(QvsimPropagate, InfeasibleStepFailsAfterWritingWhatWasComputed) {
  // h|ω| = 1000 is far past the VI's fold at h|ω| ≈ 1, even after its 2^8-fold subdivision.
  const fs::path out = dir_ / "fail.csv";
  const ProcessResult run =
      qvsim("propagate --inertia 1,2,3 --omega0 10,0,0 --dt 100 --duration 1000 --out '" + out.string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_TRUE(has_substr(run.err, "integration failed in step 1 of 10"));
  EXPECT_TRUE(has_substr(run.err, "from t = 0 s"));
  EXPECT_TRUE(has_substr(run.err, "Newton"));  // the step failed to converge, and says why
  const std::vector<std::vector<double>> rows = rows_of(qvsim::testing::read_text(out));
  ASSERT_EQ(rows.size(), 1u);  // the t = 0 row
  EXPECT_EQ(rows[0][WX], 10.0);
}

TEST_F(QvsimPropagate, ScenarioSuppliesRotorsDamperAndTorque) {
  const fs::path yaml = write_file("s.yaml",
                                   "spacecraft:\n"
                                   "  inertia_kg_m2: [1, 2, 3]\n"
                                   "  rotors:\n"
                                   "    momentum_N_m_s: {offset: [0.1, -0.2, 0.3], amplitude: [0.2, 0.1, -0.15],\n"
                                   "                     frequency_rad_s: [0.5, 0.5, 0.5], phase_rad: [0.3, 0, 0]}\n"
                                   "  damper: {inertia_kg_m2: 0.2, damping_N_m_s: 1, omega0_rad_s: [0, 0, 1]}\n"
                                   "initial:\n"
                                   "  omega_BN_B_rad_s: [0.5, 0.5, 0.5]\n"
                                   "integrator: {dt_s: 0.1, duration_s: 20, method: rk4}\n");
  const ProcessResult run = qvsim("propagate --scenario '" + yaml.string() + "' --omega0 0.1,0.2,0.3");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::vector<double>> rows = rows_of(run.out);
  ASSERT_EQ(rows.size(), 201u);  // dt and duration from the file
  for (const std::vector<double>& r : rows) {
    EXPECT_EQ(r[NEWTON], 0.0);  // the file's explicit rk4, not the default vi
  }
  const std::vector<double>& r0 = rows[0];
  const Vector3d w(0.1, 0.2, 0.3);  // the flag overrides the file
  EXPECT_EQ(columns(r0, WX), w);
  const Matrix3d inertia = Vector3d(1, 2, 3).asDiagonal();
  const Vector3d w_damper(0, 0, 1);
  const Vector3d rho0(0.1 + 0.2 * std::sin(0.3), -0.2, 0.3);
  // Total momentum = body + rotors + damper; energy = body + damper (ρ is an input).
  EXPECT_LT((columns(r0, HX) - (inertia * w + rho0 + 0.2 * w_damper)).norm(), 1e-15);
  EXPECT_NEAR(r0[ENERGY], 0.5 * w.dot(inertia * w) + 0.5 * 0.2 * w_damper.squaredNorm(), 1e-15);
  // Without external torque the total inertial momentum is conserved whatever ρ(t) does, and the
  // VI conserves it exactly: the exchange with wheels and damper must not show up in h. Exact up to
  // the Newton floor, 1e-14 in g-units, i.e. ~1e-13 of momentum per step at h = 0.1 (vi_spec §4).
  const ProcessResult vi = qvsim("propagate --scenario '" + yaml.string() + "' --omega0 0.1,0.2,0.3 --integrator vi");
  ASSERT_EQ(vi.exit_code, 0) << vi.err;
  const std::vector<std::vector<double>> vi_rows = rows_of(vi.out);
  ASSERT_EQ(vi_rows.size(), 201u);
  EXPECT_GT(vi_rows.back()[NEWTON], 0.0);
  for (const std::vector<double>& r : vi_rows) {
    EXPECT_LT((columns(r, HX) - columns(r0, HX)).norm(), 1e-10);
  }
  EXPECT_GT((columns(vi_rows.back(), WX) - w).norm(), 0.01);  // the rates did change
}

TEST_F(QvsimPropagate, ConstantBodyTorqueAboutASymmetryAxisSpinsUpLinearly) {
  // Spherical body, torque along body z, at rest: rotation stays about the fixed z axis and
  // ω_z(t) = τ t / I exactly; h_z = τ t. The VI's trapezoidal kicks reproduce it to round-off.
  const fs::path yaml = write_file("torque.yaml",
                                   "spacecraft:\n"
                                   "  inertia_kg_m2: [2, 2, 2]\n"
                                   "  torque_ext_N_m: [0, 0, 0.1]\n"
                                   "initial: {omega_BN_B_rad_s: [0, 0, 0]}\n");
  const ProcessResult run = qvsim("propagate --scenario '" + yaml.string() + "' --dt 0.1 --duration 10");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const std::vector<double>& r : rows_of(run.out)) {
    EXPECT_NEAR(r[WZ], 0.05 * r[T], 1e-12);
    EXPECT_NEAR(r[HZ], 0.1 * r[T], 1e-12);
    EXPECT_NEAR(r[QZ], std::sin(0.5 * 0.025 * r[T] * r[T]), 5e-3);  // angle ∫ω dt = 0.025 t²
  }
}

TEST_F(QvsimPropagate, ScenarioErrorsNameFileLineAndKey) {
  struct Case {
    std::string yaml;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"spacecraft:\n  inertia_kg_m2: [1, 2, 3]\n  rotor: {}\n", ":3: key 'spacecraft.rotor': unknown key"},
      {"spacecraft:\n  inertia_kg_m2: [1, 2, -3]\n", ":2: key 'spacecraft.inertia_kg_m2': inertia is not positive"},
      {"initial:\n  omega_BN_B_rad_s: fast\n", ":2: key 'initial.omega_BN_B_rad_s': expected a sequence"},
      {"integrator:\n  dt_s: [0.1]\n", ":2: key 'integrator.dt_s': expected a number"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const fs::path yaml = write_file("bad" + std::to_string(i) + ".yaml", cases[i].yaml);
    const ProcessResult run = qvsim("propagate --scenario '" + yaml.string() + "' --inertia 1,2,3 --omega0 1,2,3 --dt 0.1 "
                          "--duration 1");
    EXPECT_EQ(run.exit_code, 2) << cases[i].yaml;
    EXPECT_TRUE(has_substr(run.err, yaml.string() + cases[i].expect));
  }
}

TEST_F(QvsimPropagate, ShippedScenariosRun) {
  for (const char* name : {"paper_free_body.yaml", "paper_damper.yaml", "forced_gyrostat.yaml"}) {
    const std::string path = std::string(QVSIM_SOURCE_DIR) + "/scenarios/" + name;
    const ProcessResult run = qvsim("propagate --scenario '" + path + "' --duration 3 --every 1");
    ASSERT_EQ(run.exit_code, 0) << name << ": " << run.err;
    const std::vector<std::vector<double>> rows = rows_of(run.out);
    ASSERT_GE(rows.size(), 2u) << name;
    // All three start from the paper's ω0 = [π/4, −π/5, π/6].
    EXPECT_NEAR(rows[0][WX], std::numbers::pi / 4, 1e-16) << name;
    EXPECT_NEAR(rows[0][WY], -std::numbers::pi / 5, 1e-16) << name;
    EXPECT_NEAR(rows[0][WZ], std::numbers::pi / 6, 1e-16) << name;
  }
}

TEST_F(QvsimPropagate, CommandDispatch) {
  EXPECT_EQ(qvsim("--help").exit_code, 0);
  const ProcessResult unknown = qvsim("frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_TRUE(has_substr(unknown.err, "unknown command 'frobnicate'"));
  EXPECT_TRUE(has_substr(unknown.err, "usage: qvsim [flags] COMMAND"));
  EXPECT_EQ(qvsim("").exit_code, 2);
  const ProcessResult help = qvsim("propagate --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_TRUE(has_substr(help.out, "--integrator"));
}

}  // namespace
