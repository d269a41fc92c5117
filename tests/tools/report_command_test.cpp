// `qvsim report`, run as the real binary on the synthetic recording of report_test_support.hpp:
// the outputs exist and summary.md carries the analytic figures (attitude error 0.01 rad, pointing
// error 0.05 rad from a target written into the recorded scenario, state latency percentiles of
// 1..1001 µs); a RUNDIR is read through its run.mcap and scenario.yaml; a cut file is exit 2 with
// the file, offset and reason and no report, or, with --tolerant, a report that says it is
// incomplete.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "../support/report_recordings.hpp"
#include "core/json_file.hpp"

namespace {

namespace fs = std::filesystem;
using qvsim::report_test::Synthetic;
using qvsim::report_test::TempDir;

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

::testing::AssertionResult has_substr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "the text does not contain '" << part << "':\n" << text;
}

// The number after `label` in `text`, e.g. number_after(md, "final |δθ| (tick 1000): ").
double number_after(const std::string& text, const std::string& label) {
  const std::size_t at = text.find(label);
  if (at == std::string::npos) {
    ADD_FAILURE() << "no '" << label << "' in\n" << text;
    return std::nan("");
  }
  return std::stod(text.substr(at + label.size()));
}

// The cells of the markdown table row that starts with "| first |".
std::vector<std::string> row(const std::string& md, const std::string& first) {
  std::stringstream in(md);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| " + first + " |", 0) == 0) {
      std::vector<std::string> cells;
      std::stringstream ss(line.substr(1));
      std::string cell;
      while (std::getline(ss, cell, '|')) {
        cells.push_back(cell.substr(1, cell.size() - 2));
      }
      return cells;
    }
  }
  ADD_FAILURE() << "no row " << first;
  return {};
}

// The demo scenario with the target replaced by `q` (x, y, z, w).
std::string scenario_with_target(const Eigen::Quaterniond& q) {
  const std::string demo = slurp(fs::path(QVSIM_SOURCE_DIR) / "scenarios" / "demo.yaml");
  std::ostringstream target;
  target.precision(17);
  target << "target_q_RN: [" << q.x() << ", " << q.y() << ", " << q.z() << ", " << q.w() << "]";
  return std::regex_replace(demo, std::regex("target_q_RN: \\[[^\\]]*\\]"), target.str());
}

bool plots_possible() {
  return std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") == 0;
}

