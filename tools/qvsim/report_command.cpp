#include "report_command.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "cli/cli_args.hpp"
#include "plot_script.hpp"
#include "core/json_file.hpp"
#include "core/sim_scenario.hpp"
#include "mcap/split_parts.hpp"
#include "report/data.hpp"
#include "report/fault_rows.hpp"
#include "report/figures.hpp"
#include "report/summary.hpp"
#include "report/tables.hpp"

namespace qvsim::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace report;

constexpr const char* kFooter =
    "Reads a qvsim recording (RUNDIR: its run.mcap), with its split parts (run_001.mcap, ...) if any,\n"
    "and writes into DIR: PNG plots and index.html\n"
    "(attitude error with 3-sigma bounds, body rates, wheels and torques, energy and momentum,\n"
    "measurement residuals, latency histograms, event timeline), summary.md with the key figures,\n"
    "report.json and the CSVs behind the plots. A bad or truncated file is an error (exit 2)\n"
    "unless --tolerant is given.\n"
    "Exit codes: 0 ok (also when the plots were skipped), 1 an output or the plot script failed,\n"
    "2 bad flags or an unreadable recording.";

// What report_plots.py and this command write; removed before a new report is written.
constexpr std::array kOutputs = {
    "index.html",         "summary.md",          "report.json",        "plots.log",          "truth.csv",
    "estimate.csv",       "attitude_error.csv",  "commands.csv",       "residuals.csv",      "latency.csv",
    "events.csv",         "faults.csv",          "fault_recovery.csv", "attitude_error.png", "pointing.png",
    "body_rates.png",     "wheels_torques.png",  "energy_momentum.png", "residuals.png",     "latency.png",
    "timeline.png",
};

fs::path default_plot_script() { return fs::path(__FILE__).parent_path().parent_path() / "plots" / "report_plots.py"; }

struct Settings final {
  fs::path input;
  fs::path out_dir;
  bool tolerant = false;
  bool plots = true;
  std::string python = "/usr/bin/python3";
  std::string plot_script = default_plot_script().string();
};

struct Flags final {
  std::optional<std::string> input;
  std::optional<std::string> out;
  bool tolerant = false;
  bool no_plots = false;
  std::optional<std::string> python;
  std::optional<std::string> plot_script;
};

Settings settings_of(const Flags& flags) {
  if (flags.out->empty()) {
    throw UsageError("--out", "required (the output directory)");
  }
  Settings s;
  s.input = *flags.input;
  s.out_dir = *flags.out;
  s.tolerant = flags.tolerant;
  s.plots = !flags.no_plots;
  s.python = flags.python.value_or(s.python);
  s.plot_script = flags.plot_script.value_or(s.plot_script);
  return s;
}

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The recording's scenario (its metadata, else the RUNDIR's scenario.yaml) and its pointing target.
void find_scenario(const Recording& r, const fs::path& run_dir, ReportContext& context) {
  std::optional<std::string> text = r.scenario_yaml();
  if (text) {
    context.scenario_source = "qvsim.scenario metadata";
  } else if (!run_dir.empty() && fs::is_regular_file(run_dir / "scenario.yaml")) {
    text = slurp(run_dir / "scenario.yaml");
    context.scenario_source = (run_dir / "scenario.yaml").string();
  }
  if (!text) {
    context.scenario_note = "the recording has no qvsim.scenario metadata";
    return;
  }
  try {
    context.target_q_RN = core::parse_sim_scenario(*text, context.scenario_source).controller.target_q_RN;
  } catch (const std::exception& e) {
    context.scenario_note = std::string("not a loadable simulation scenario, so no pointing target: ") + e.what();
  }
}

struct PlotResult final {
  bool failed = false;  // the script ran and failed; a skip is not a failure
  std::string note;
};

