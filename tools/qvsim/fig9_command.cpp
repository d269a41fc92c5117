#include "fig9_command.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/cli_args.hpp"
#include "plot_script.hpp"
#include "estimation/filter_registry.hpp"
#include "experiments/fig9_experiment.hpp"
#include "experiments/fig9_summary.hpp"

namespace qvsim::cli {
namespace {

namespace fs = std::filesystem;
using experiments::Fig9Cell;
using experiments::Fig9Config;

constexpr const char* kFooter =
    "Reproduces Fig. 9 of Manchester & Peck (2016) as specified in mekf_spec.md §2/§9: the MEKF\n"
    "variants at each sample period over N seeds (400 s runs, metrics over t >= 200 s). Writes\n"
    "DIR/fig9.csv, DIR/fig9.png and DIR/summary.md.\n"
    "Exit codes: 0 ok (also when the plot was skipped), 1 an output or the plot script failed, 2 bad flags.";

// The source tree's script, found from this file's own path (CMake compiles it by absolute path).
fs::path default_plot_script() { return fs::path(__FILE__).parent_path().parent_path() / "plots" / "fig9_plots.py"; }

struct Flags final {
  std::optional<std::string> out;
  std::optional<long> seeds;
  std::optional<std::string> periods;
  std::optional<std::string> filters;
  std::optional<long> threads;
  bool no_plots = false;
  std::optional<std::string> python;
  std::optional<std::string> plot_script;
};

struct Settings final {
  fs::path out_dir;
  Fig9Config config;
  bool plots = true;
  std::string python = "/usr/bin/python3";
  std::string plot_script = default_plot_script().string();
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string field;
  while (std::getline(in, field, ',')) {
    out.push_back(field);
  }
  if (text.empty() || text.back() == ',') {
    out.push_back("");
  }
  return out;
}

Settings settings_of(const Flags& flags) {
  if (flags.out->empty()) {
    throw UsageError("--out", "required");
  }
  Settings s;
  s.out_dir = *flags.out;
  s.config.seeds = static_cast<int>(flags.seeds.value_or(s.config.seeds));
  s.config.threads = static_cast<int>(flags.threads.value_or(s.config.threads));
  if (flags.periods) {
    s.config.periods_s.clear();
    for (const std::string& field : split(*flags.periods)) {
      const double p = parse_number("--periods", field, core::Bound::positive);
      if (p > s.config.scenario.duration_s) {
        throw UsageError("--periods", field + " s is longer than the 400 s run");
      }
      s.config.periods_s.push_back(p);
    }
  }
  if (flags.filters) {
    s.config.filters.clear();
    for (const std::string& field : split(*flags.filters)) {
      try {
        s.config.filters.push_back(estimation::parse_filter(field));
      } catch (const std::invalid_argument& e) {
        throw UsageError("--filters", e.what());
      }
    }
  }
  s.plots = !flags.no_plots;
  s.python = flags.python.value_or(s.python);
  s.plot_script = flags.plot_script.value_or(s.plot_script);
  return s;
}

struct PlotResult final {
  bool failed = false;  // the script ran and failed (exit 1); a skip is not a failure
  std::string note;
};

PlotResult make_plot(const Settings& s) {
  fs::remove(s.out_dir / "fig9.png");  // an earlier run's plot would pass for this one's
  if (!s.plots) {
    return {false, "Plot skipped: --no-plots was given."};
  }
  const PlotScriptResult r = run_plot_script(s.python, s.plot_script, s.out_dir);
  switch (r.outcome) {
    case PlotScriptResult::Outcome::written:
      return {false, "Plot: fig9.png."};
    case PlotScriptResult::Outcome::skipped:
      return {false, "Plot skipped: " + r.reason};
    case PlotScriptResult::Outcome::failed:
      break;
  }
  return {true, "The plot script failed with " + r.reason};
}

int run(const Flags& flags) {
  const Settings s = settings_of(flags);
  std::error_code ec;
  fs::create_directories(s.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "qvsim fig9: cannot create %s: %s\n", s.out_dir.c_str(), ec.message().c_str());
    return kExitFailed;
  }
  std::fprintf(stderr, "qvsim fig9: %zu filters x %zu periods x %d seeds on %d thread(s)\n", s.config.filters.size(),
               s.config.periods_s.size(), s.config.seeds, s.config.threads);
  const auto start = std::chrono::steady_clock::now();
  int last_percent = -1;
  const std::vector<Fig9Cell> cells = experiments::run_fig9(s.config, [&](int done, int total) {
    const int percent = 100 * done / total;
    if (percent / 10 != last_percent / 10 || done == total) {
      std::fprintf(stderr, "qvsim fig9: %d/%d (seed, period) jobs done\n", done, total);
      last_percent = percent;
    }
  });
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!experiments::write_fig9_csv(s.out_dir / "fig9.csv", cells)) {
    std::fprintf(stderr, "qvsim fig9: cannot write %s\n", (s.out_dir / "fig9.csv").c_str());
    return kExitFailed;
  }
  const PlotResult plot = make_plot(s);
  std::fprintf(stderr, "qvsim fig9: %s\n", plot.note.c_str());
  if (!experiments::write_fig9_summary(s.out_dir, s.config, cells, wall_s, plot.note)) {
    std::fprintf(stderr, "qvsim fig9: cannot write %s\n", (s.out_dir / "summary.md").c_str());
    return kExitFailed;
  }
  std::fprintf(stderr, "qvsim fig9: wrote %s/{fig9.csv,summary.md%s} in %.2f s\n", s.out_dir.c_str(),
               plot.failed || plot.note.rfind("Plot:", 0) != 0 ? "" : ",fig9.png", wall_s);
  return plot.failed ? kExitFailed : kExitOk;
}

}  // namespace

Verb add_fig9_command(Command qvsim) {
  Command app = add_command(qvsim, "fig9", "reproduce the paper's filter comparison 9C: fig9.csv, fig9.png, summary.md");
  app.footer(std::string(kFooter) + "\nfilter ids: " + estimation::filter_names());
  const auto flags = std::make_shared<Flags>();
  const int most = std::numeric_limits<int>::max();
  add_text(app, "--out", flags->out, "DIR", "output directory, created if missing").required();
  add_integer(app, "--seeds", flags->seeds, 1, most, "N", "Monte Carlo runs per cell, seeds 0..N-1 (default 20)");
  add_text(app, "--periods", flags->periods, "LIST",
           "sample periods in s, comma-separated (default 0.1,0.5,1,2,5,10,20)");
  add_text(app, "--filters", flags->filters, "LIST", "filter ids, comma-separated (listed below; default: all but ekf-d1)");
  add_integer(app, "--threads", flags->threads, 1, most, "N", "worker threads (default 2)");
  add_switch(app, "--no-plots", flags->no_plots, "write fig9.csv and summary.md only");
  add_text(app, "--python", flags->python, "PATH", "Python with matplotlib for the plot (default /usr/bin/python3)");
  add_text(app, "--plot-script", flags->plot_script, "PATH",
           "plotting script (default: tools/plots/fig9_plots.py of the source tree)");
  return {app, [flags] { return run(*flags); }};
}

}  // namespace qvsim::cli
