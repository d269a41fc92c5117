// report.json and summary.md of a recording built by hand (tests/support/report_by_hand.hpp),
// its figures computed from the Series put in: the JSON parses and carries those figures (worked
// out here from the numbers of report_by_hand.hpp, degrees where the file says deg); the Markdown
// warns that the recording is incomplete exactly when it is. Three recordings: complete, of a run
// stopped at tick 1 (a closed file, so complete too), and incomplete (a tolerant scan that
// stopped early). incomplete_warning also on a real cut file read in tolerant mode.
#include "report/summary.hpp"

#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/report_by_hand.hpp"
#include "../support/report_recordings.hpp"
#include "../support/temp_dir.hpp"

namespace qvsim::report {
namespace {

using nlohmann::json;
using report_test::ByHand;
using test_support::TempDir;

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr const char* kWarningLine = "> **WARNING: the recording is INCOMPLETE";

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::size_t count_of(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) {
    ++n;
  }
  return n;
}

/// The report of one recording: both files written into a fresh directory and read back.
struct Written final {
  explicit Written(const ByHand& data) {
    ReportContext context;
    context.input = "rundir";
    context.scenario_source = "rundir/scenario.yaml";
    context.target_q_RN = physics::Quat(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
    context.plot_note = "plots left out: no python";
    const Figures figures = compute_figures(data.recording, data.series);
    write_report_json(dir.path(), data.recording, data.series, figures, context);
    write_summary_md(dir.path(), data.recording, data.series, figures, context);
    report = json::parse(slurp(dir / "report.json"));  // throws (and fails the test) if it does not parse
    summary = slurp(dir / "summary.md");
  }
  TempDir dir{"qvsim_report_summary"};
  json report;
  std::string summary;
};

TEST(ReportSummary, TheJsonCarriesTheFiguresOfTheSeries) {
  const ByHand data;
  const Written w(data);
  const json& j = w.report;
  EXPECT_EQ(j.at("input"), "rundir");
  EXPECT_EQ(j.at("file"), "by_hand.mcap");
  EXPECT_EQ(j.at("complete"), true);
  EXPECT_EQ(j.at("incomplete_warning"), "");
  EXPECT_EQ(j.at("file_bytes"), 4096);
  EXPECT_EQ(j.at("valid_bytes"), 4096);
  EXPECT_EQ(j.at("chunks"), 1);
  EXPECT_EQ(j.at("has_summary_section"), false);
  EXPECT_EQ(j.at("messages"), 3 + 2 + 2 + 7 + 9 + 2);
  EXPECT_EQ(j.at("rejected"), 1);
  EXPECT_EQ(j.at("ticks"), 3);
  EXPECT_EQ(j.at("first_tick"), 0);
  EXPECT_EQ(j.at("last_tick"), 2);
  EXPECT_NEAR(j.at("duration_sim_s").get<double>(), 0.2, 1e-15);
  // Receipts: the first (tick 0's truth) at 1 ms, the last (tick 2's estimate) at 203 ms.
  EXPECT_NEAR(j.at("duration_wall_s").get<double>(), 0.202, 1e-12);
  EXPECT_EQ(j.at("scenario_source"), "rundir/scenario.yaml");

  const json& state = j.at("topics").at("qvsim/state");
  EXPECT_EQ(state.at("messages"), 3);
  EXPECT_EQ(state.at("kept"), 3);
  EXPECT_EQ(state.at("latency_count"), 3);
  EXPECT_DOUBLE_EQ(state.at("latency_p50_ms").get<double>(), 1.0);
  EXPECT_NEAR(state.at("rate_sim_hz").get<double>(), 10.0, 1e-12);  // (3 − 1) / 0.2 s
  EXPECT_EQ(j.at("topics").at("qvsim/estimate").at("kept"), 2);
  EXPECT_EQ(j.at("topics").size(), 3u);

  // Attitude error rows |δθ| = 0.01 (tick 0) and 0.02 rad (tick 2); the second half is t ≥ 0.1 s.
  const json& a = j.at("attitude_error");
  EXPECT_EQ(a.at("matched"), 2);
  EXPECT_EQ(a.at("final_tick"), 2);
  EXPECT_NEAR(a.at("final_deg").get<double>(), 0.02 * kDeg, 1e-12);
  EXPECT_NEAR(a.at("max_deg").get<double>(), 0.02 * kDeg, 1e-12);
  EXPECT_NEAR(a.at("rms_deg").get<double>(), std::sqrt((0.01 * 0.01 + 0.02 * 0.02) / 2) * kDeg, 1e-12);
  EXPECT_NEAR(a.at("rms_second_half_deg").get<double>(), 0.02 * kDeg, 1e-12);
  const std::vector<double> rms_axis = a.at("rms_axis_deg").get<std::vector<double>>();
  ASSERT_EQ(rms_axis.size(), 3u);
  EXPECT_NEAR(rms_axis[0], 0.006 / std::sqrt(2.0) * kDeg, 1e-12);
  EXPECT_NEAR(rms_axis[1], 0.008 / std::sqrt(2.0) * kDeg, 1e-12);
  EXPECT_NEAR(rms_axis[2], 0.02 / std::sqrt(2.0) * kDeg, 1e-12);
  // y within 3σ on both ticks, z (0.02 > 0.01) only on tick 0.
  EXPECT_DOUBLE_EQ(a.at("within_3sigma").at(1).get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(a.at("within_3sigma").at(2).get<double>(), 0.5);
  EXPECT_EQ(j.at("estimates_without_truth"), 0);
  EXPECT_EQ(j.at("measurements_without_estimate"), 1);

  const json& p = j.at("pointing");
  EXPECT_NEAR(p.at("final_deg").get<double>(), 0.1 * kDeg, 1e-12);
  EXPECT_NEAR(p.at("target_q_RN").at(1).get<double>(), std::sin(0.25), 1e-15);  // y, scalar last
  EXPECT_NEAR(p.at("target_q_RN").at(3).get<double>(), std::cos(0.25), 1e-15);

  const json& e = j.at("energy_momentum");
  EXPECT_NEAR(e.at("final_energy_drift").get<double>(), 0.2 / 1.5, 1e-15);
  EXPECT_NEAR(e.at("max_abs_energy_drift").get<double>(), 0.2 / 1.5, 1e-15);
  EXPECT_NEAR(e.at("max_momentum_drift").get<double>(), 0.002 / 3.0, 1e-15);

  const json& r = j.at("residuals");
  EXPECT_EQ(r.at("1").at("count"), 1);
  EXPECT_NEAR(r.at("1").at("rms_norm").get<double>(), 1e-3, 1e-15);
  EXPECT_EQ(r.at("2").at("count"), 2);
  EXPECT_NEAR(r.at("2").at("rms_norm").get<double>(), 5e-3, 1e-15);  // |r| = 5e-3 both times
  EXPECT_NEAR(r.at("2").at("mean_sigma").get<double>(), 0.01, 1e-15);

  EXPECT_EQ(j.at("events"), 7);
  EXPECT_EQ(j.at("faults"), 9);
  ASSERT_EQ(j.at("fault_recovery").size(), 2u);
  EXPECT_EQ(j.at("fault_recovery").at(0).at("name"), "crash");
  EXPECT_NEAR(j.at("fault_recovery").at(0).at("back_after_s").get<double>(), 0.020, 1e-9);
  EXPECT_EQ(j.at("fault_recovery").at(0).at("streams").at("qvsim/estimate").at("first_tick"), 2);
  EXPECT_EQ(j.at("fault_recovery").at(1).at("skipped"), "not running");
  EXPECT_TRUE(j.at("fault_recovery").at(1).at("back_after_s").is_null());  // NaN is written as null
}

TEST(ReportSummary, ACompleteRecordingHasNoWarning) {
  const ByHand data;
  const Written w(data);
  EXPECT_EQ(incomplete_warning(data.recording), "");
  EXPECT_EQ(count_of(w.summary, "WARNING"), 0u);
  EXPECT_EQ(w.summary.rfind("# qvsim report: rundir\n", 0), 0u);
  EXPECT_NE(w.summary.find("(ticks 0..2, 3 truth ticks)"), std::string::npos);
  EXPECT_NE(w.summary.find("## Events (7)"), std::string::npos);
  EXPECT_NE(w.summary.find("starting → running: running"), std::string::npos);
  EXPECT_NE(w.summary.find("## Fault commands (9)"), std::string::npos);
  EXPECT_NE(w.summary.find("| drop | p = 0.25 |"), std::string::npos);
  EXPECT_NE(w.summary.find("| kill | restart after 3 s |"), std::string::npos);
  EXPECT_NE(w.summary.find("## Fault recovery (2, from the recording)"), std::string::npos);
  EXPECT_NE(w.summary.find("plots left out: no python"), std::string::npos);
}

TEST(ReportSummary, ARunStoppedEarlyIsAShorterCompleteRecordingWithoutAWarning) {
  const ByHand data(1);
  const Written w(data);
  EXPECT_EQ(w.report.at("complete"), true);
  EXPECT_EQ(w.report.at("incomplete_warning"), "");
  EXPECT_EQ(w.report.at("ticks"), 2);
  EXPECT_EQ(w.report.at("last_tick"), 1);
  EXPECT_NEAR(w.report.at("duration_sim_s").get<double>(), 0.1, 1e-15);
  EXPECT_NEAR(w.report.at("energy_momentum").at("final_energy_drift").get<double>(), 0.1 / 1.5, 1e-15);
  EXPECT_EQ(w.report.at("attitude_error").at("matched"), 1);
  EXPECT_EQ(w.report.at("fault_recovery").size(), 1u);  // the skipped kill came at tick 2
  EXPECT_EQ(count_of(w.summary, "WARNING"), 0u);
  EXPECT_NE(w.summary.find("(ticks 0..1, 2 truth ticks)"), std::string::npos);
}

TEST(ReportSummary, AnIncompleteRecordingSaysSoInBothFiles) {
  ByHand data;
  mcap::ScanStatus& status = data.recording.status;
  status.complete = false;
  status.valid_bytes = 3000;
  status.stop = mcap::McapError(3000, "file ends inside a Chunk record");
  const std::string warning = incomplete_warning(data.recording);
  EXPECT_EQ(warning,
            "the recording is INCOMPLETE: read in tolerant mode, this report covers only the valid prefix, bytes "
            "0..3000 of 4096 (1096 unreadable bytes after it); the scan stopped at byte 3000: file ends inside a "
            "Chunk record");
  const Written w(data);
  EXPECT_EQ(w.report.at("complete"), false);
  EXPECT_EQ(w.report.at("incomplete_warning"), warning);
  EXPECT_EQ(w.report.at("valid_bytes"), 3000);
  EXPECT_EQ(count_of(w.summary, "WARNING"), 1u);
  EXPECT_NE(w.summary.find(std::string(kWarningLine) + warning.substr(std::string("the recording is INCOMPLETE").size()) +
                           ".** Run `qvsim mcap recover` on it for a complete file."),
            std::string::npos)
      << w.summary;
  // The warning comes before the figures.
  EXPECT_LT(w.summary.find(kWarningLine), w.summary.find("## Recording"));
}

TEST(ReportSummary, TheWarningOfARealCutFileReadTolerantly) {
  const TempDir dir("qvsim_report_summary_cut");
  report_test::Synthetic spec;
  spec.last_tick = 300;
  report_test::write_synthetic(dir / "run.mcap", spec);
  EXPECT_EQ(incomplete_warning(load_recording(dir / "run.mcap", mcap::ReadMode::strict)), "");

  const std::uintmax_t size = std::filesystem::file_size(dir / "run.mcap");
  report_test::copy_prefix(dir / "run.mcap", dir / "cut.mcap", size - 100);
  const Recording cut = load_recording(dir / "cut.mcap", mcap::ReadMode::tolerant);
  ASSERT_FALSE(cut.status.complete);
  ASSERT_TRUE(cut.status.stop.has_value());
  const std::string warning = incomplete_warning(cut);
  EXPECT_EQ(warning.rfind("the recording is INCOMPLETE: ", 0), 0u) << warning;
  EXPECT_NE(warning.find(" of " + std::to_string(size - 100) + " ("), std::string::npos) << warning;
  EXPECT_NE(warning.find(std::to_string(cut.status.unreadable_bytes()) + " unreadable bytes"), std::string::npos);
  EXPECT_GT(cut.status.unreadable_bytes(), 0u);
}

}  // namespace
}  // namespace qvsim::report
