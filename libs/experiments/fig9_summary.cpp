#include "experiments/fig9_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "experiments/fig9_reference.hpp"

namespace qvsim::experiments {
namespace {

namespace fs = std::filesystem;
using estimation::FilterId;

std::string number(double x, const char* format = "%.6g") {
  if (!std::isfinite(x)) {
    return "nan";
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

const Fig9Cell* find(const std::vector<Fig9Cell>& cells, FilterId f, double period_s) {
  for (const Fig9Cell& c : cells) {
    if (c.filter == f && c.period_s == period_s) {
      return &c;
    }
  }
  return nullptr;
}

/// "0.4214"; "1.6025 (6)" when 6 runs diverged; "div (20)" when all did. The spec's table and
/// this run's cells are written alike.
std::string pooled_rms_text(double rms_deg, int diverged, bool all_diverged) {
  if (all_diverged) {
    return "div (" + std::to_string(diverged) + ")";
  }
  const std::string s = number(rms_deg, "%.4f");
  return diverged > 0 ? s + " (" + std::to_string(diverged) + ")" : s;
}

std::string rms_text(const Fig9Cell& c) { return pooled_rms_text(c.rms_deg, c.diverged, c.diverged == c.runs); }

std::string nees_text(const Fig9Cell& c) { return c.diverged == c.runs ? "div" : number(c.nees, "%.3g"); }

std::string reference_rms_text(const Fig9Reference& r) { return pooled_rms_text(r.rms_deg, r.diverged, r.rms_deg < 0.0); }

std::string reference_nees_text(const Fig9Reference& r) {
  if (r.rms_deg < 0.0) {
    return "div";
  }
  return r.nees > 0.0 ? number(r.nees, "%.3g") : "–";
}

}  // namespace

bool write_fig9_csv(const fs::path& path, const std::vector<Fig9Cell>& cells) {
  std::ofstream f(path);
  f << "filter,period_s,rms_deg,nees,diverged,runs\n";
  for (const Fig9Cell& c : cells) {
    f << estimation::filter_name(c.filter) << ',' << number(c.period_s, "%g") << ',' << number(c.rms_deg) << ','
      << number(c.nees) << ',' << c.diverged << ',' << c.runs << '\n';
  }
  return static_cast<bool>(f);
}

std::vector<std::string> fig9_findings(const Fig9Config& config, const std::vector<Fig9Cell>& cells) {
  std::vector<std::string> out;
  const auto& periods = config.periods_s;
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
    if (std::find(config.filters.begin(), config.filters.end(), f) == config.filters.end()) {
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

bool write_fig9_summary(const fs::path& out_dir, const Fig9Config& c, const std::vector<Fig9Cell>& cells, double wall_s,
                        const std::string& plot_note) {
  std::ofstream f(out_dir / "summary.md");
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
        const Fig9Reference* ref = fig9_reference_cell(flt, p);
        f << ' ' << text_of(*cell) << " / " << (ref ? (rms ? reference_rms_text(*ref) : reference_nees_text(*ref)) : "–")
          << " |";
      }
      f << '\n';
    }
    f << '\n';
  };
  table("Posterior RMS attitude error [deg] (this run / spec)", rms_text, true);
  table("Mean NEES, 6-dof (nominal 6; below 6 is expected since q_w > 0 and the truth is noise-free)", nees_text,
        false);
  f << "## What the reproduction shows about the paper's claim\n\n";
  for (const std::string& line : fig9_findings(c, cells)) {
    f << "- " << line << '\n';
  }
  return static_cast<bool>(f);
}

}  // namespace qvsim::experiments
