#include "experiments/fig9_experiment.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "experiments/fig9_reference.hpp"

namespace qvsim::experiments {
namespace {

const Fig9Cell& cell(const std::vector<Fig9Cell>& cells, FilterId f, double period) {
  for (const Fig9Cell& c : cells) {
    if (c.filter == f && c.period_s == period) {
      return c;
    }
  }
  throw std::logic_error("no such cell");
}

// Our RNG differs from the reference's, so only bands can be asserted: `rms_band` and `nees_band`
// are the allowed factors either way. Over twelve disjoint 3-seed batches the pooled RMS of the
// non-fragile cells spread by about ±40 % and the NEES by up to 3× around the 20-seed values.
void expect_within_spec(const std::vector<Fig9Cell>& cells, double rms_band, double nees_band) {
  for (const Fig9Reference& r : fig9_reference()) {
    if (r.filter == FilterId::ekf_d1) {
      continue;  // not in the comparison set the tests run (fig9_default_filters)
    }
    const Fig9Cell& c = cell(cells, r.filter, r.period_s);
    const std::string where = std::string(filter_name(r.filter)) + " at " + std::to_string(r.period_s) + " s";
    if (r.rms_deg < 0.0) {
      EXPECT_EQ(c.diverged, c.runs) << where;
      continue;
    }
    if (!r.fragile) {
      EXPECT_EQ(c.diverged, 0) << where;
    }
    const double band = r.fragile ? 1.5 * rms_band : rms_band;
    EXPECT_GT(c.rms_deg, r.rms_deg / band) << where;
    EXPECT_LT(c.rms_deg, r.rms_deg * band) << where;
    if (r.nees > 0.0) {
      EXPECT_GT(c.nees, r.nees / nees_band) << where;
      EXPECT_LT(c.nees, r.nees * nees_band) << where;
    }
  }
}

// The qualitative content of the reproduction (mekf_spec §9.2), which must hold in any sample.
void expect_spec_conclusions(const std::vector<Fig9Cell>& cells) {
  for (double p : {0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0}) {
    // VI-s and EKF-Ds are the same filter to a few digits: substeps + chained Φ.
    EXPECT_NEAR(cell(cells, FilterId::vi_s, p).rms_deg / cell(cells, FilterId::ekf_ds, p).rms_deg, 1.0, 0.01)
        << p;
  }
  // One VI step per sample loses from 2 s on, by far at 5 s, and is inconsistent.
  EXPECT_GT(cell(cells, FilterId::vi_1, 2.0).rms_deg, 2.0 * cell(cells, FilterId::ekf_ds, 2.0).rms_deg);
  EXPECT_GT(cell(cells, FilterId::vi_1, 5.0).rms_deg, 8.0 * cell(cells, FilterId::ekf_ds, 5.0).rms_deg);
  EXPECT_GT(cell(cells, FilterId::vi_1, 5.0).nees, 1e3);
  // The gold standard stays flat-ish: 20 s sampling costs less than 15× the 0.1 s RMS.
  EXPECT_LT(cell(cells, FilterId::ekf_ds, 20.0).rms_deg, 15.0 * cell(cells, FilterId::ekf_ds, 0.1).rms_deg);
}

TEST(Fig9Experiment, FewSeedsFallInsideGenerousBandsOfTheSpecTable) {
  Fig9Config config;
  config.seeds = 3;
  const std::vector<Fig9Cell> cells = run_fig9(config);
  ASSERT_EQ(cells.size(), config.filters.size() * config.periods_s.size());
  expect_within_spec(cells, 1.8, 4.0);
  expect_spec_conclusions(cells);
}

TEST(Fig9Experiment, EkfDsIsConsistentAtOneSecondSampling) {
  // With (almost) no process noise the model matches the noise-free truth, so the mean 6-dof
  // NEES over N runs at any one time is χ²(6N)/N. The time average has a smaller spread, so the
  // single-time 99.9 % band, [77.7, 173.7]/20 for N = 20 (Wilson–Hilferty), is a safe test.
  Fig9Config config;
  config.seeds = 20;
  config.periods_s = {1.0};
  config.filters = {FilterId::ekf_ds};
  config.process_noise_psd = 1e-14;
  const Fig9Cell c = run_fig9(config).front();
  EXPECT_EQ(c.diverged, 0);
  EXPECT_GT(c.nees, 77.7 / 20);
  EXPECT_LT(c.nees, 173.7 / 20);
}

TEST(Fig9Experiment, TableDoesNotDependOnTheThreadCount) {
  Fig9Config config;
  config.seeds = 3;
  config.periods_s = {1.0, 10.0};
  config.filters = {FilterId::ekf_ds, FilterId::vi_1};
  config.threads = 1;
  const std::vector<Fig9Cell> one = run_fig9(config);
  config.threads = 3;
  int calls = 0;
  const std::vector<Fig9Cell> three = run_fig9(config, [&](int done, int total) {
    ++calls;
    EXPECT_LE(done, total);
    EXPECT_EQ(total, 6);
  });
  EXPECT_EQ(calls, 6);
  ASSERT_EQ(one.size(), three.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].rms_deg, three[i].rms_deg);
    EXPECT_EQ(one[i].nees, three[i].nees);
    EXPECT_EQ(one[i].diverged, three[i].diverged);
  }
}

TEST(Fig9Experiment, BadConfigurationsAreRejected) {
  Fig9Config bad;
  bad.periods_s = {0.0};
  EXPECT_THROW(run_fig9(bad), std::invalid_argument);
  bad.periods_s = {500.0};
  EXPECT_THROW(run_fig9(bad), std::invalid_argument);
  bad = Fig9Config{};
  bad.seeds = 0;
  EXPECT_THROW(run_fig9(bad), std::invalid_argument);
}

TEST(SlowFig9Experiment, TwentySeedsReproduceTheSpecTable) {
  // The spec's own independent 20-seed batch (seeds 100–119) reproduced its table to ~10 %.
  const std::vector<Fig9Cell> cells = run_fig9(Fig9Config{});
  expect_within_spec(cells, 1.35, 2.0);
  expect_spec_conclusions(cells);
}

}  // namespace
}  // namespace qvsim::experiments