PlotResult make_plots(const Settings& s) {
  if (!s.plots) {
    return {false, "Plots skipped: --no-plots was given."};
  }
  const PlotScriptResult r = run_plot_script(s.python, s.plot_script, s.out_dir);
  switch (r.outcome) {
    case PlotScriptResult::Outcome::written:
      return {false, "Plots and index.html by " + s.plot_script + " (log: plots.log)."};
    case PlotScriptResult::Outcome::skipped:
      return {false, "Plots skipped: " + r.reason};
    case PlotScriptResult::Outcome::failed:
      break;
  }
  return {true, "The plot script failed with " + r.reason};
}

// Prints the scan's progress at every tenth of the file.
class ScanPrinter final {
 public:
  explicit ScanPrinter(const fs::path& file) : file_(file.string()) {}
  void operator()(std::uint64_t done, std::uint64_t total) {
    const int tenth = total == 0 ? 10 : static_cast<int>(10 * done / total);
    if (tenth > last_tenth_) {
      last_tenth_ = tenth;
      std::fprintf(stderr, "qvsim report: read %d %% of %s (%.1f of %.1f MB)\n", 10 * tenth, file_.c_str(),
                   static_cast<double>(done) * 1e-6, static_cast<double>(total) * 1e-6);
    }
  }

 private:
  std::string file_;
  int last_tenth_ = 0;
};