class QvsimReport : public ::testing::Test {
 protected:
  int qvsim(const std::string& args) {
    const std::string cmd = std::string("'") + QVSIM_BINARY + "' " + args + " >'" + (dir_ / "stdout").string() +
                            "' 2>'" + (dir_ / "stderr").string() + "'";
    const int status = std::system(cmd.c_str());
    stderr_ = slurp(dir_ / "stderr");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  fs::path write(Synthetic spec, const std::string& name) {
    const fs::path file = dir_ / name;
    qvsim::report_test::write_synthetic(file, spec);
    return file;
  }
  static Eigen::Quaterniond target(const Synthetic& s) {
    return s.truth_q(s.last_tick) * Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  }

  TempDir dir_;
  std::string stderr_;
};

TEST_F(QvsimReport, WritesThePlotsAndTheFigures) {
  Synthetic spec;
  spec.scenario_yaml = scenario_with_target(target(spec));
  const fs::path file = write(spec, "run.mcap");
  const fs::path out = dir_ / "report";
  ASSERT_EQ(qvsim("report '" + file.string() + "' --out '" + out.string() + "'"), 0) << stderr_;

  for (const char* name : {"summary.md", "report.json", "truth.csv", "estimate.csv", "attitude_error.csv",
                           "commands.csv", "residuals.csv", "latency.csv", "events.csv", "faults.csv",
                           "fault_recovery.csv"}) {
    EXPECT_TRUE(fs::exists(out / name)) << name;
  }
  if (plots_possible()) {
    for (const char* name : {"index.html", "attitude_error.png", "pointing.png", "body_rates.png",
                             "wheels_torques.png", "energy_momentum.png", "residuals.png", "latency.png",
                             "timeline.png"}) {
      EXPECT_TRUE(fs::exists(out / name)) << name << "\n" << slurp(out / "plots.log");
    }
    const std::string html = slurp(out / "index.html");
    EXPECT_TRUE(has_substr(html, "<img src=\"attitude_error.png\""));
    EXPECT_TRUE(has_substr(html, "qvsim/state"));
  } else {
    GTEST_LOG_(INFO) << "no /usr/bin/python3 with matplotlib: plots not checked";
  }

  const std::string md = slurp(out / "summary.md");
  constexpr double kDeg = 180.0 / std::numbers::pi;
  EXPECT_NEAR(number_after(md, "final |δθ| (tick 1000): "), 0.01 * kDeg, 1e-3);
  EXPECT_NEAR(number_after(md, "- RMS |δθ|: "), 0.01 * kDeg, 1e-3);
  EXPECT_NEAR(number_after(md, "final pointing error (truth) "), 0.05 * kDeg, 1e-3);
  EXPECT_NEAR(number_after(md, "- duration: "), 10.0, 1e-9);
  const std::vector<std::string> state = row(md, "qvsim/state");
  ASSERT_EQ(state.size(), 12u);
  EXPECT_EQ(state[1], "qvsim::TruthState");
  EXPECT_EQ(state[2], "1001");               // messages
  EXPECT_EQ(std::stod(state[6]), 100.0);     // sim rate, Hz
  EXPECT_EQ(std::stod(state[9]), 0.501);     // p50: rank 501 of 1..1001 µs
  EXPECT_EQ(std::stod(state[10]), 0.991);    // p99: rank ⌈990.99⌉
  EXPECT_EQ(row(md, "qvsim/measurement/gyro")[4], "1");  // decode failures
  EXPECT_EQ(row(md, "qvsim/event")[5], "1");             // invalid
  EXPECT_EQ(row(md, "qvsim/command")[8], "1");           // sequence gaps
  EXPECT_TRUE(has_substr(md, "## Events (3)"));
  EXPECT_TRUE(has_substr(md, "starting → running"));
  EXPECT_TRUE(has_substr(md, "## Fault commands (1)"));
  EXPECT_TRUE(has_substr(md, "## Messages left out (2)"));
  EXPECT_TRUE(has_substr(md, "qvsim.scenario metadata"));
  EXPECT_TRUE(has_substr(stderr_, "qvsim report: read 100 %"));
  EXPECT_TRUE(has_substr(stderr_, "1001 truth ticks"));

  // Event texts with quotes and commas survive the CSV.
  EXPECT_TRUE(has_substr(slurp(out / "events.csv"), "\"run complete, \"\"quoted\"\", with commas\""));
}

// A missing Python is a skip, not a failure: the figures are written and the reason is given
// (run_plot_script is the same for paper, fig9 and report; report is the quick one to run).
TEST_F(QvsimReport, MissingPythonSkipsPlotsButStillSucceeds) {
  const fs::path file = write(Synthetic{}, "run.mcap");
  const fs::path out = dir_ / "report";
  ASSERT_EQ(qvsim("report '" + file.string() + "' --out '" + out.string() + "' --python /nonexistent/python3"), 0)
      << stderr_;
  const std::string skipped = "Plots skipped: /nonexistent/python3 is not an executable";
  EXPECT_TRUE(has_substr(slurp(out / "summary.md"), skipped));
  EXPECT_TRUE(has_substr(stderr_, skipped));
  EXPECT_TRUE(fs::exists(out / "truth.csv"));
  EXPECT_FALSE(fs::exists(out / "index.html"));
  EXPECT_FALSE(fs::exists(out / "attitude_error.png"));
}

TEST_F(QvsimReport, ReadsARunDirectory) {
  Synthetic spec;  // no scenario metadata: the directory's scenario.yaml stands in
  const fs::path run = dir_ / "run";
  fs::create_directories(run);
  write(spec, "run/run.mcap");
  {
    std::ofstream(run / "scenario.yaml") << scenario_with_target(target(spec));
    std::ofstream(run / "summary.json") << "{}\n";
  }
  const fs::path out = dir_ / "report";
  ASSERT_EQ(qvsim("report '" + run.string() + "' --out '" + out.string() + "' --no-plots"), 0) << stderr_;
  const std::string md = slurp(out / "summary.md");
  EXPECT_TRUE(has_substr(md, (run / "scenario.yaml").string()));
  EXPECT_TRUE(has_substr(md, "`summary.json`"));
  EXPECT_NEAR(number_after(md, "final pointing error (truth) "), 0.05 * 180.0 / std::numbers::pi, 1e-3);
  EXPECT_TRUE(has_substr(md, "Plots skipped: --no-plots was given."));
  EXPECT_FALSE(fs::exists(out / "index.html"));

  EXPECT_EQ(qvsim("report '" + (dir_ / "report").string() + "' --out '" + out.string() + "'"), 2);
  EXPECT_TRUE(has_substr(stderr_, "without a run.mcap"));
}

TEST_F(QvsimReport, ACutFileIsAnErrorWithoutAReport) {
  const fs::path file = write(Synthetic{}, "run.mcap");
  const fs::path cut = dir_ / "cut.mcap";
  qvsim::report_test::copy_prefix(file, cut, fs::file_size(file) / 2);
  const fs::path out = dir_ / "report";
  EXPECT_EQ(qvsim("report '" + cut.string() + "' --out '" + out.string() + "'"), 2);
  EXPECT_TRUE(has_substr(stderr_, cut.string() + ": not a readable MCAP recording: at byte "));
  EXPECT_TRUE(has_substr(stderr_, "no report written"));
  EXPECT_FALSE(fs::exists(out / "index.html"));
  EXPECT_FALSE(fs::exists(out / "summary.md"));

  EXPECT_EQ(qvsim("report '" + cut.string() + "' --out '" + out.string() + "' --tolerant --no-plots"), 0) << stderr_;
  EXPECT_TRUE(has_substr(stderr_, "WARNING: the recording is INCOMPLETE"));
  EXPECT_TRUE(has_substr(slurp(out / "summary.md"), "> **WARNING: the recording is INCOMPLETE"));
}

TEST_F(QvsimReport, ARecordingWithoutMessagesStillGivesAReport) {
  const fs::path file = dir_ / "empty.mcap";
  {
    qvsim::mcap::WriterOptions options;
    options.fsync = false;
    qvsim::mcap::McapWriter writer(file, options);
    for (const qvsim::bus::TopicId id : qvsim::bus::kAllTopics) {
      writer.add_channel(std::string(qvsim::bus::topic_name(id)),
                         writer.add_omgidl_schema(std::string(qvsim::bus::type_name(id)), "// unused\n"));
    }
    writer.close();
  }
  const fs::path out = dir_ / "report";
  ASSERT_EQ(qvsim("report '" + file.string() + "' --out '" + out.string() + "'"), 0) << stderr_;
  const std::string md = slurp(out / "summary.md");
  EXPECT_TRUE(has_substr(md, "No estimate has a truth sample of its tick (0 estimates, 0 truth samples)."));
  EXPECT_TRUE(has_substr(md, "No target: the recording has no qvsim.scenario metadata."));
  if (plots_possible()) {
    const std::string html = slurp(out / "index.html");
    EXPECT_TRUE(has_substr(html, "<h2>Not drawn</h2>"));
    EXPECT_TRUE(has_substr(html, "Recording latency: the recording has no messages"));
    EXPECT_FALSE(fs::exists(out / "attitude_error.png"));
  }
}

TEST_F(QvsimReport, BadFlagsAreExitTwo) {
  EXPECT_EQ(qvsim("report --out x"), 2);
  EXPECT_TRUE(has_substr(stderr_, "FILE.mcap|RUNDIR: required"));
  EXPECT_EQ(qvsim("report file.mcap"), 2);
  EXPECT_TRUE(has_substr(stderr_, "--out: required"));
  EXPECT_EQ(qvsim("report '" + (dir_ / "none.mcap").string() + "' --out '" + (dir_ / "o").string() + "'"), 2);
  EXPECT_TRUE(has_substr(stderr_, "cannot read"));
}

// report.json without what names or measures the files themselves.
qvsim::core::Json figures_of(const fs::path& report_dir) {
  qvsim::core::Json j = qvsim::core::Json::parse(slurp(report_dir / "report.json"));
  for (const char* key : {"input", "file", "file_bytes", "valid_bytes"}) {
    EXPECT_TRUE(j.contains(key)) << key;
    j.erase(key);
  }
  return j;
}

// The recorder's split recording (run.mcap, run_001.mcap, ...) is one run: the report of its
// RUNDIR has every figure and CSV of the same run recorded unsplit.
TEST_F(QvsimReport, ASplitRecordingGivesTheFiguresOfTheUnsplitOne) {
  Synthetic spec;
  spec.scenario_yaml = scenario_with_target(target(spec));
  fs::create_directories(dir_ / "whole");
  fs::create_directories(dir_ / "split");
  write(spec, "whole/run.mcap");
  spec.split_size_bytes = 80'000;
  write(spec, "split/run.mcap");
  ASSERT_TRUE(fs::exists(dir_ / "split" / "run_002.mcap"));  // at least three parts
  ASSERT_EQ(qvsim("report '" + (dir_ / "whole").string() + "' --out '" + (dir_ / "whole_report").string() +
                  "' --no-plots"),
            0)
      << stderr_;
  ASSERT_EQ(qvsim("report '" + (dir_ / "split").string() + "' --out '" + (dir_ / "split_report").string() +
                  "' --no-plots"),
            0)
      << stderr_;
  EXPECT_TRUE(has_substr(stderr_, "and its split parts run_001.mcap, run_002.mcap"));
  const qvsim::core::Json whole = figures_of(dir_ / "whole_report");
  const qvsim::core::Json split = figures_of(dir_ / "split_report");
  EXPECT_EQ(split, whole) << "split:\n" << split.dump(1) << "\nwhole:\n" << whole.dump(1);
  EXPECT_EQ(split.at("messages"), whole.at("messages"));
  EXPECT_GT(whole.at("messages").get<std::uint64_t>(), 1000u);
  for (const char* csv : {"truth.csv", "estimate.csv", "attitude_error.csv", "commands.csv", "residuals.csv",
                          "latency.csv", "events.csv", "faults.csv"}) {
    EXPECT_EQ(slurp(dir_ / "split_report" / csv), slurp(dir_ / "whole_report" / csv)) << csv;
  }
  EXPECT_TRUE(has_substr(slurp(dir_ / "split_report" / "summary.md"), "and its split parts `run_001.mcap`"));

  // A damaged part is an error naming it; --tolerant reports up to it.
  qvsim::report_test::copy_prefix(dir_ / "split" / "run_001.mcap", dir_ / "cut.mcap",
                                  fs::file_size(dir_ / "split" / "run_001.mcap") / 2);
  fs::rename(dir_ / "cut.mcap", dir_ / "split" / "run_001.mcap");
  EXPECT_EQ(qvsim("report '" + (dir_ / "split").string() + "' --out '" + (dir_ / "cut_report").string() + "'"), 2);
  EXPECT_TRUE(has_substr(stderr_, "(run_001.mcap): "));
  EXPECT_TRUE(has_substr(stderr_, "no report written"));
  EXPECT_EQ(qvsim("report '" + (dir_ / "split").string() + "' --out '" + (dir_ / "cut_report").string() +
                  "' --tolerant --no-plots"),
            0)
      << stderr_;
  EXPECT_TRUE(has_substr(stderr_, "WARNING: the recording is INCOMPLETE"));
}

}  // namespace
