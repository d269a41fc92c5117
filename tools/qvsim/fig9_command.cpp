#include "fig9_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_args.hpp"
#include "plot_script.hpp"
#include "estimation/fig9_experiment.hpp"
#include "estimation/filter_registry.hpp"

namespace qvsim::cli {
namespace {

namespace fs = std::filesystem;
using estimation::Fig9Cell;
using estimation::Fig9Config;
using estimation::FilterId;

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

std::string number(double x, const char* format = "%.6g") {
  if (!std::isfinite(x)) {
    return "nan";
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

bool write_csv(const fs::path& path, const std::vector<Fig9Cell>& cells) {
  std::ofstream f(path);
  f << "filter,period_s,rms_deg,nees,diverged,runs\n";
  for (const Fig9Cell& c : cells) {
    f << estimation::filter_name(c.filter) << ',' << number(c.period_s, "%g") << ',' << number(c.rms_deg) << ','
      << number(c.nees) << ',' << c.diverged << ',' << c.runs << '\n';
  }
  return static_cast<bool>(f);
}

// mekf_spec §9.1 (the numpy reference, 20 seeds, q_w = 1e-10), as printed there; "div" = all 20
// runs diverged. Columns: the spec's filter ids; rows: its periods.
struct SpecCell final {
  const char* filter;
  double period_s;
  const char* rms;
  const char* nees;
};
constexpr SpecCell kSpec[] = {
    {"ekf-eu", 0.1, "1.0458", "1.8e3"}, {"ekf-eu", 0.5, "div (20)", "–"}, {"ekf-eu", 1, "div (20)", "–"},
    {"ekf-eu", 2, "div (20)", "–"},     {"ekf-eu", 5, "div (20)", "–"},   {"ekf-eu", 10, "div (20)", "–"},
    {"ekf-eu", 20, "div (20)", "–"},    {"ekf-e1", 0.1, "0.0523", "2.88"}, {"ekf-e1", 0.5, "0.1030", "–"},
    {"ekf-e1", 1, "0.1463", "2.70"},    {"ekf-e1", 2, "0.2659", "3.66"},  {"ekf-e1", 5, "0.5296", "7.62"},
    {"ekf-e1", 10, "1.1306", "467"},    {"ekf-e1", 20, "div (20)", "div"}, {"ekf-es", 0.1, "0.0523", "–"},
    {"ekf-es", 0.5, "0.1030", "–"},     {"ekf-es", 1, "0.1463", "–"},     {"ekf-es", 2, "0.2660", "–"},
    {"ekf-es", 5, "0.5266", "–"},       {"ekf-es", 10, "1.1055", "–"},    {"ekf-es", 20, "1.6025 (6)", "–"},
    {"ekf-d1", 0.1, "0.0518", "2.91"},  {"ekf-d1", 0.5, "0.0952", "–"},   {"ekf-d1", 1, "0.1211", "3.08"},
    {"ekf-d1", 2, "0.1871", "4.33"},    {"ekf-d1", 5, "0.4046", "23.6"},  {"ekf-d1", 10, "7.4616", "1.04e4"},
    {"ekf-d1", 20, "div (20)", "div"},  {"ekf-ds", 0.1, "0.0518", "2.91"}, {"ekf-ds", 0.5, "0.0952", "–"},
    {"ekf-ds", 1, "0.1211", "3.08"},    {"ekf-ds", 2, "0.1871", "4.31"},  {"ekf-ds", 5, "0.2306", "3.64"},
    {"ekf-ds", 10, "0.3357", "4.36"},   {"ekf-ds", 20, "0.4214", "5.17"}, {"vi-1", 0.1, "0.0518", "2.91"},
    {"vi-1", 0.5, "0.0977", "–"},       {"vi-1", 1, "0.1699", "135"},     {"vi-1", 2, "0.5248", "1.78e3"},
    {"vi-1", 5, "3.4859", "6.08e4"},    {"vi-1", 10, "3.6731", "5.07e4"}, {"vi-1", 20, "4.0646", "4.3e4"},
    {"vi-s", 0.1, "0.0518", "2.91"},    {"vi-s", 0.5, "0.0951", "–"},     {"vi-s", 1, "0.1211", "3.08"},
    {"vi-s", 2, "0.1871", "4.29"},      {"vi-s", 5, "0.2306", "3.65"},    {"vi-s", 10, "0.3357", "4.35"},
    {"vi-s", 20, "0.4214", "5.20"},
};

const SpecCell* spec_cell(FilterId f, double period_s) {
  for (const SpecCell& c : kSpec) {
    if (estimation::filter_name(f) == c.filter && std::abs(c.period_s - period_s) < 1e-9) {
      return &c;
    }
  }
  return nullptr;
}

const Fig9Cell* find(const std::vector<Fig9Cell>& cells, FilterId f, double period_s) {
  for (const Fig9Cell& c : cells) {
    if (c.filter == f && c.period_s == period_s) {
      return &c;
    }
  }
  return nullptr;
}

std::string rms_text(const Fig9Cell& c) {
  if (c.diverged == c.runs) {
    return "div (" + std::to_string(c.diverged) + ")";
  }
  std::string s = number(c.rms_deg, "%.4f");
  return c.diverged > 0 ? s + " (" + std::to_string(c.diverged) + ")" : s;
}

std::string nees_text(const Fig9Cell& c) { return c.diverged == c.runs ? "div" : number(c.nees, "%.3g"); }

// The paper's claim, tested against what this run measured. Every sentence is conditional on the
// numbers, and on the filters that were run.
std::vector<std::string> findings(const Settings& s, const std::vector<Fig9Cell>& cells) {
  std::vector<std::string> out;
  const auto& periods = s.config.periods_s;
  const auto usable = [](const Fig9Cell* c) { return c != nullptr && c->diverged < c->runs; };
  const double longest = *std::max_element(periods.begin(), periods.end());

  // 1. VI with substeps against RK4 with substeps: the same thing?
  double worst = -1.0;
  for (double p : periods) {
    const Fig9Cell* a = find(cells, FilterId::vi_s, p);
    const Fig9Cell* b = find(cells, FilterId::ekf_ds, p);
    if (usable(a) && usable(b)) {
      worst = std::max(worst, std::abs(a->rms_deg / b->rms_deg - 1.0));
    }
  }
  if (worst >= 0.0) {
    out.push_back(worst < 0.02
                      ? "**vi-s and ekf-ds agree** at every period (largest RMS difference " + number(100 * worst, "%.2f") +
                            " %): with 0.1 s substeps and a chained Jacobian the integrator family does not matter."
                      : "vi-s and ekf-ds differ by up to " + number(100 * worst, "%.1f") +
                            " % in RMS: the substepped filters are not equivalent in this run.");
  }
  // 2. One VI step per sample against the gold standard.
  std::string ratios;
  double worst_ratio = 0.0;
  double worst_at = 0.0;
  for (double p : periods) {
    const Fig9Cell* v = find(cells, FilterId::vi_1, p);
    const Fig9Cell* d = find(cells, FilterId::ekf_ds, p);
    if (usable(v) && usable(d)) {
      const double r = v->rms_deg / d->rms_deg;
      ratios += (ratios.empty() ? "" : ", ") + number(r, "%.2f") + "× at " + number(p, "%g") + " s";
      if (r > worst_ratio) {
        worst_ratio = r;
        worst_at = p;
      }
    }
  }
  if (!ratios.empty()) {
    const Fig9Cell* v = find(cells, FilterId::vi_1, worst_at);
    out.push_back(worst_ratio > 1.5
                      ? "**One VI step per sample (vi-1) is worse than ekf-ds** at long periods (RMS ratio " + ratios +
                            "; worst at " + number(worst_at, "%g") + " s, NEES " + nees_text(*v) +
                            " there): the VI's O(h²) phase error, which its exact Jacobian cannot remove."
                      : "vi-1 stays within 1.5× of ekf-ds (RMS ratio " + ratios + ").");
  }
  // 3. The first-order EKFs.
  const auto divergence = [&](FilterId f) {
    std::string text;
    for (double p : periods) {
      const Fig9Cell* c = find(cells, f, p);
      if (c != nullptr && c->diverged > 0) {
        text += (text.empty() ? "" : ", ") + std::to_string(c->diverged) + "/" + std::to_string(c->runs) + " at " +
                number(p, "%g") + " s";
      }
    }
    return text;
  };
  for (FilterId f : {FilterId::ekf_eu, FilterId::ekf_e1, FilterId::ekf_es}) {
    if (std::find(s.config.filters.begin(), s.config.filters.end(), f) == s.config.filters.end()) {
      continue;
    }
    const std::string div = divergence(f);
    const Fig9Cell* at_longest = find(cells, f, longest);
    const Fig9Cell* gold = find(cells, FilterId::ekf_ds, longest);
    std::string line = std::string(estimation::filter_name(f)) + ": ";
    line += div.empty() ? "no diverged runs" : "diverged runs " + div;
    if (usable(at_longest) && usable(gold)) {
      line += "; at " + number(longest, "%g") + " s its RMS is " + number(at_longest->rms_deg / gold->rms_deg, "%.1f") +
              "× ekf-ds's";
    }
    out.push_back(line + ".");
  }
  // 4. Verdict: does a VI filter beat some EKF at the longest period, and is that the VI's doing?
  const Fig9Cell* vs = find(cells, FilterId::vi_s, longest);
  const Fig9Cell* ds = find(cells, FilterId::ekf_ds, longest);
  const Fig9Cell* v1 = find(cells, FilterId::vi_1, longest);
  const Fig9Cell* best_vi = usable(vs) ? vs : (usable(v1) ? v1 : nullptr);
  std::string beaten;
  for (FilterId f : {FilterId::ekf_eu, FilterId::ekf_e1, FilterId::ekf_es}) {
    const Fig9Cell* c = find(cells, f, longest);
    if (best_vi != nullptr && c != nullptr &&
        (c->diverged > best_vi->diverged || (usable(c) && c->rms_deg > 2.0 * best_vi->rms_deg))) {
      beaten += (beaten.empty() ? "" : ", ") + std::string(estimation::filter_name(f));
    }
  }
  std::string verdict = "**Verdict at Δt = " + number(longest, "%g") + " s.** ";
  if (!beaten.empty()) {
    verdict += "The paper's qualitative claim (a VI filter keeps working where a standard EKF fails or degrades) "
               "is reproduced against the first-order EKF(s) " +
               beaten + ". ";
  } else if (best_vi != nullptr) {
    verdict += "No first-order EKF in this run is clearly beaten by a VI filter. ";
  }
  if (usable(vs) && usable(ds)) {
    const bool same = std::abs(vs->rms_deg / ds->rms_deg - 1.0) < 0.02;
    const bool vi1_worse = usable(v1) && v1->rms_deg > 1.5 * ds->rms_deg;
    verdict += same ? "But the RK4-substep EKF with a chained variational Jacobian (ekf-ds) matches vi-s" +
                          std::string(vi1_worse ? " and beats vi-1" : "") +
                          ": the benefit comes from substepping and chaining Φ, not from the variational integrator."
                    : "vi-s and ekf-ds differ here; see the tables.";
  } else {
    verdict += "Run ekf-ds and vi-s together to tell the VI's contribution from the substepping's.";
  }
  out.push_back(verdict);
  return out;
}

bool write_summary(const Settings& s, const std::vector<Fig9Cell>& cells, double wall_s, const std::string& plot_note) {
  std::ofstream f(s.out_dir / "summary.md");
  const Fig9Config& c = s.config;
  f << "# Fig. 9 reproduction (Manchester & Peck 2016, seed §9C)\n\n"
    << "Scenario of mekf_spec.md §2: J = diag(1, 2, 3) kg m², torque-free, ω0 = [4, −5, 6] deg/s; sun and "
       "magnetometer vectors with σ = "
    << number(c.scenario.sigma, "%g") << " per component at every sample; TRIAD start from the first pair, "
    << "ω̂0 = ω0 + N(0, (" << number(c.scenario.sigma_omega0 * 180.0 / std::numbers::pi, "%g") << " deg/s)²); q_w = "
    << number(c.process_noise_psd, "%g") << " rad²/s³; " << number(c.scenario.duration_s, "%g")
    << " s runs, metrics over t ≥ " << number(c.scenario.metrics_start_s, "%g") << " s at the measurement times; "
    << c.seeds << " seeds (" << c.first_seed << "–" << c.first_seed + static_cast<std::uint64_t>(c.seeds) - 1
    << "); truth by RK4 at h ≤ " << number(c.scenario.truth_step_s, "%g") << " s; substeps h ≤ "
    << number(c.h_max_s, "%g") << " s. Wall time " << number(wall_s, "%.2f") << " s on " << c.threads
    << " thread(s). " << plot_note << "\n\n"
    << "Each cell: this run / the spec's §9.1 value (its own numpy implementation, seeds 0–19, another RNG — "
       "expect agreement to ~10–20 % with 20 seeds, less with fewer). \"div (n)\": n runs diverged (final error "
       "> 10° or a filter failure); RMS and NEES are pooled over the others.\n\n";
  const auto table = [&](const char* title, auto text_of, bool rms) {
    f << "## " << title << "\n\n| Δt [s] |";
    for (FilterId flt : c.filters) {
      f << ' ' << estimation::filter_name(flt) << " |";
    }
    f << "\n|---|";
    for (std::size_t i = 0; i < c.filters.size(); ++i) {
      f << "---|";
    }
    f << '\n';
    for (double p : c.periods_s) {
      f << "| " << number(p, "%g") << " |";
      for (FilterId flt : c.filters) {
        const Fig9Cell* cell = find(cells, flt, p);
        const SpecCell* ref = spec_cell(flt, p);
        f << ' ' << text_of(*cell) << " / " << (ref ? (rms ? ref->rms : ref->nees) : "–") << " |";
      }
      f << '\n';
    }
    f << '\n';
  };
  table("Posterior RMS attitude error [deg] (this run / spec)", rms_text, true);
  table("Mean NEES, 6-dof (nominal 6; below 6 is expected since q_w > 0 and the truth is noise-free)", nees_text,
        false);
  f << "## What the reproduction shows about the paper's claim\n\n";
  for (const std::string& line : findings(s, cells)) {
    f << "- " << line << '\n';
  }
  return static_cast<bool>(f);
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
  const std::vector<Fig9Cell> cells = estimation::run_fig9(s.config, [&](int done, int total) {
    const int percent = 100 * done / total;
    if (percent / 10 != last_percent / 10 || done == total) {
      std::fprintf(stderr, "qvsim fig9: %d/%d (seed, period) jobs done\n", done, total);
      last_percent = percent;
    }
  });
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!write_csv(s.out_dir / "fig9.csv", cells)) {
    std::fprintf(stderr, "qvsim fig9: cannot write %s\n", (s.out_dir / "fig9.csv").c_str());
    return kExitFailed;
  }
  const PlotResult plot = make_plot(s);
  std::fprintf(stderr, "qvsim fig9: %s\n", plot.note.c_str());
  if (!write_summary(s, cells, wall_s, plot.note)) {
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