/// The rows of RUNDIR/summary.json "faults"; none without a summary (an interrupted run: the
/// recording's events still tell).
std::vector<FaultRow> fault_rows_of(const fs::path& run_dir) {
  try {
    if (const std::optional<core::Json> summary = core::read_json_file_if_present(run_dir / "summary.json")) {
      return report::fault_rows(*summary);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim report: %s; the fault table comes from the recording's events only\n", e.what());
  }
  return {};
}

int make_report(const Settings& s) {
  const Clock::time_point start = Clock::now();
  fs::path file = s.input;
  fs::path run_dir;
  ReportContext context;
  context.input = s.input;
  context.tolerant = s.tolerant;
  if (fs::is_directory(s.input)) {
    run_dir = s.input;
    file = run_dir / "run.mcap";
    if (!fs::is_regular_file(file)) {
      std::fprintf(stderr, "qvsim report: %s is a directory without a run.mcap (not a qvsim run directory)\n",
                   s.input.c_str());
      return kExitBadInput;
    }
    for (const fs::directory_entry& e : fs::directory_iterator(run_dir)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && name != "run.mcap") {
        context.run_files.push_back(name);
      }
    }
    std::sort(context.run_files.begin(), context.run_files.end());
    context.faults = fault_rows_of(run_dir);
  }

  // A split recording (the recorder's --split-size-mb / --split-duration-s) is read as one.
  const std::vector<fs::path> parts = mcap::recording_parts(file);
  std::string part_names;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    part_names += (i == 1 ? " and its split parts " : ", ") + parts[i].filename().string();
  }
  std::fprintf(stderr, "qvsim report: reading %s%s (%s mode)\n", file.c_str(), part_names.c_str(),
               s.tolerant ? "tolerant" : "strict");
  Recording recording;
  try {
    recording = load_recording(parts, s.tolerant ? mcap::ReadMode::tolerant : mcap::ReadMode::strict, ScanPrinter(file));
  } catch (const mcap::McapError& e) {
    std::fprintf(stderr,
                 "qvsim report: %s: not a readable MCAP recording: at byte %llu: %s\n"
                 "qvsim report: no report written. A file cut short (e.g. a killed recorder) can be repaired with "
                 "`qvsim mcap recover %s`, or reported up to the damage with --tolerant.\n",
                 file.c_str(), static_cast<unsigned long long>(e.offset()), e.reason().c_str(), file.c_str());
    return kExitBadInput;
  } catch (const std::system_error& e) {
    std::fprintf(stderr, "qvsim report: cannot read %s: %s\n", file.c_str(), e.what());
    return kExitBadInput;
  }
  const std::string warning = incomplete_warning(recording);
  if (!warning.empty()) {
    std::fprintf(stderr, "qvsim report: WARNING: %s\n", warning.c_str());
  }
  std::fprintf(stderr, "qvsim report: %llu messages on %zu channels, %llu left out (decode failures or invalid)\n",
               static_cast<unsigned long long>(recording.messages), recording.channels.size(),
               static_cast<unsigned long long>(recording.rejected_count));

  find_scenario(recording, run_dir, context);
  std::fprintf(stderr, "qvsim report: computing the figures\n");
  const Series series = build_series(recording, context.target_q_RN);
  const Figures figures = compute_figures(recording, series);

  std::error_code ec;
  fs::create_directories(s.out_dir, ec);
  if (ec || !fs::is_directory(s.out_dir)) {
    std::fprintf(stderr, "qvsim report: cannot create %s: %s\n", s.out_dir.c_str(), ec.message().c_str());
    return kExitFailed;
  }
  try {
    for (const char* name : kOutputs) {
      fs::remove(s.out_dir / name);
    }
    std::fprintf(stderr, "qvsim report: writing the CSVs and report.json to %s\n", s.out_dir.c_str());
    write_tables(s.out_dir, recording, series);
    write_report_json(s.out_dir, recording, series, figures, context);
    std::fprintf(stderr, "qvsim report: plotting\n");
    const PlotResult plots = make_plots(s);
    context.plot_note = plots.note;
    std::fprintf(stderr, "qvsim report: %s\n", plots.note.c_str());
    write_summary_md(s.out_dir, recording, series, figures, context);

    const std::size_t pngs = static_cast<std::size_t>(std::count_if(kOutputs.begin(), kOutputs.end(), [&](const char* n) {
      return fs::path(n).extension() == ".png" && fs::exists(s.out_dir / n);
    }));
    std::string attitude = "no attitude error (no estimate matched a truth tick)";
    if (figures.attitude) {
      constexpr double kDeg = 180.0 / std::numbers::pi;
      char buf[128];
      std::snprintf(buf, sizeof buf, "attitude error final %.3g deg, RMS %.3g deg", figures.attitude->final_rad * kDeg,
                    figures.attitude->rms_rad * kDeg);
      attitude = buf;
    }
    std::fprintf(stderr,
                 "qvsim report: %s%s: %zu plots%s, summary.md | %.6g s simulated, %zu truth ticks, %llu messages, %s, "
                 "%zu events, %llu left out | %.2f s\n",
                 warning.empty() ? "" : "INCOMPLETE RECORDING, ", s.out_dir.c_str(), pngs,
                 fs::exists(s.out_dir / "index.html") ? ", index.html" : "", figures.duration_sim_s, figures.ticks,
                 static_cast<unsigned long long>(recording.messages), attitude.c_str(), recording.events.size(),
                 static_cast<unsigned long long>(recording.rejected_count), seconds_since(start));
    return plots.failed ? kExitFailed : kExitOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim report: %s\n", e.what());
    return kExitFailed;
  }
}

}  // namespace

Verb add_report_command(Command qvsim) {
  Command app =
      add_command(qvsim, "report", "plots, index.html and summary.md of a recording (FILE.mcap or a run directory)");
  app.footer(kFooter);
  const auto flags = std::make_shared<Flags>();
  add_text(app, "FILE.mcap|RUNDIR", flags->input, "", "the recording, or a qvsim run directory (its run.mcap)")
      .required();
  add_text(app, "--out", flags->out, "DIR", "output directory, created if missing").required();
  add_switch(app, "--tolerant", flags->tolerant, "report the valid prefix of a truncated or damaged file instead of failing");
  add_switch(app, "--no-plots", flags->no_plots, "write the CSVs, report.json and summary.md only");
  add_text(app, "--python", flags->python, "PATH", "Python with matplotlib for the plots (default /usr/bin/python3)");
  add_text(app, "--plot-script", flags->plot_script, "PATH",
           "plotting script (default: tools/plots/report_plots.py of the source tree)");
  return {app, [flags] { return make_report(settings_of(*flags)); }};
}

}  // namespace qvsim::cli
