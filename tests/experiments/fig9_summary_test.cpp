// qvsim fig9's outputs from synthetic cells: each finding follows the numbers it is about (the
// same cells with vi-s and ekf-ds apart give the opposite sentence), the summary shows the spec's
// reference value next to each measured cell, and the CSV holds every cell.
#include "experiments/fig9_summary.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "experiments/fig9_reference.hpp"

namespace qvsim::experiments {
namespace {

namespace fs = std::filesystem;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

Fig9Config config_of(std::vector<FilterId> filters, std::vector<double> periods) {
  Fig9Config c;
  c.filters = std::move(filters);
  c.periods_s = std::move(periods);
  c.seeds = 4;
  return c;
}

Fig9Cell cell(FilterId f, double period_s, double rms_deg, double nees, int diverged = 0) {
  return Fig9Cell{f, period_s, diverged == 4 ? kNan : rms_deg, diverged == 4 ? kNan : nees, diverged, 4};
}

bool has(const std::vector<std::string>& lines, const std::string& part) {
  for (const std::string& l : lines) {
    if (l.find(part) != std::string::npos) {
      return true;
    }
  }
  return false;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) {
    out += l + "\n";
  }
  return out;
}

// The paper's picture: vi-s and ekf-ds the same, vi-1 worse at long periods, ekf-e1 diverging at 20 s.
std::vector<Fig9Cell> paper_like() {
  return {cell(FilterId::vi_s, 1, 0.12, 3.1),   cell(FilterId::vi_s, 20, 0.42, 5.2),
          cell(FilterId::ekf_ds, 1, 0.1201, 3.1), cell(FilterId::ekf_ds, 20, 0.421, 5.2),
          cell(FilterId::vi_1, 1, 0.17, 135),  cell(FilterId::vi_1, 20, 4.06, 4e4),
          cell(FilterId::ekf_e1, 1, 0.15, 2.7), cell(FilterId::ekf_e1, 20, 0.0, 0.0, 4)};
}

const Fig9Config kPaperConfig =
    config_of({FilterId::ekf_e1, FilterId::ekf_ds, FilterId::vi_1, FilterId::vi_s}, {1.0, 20.0});

TEST(Fig9Summary, FindingsFollowTheNumbers) {
  const std::vector<std::string> f = fig9_findings(kPaperConfig, paper_like());
  EXPECT_TRUE(has(f, "**vi-s and ekf-ds agree** at every period (largest RMS difference 0.24 %)")) << joined(f);
  EXPECT_TRUE(has(f, "**One VI step per sample (vi-1) is worse than ekf-ds**")) << joined(f);
  EXPECT_TRUE(has(f, "worst at 20 s")) << joined(f);
  EXPECT_TRUE(has(f, "ekf-e1: diverged runs 4/4 at 20 s.")) << joined(f);
  EXPECT_TRUE(has(f, "reproduced against the first-order EKF(s) ekf-e1")) << joined(f);
  EXPECT_TRUE(has(f, "(ekf-ds) matches vi-s and beats vi-1")) << joined(f);

  // vi-s 10 % worse than ekf-ds at 20 s, vi-1 as good as ekf-ds, ekf-e1 healthy: every sentence turns.
  std::vector<Fig9Cell> cells = paper_like();
  cells[1].rms_deg = 0.463;
  cells[5].rms_deg = 0.43;
  cells[7] = cell(FilterId::ekf_e1, 20, 0.45, 5.0);
  const std::vector<std::string> g = fig9_findings(kPaperConfig, cells);
  EXPECT_TRUE(has(g, "vi-s and ekf-ds differ by up to 10.0 % in RMS")) << joined(g);
  EXPECT_TRUE(has(g, "vi-1 stays within 1.5× of ekf-ds")) << joined(g);
  EXPECT_TRUE(has(g, "ekf-e1: no diverged runs; at 20 s its RMS is 1.1× ekf-ds's.")) << joined(g);
  EXPECT_TRUE(has(g, "No first-order EKF in this run is clearly beaten by a VI filter.")) << joined(g);
  EXPECT_TRUE(has(g, "vi-s and ekf-ds differ here")) << joined(g);
}

TEST(Fig9Summary, WithoutEkfDsTheVerdictSaysWhatIsMissing) {
  const Fig9Config c = config_of({FilterId::ekf_e1, FilterId::vi_s}, {20.0});
  const std::vector<std::string> f =
      fig9_findings(c, {cell(FilterId::ekf_e1, 20, 0.0, 0.0, 4), cell(FilterId::vi_s, 20, 0.42, 5.2)});
  EXPECT_FALSE(has(f, "agree")) << joined(f);
  EXPECT_TRUE(has(f, "reproduced against the first-order EKF(s) ekf-e1")) << joined(f);
  EXPECT_TRUE(has(f, "Run ekf-ds and vi-s together")) << joined(f);
}

TEST(Fig9Summary, TheSummaryShowsTheSpecValueNextToEachCellAndTheCsvEveryCell) {
  const fs::path dir = fs::temp_directory_path() / ("qvsim_fig9_summary_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ASSERT_TRUE(write_fig9_summary(dir, kPaperConfig, paper_like(), 1.5, "Plot skipped: --no-plots was given."));
  std::stringstream md;
  md << std::ifstream(dir / "summary.md").rdbuf();
  const std::string text = md.str();
  // Rows of Δt = 20 s: this run / the spec (fig9_reference), in the order of the filters.
  EXPECT_NE(text.find("| 20 | div (4) / div (20) | 0.4210 / 0.4214 | 4.0600 / 4.0646 | 0.4200 / 0.4214 |"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("| 20 | div / div | 5.2 / 5.17 | 4e+04 / 4.3e+04 | 5.2 / 5.2 |"), std::string::npos) << text;
  EXPECT_NE(text.find("Plot skipped: --no-plots was given."), std::string::npos);
  EXPECT_NE(text.find("- **Verdict at Δt = 20 s.**"), std::string::npos);

  ASSERT_TRUE(write_fig9_csv(dir / "fig9.csv", paper_like()));
  std::ifstream csv(dir / "fig9.csv");
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(csv, line)) {
    lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 9u);
  EXPECT_EQ(lines[0], "filter,period_s,rms_deg,nees,diverged,runs");
  EXPECT_EQ(lines[2], "vi-s,20,0.42,5.2,0,4");
  EXPECT_EQ(lines[8], "ekf-e1,20,nan,nan,4,4");
  fs::remove_all(dir);
}

TEST(Fig9Summary, TheReferenceTableHoldsTheSpecsCells) {
  // mekf_spec §9.1: 7 filters at 7 periods.
  EXPECT_EQ(fig9_reference().size(), 49u);
  const Fig9Reference* es20 = fig9_reference_cell(FilterId::ekf_es, 20.0);
  ASSERT_NE(es20, nullptr);
  EXPECT_EQ(es20->rms_deg, 1.6025);
  EXPECT_EQ(es20->diverged, 6);
  EXPECT_TRUE(es20->fragile);
  ASSERT_NE(fig9_reference_cell(FilterId::ekf_d1, 20.0), nullptr);
  EXPECT_EQ(fig9_reference_cell(FilterId::ekf_d1, 20.0)->diverged, kFig9ReferenceRuns);
  EXPECT_EQ(fig9_reference_cell(FilterId::vi_s, 3.0), nullptr);
  for (const Fig9Reference& r : fig9_reference()) {
    EXPECT_EQ(r.rms_deg < 0.0, r.diverged == kFig9ReferenceRuns) << filter_name(r.filter) << " " << r.period_s;
  }
}

}  // namespace
}  // namespace qvsim::experiments
