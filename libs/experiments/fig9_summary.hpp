#pragma once
// The outputs of `qvsim fig9` (seed §9C, mekf_spec §9) from the cells of run_fig9: DIR/fig9.csv,
// and DIR/summary.md with this run's tables next to the spec's (fig9_reference.hpp) and what they
// say about the paper's claim.
#include <filesystem>
#include <string>
#include <vector>

#include "experiments/fig9_experiment.hpp"

namespace qvsim::experiments {

/// One row per cell: filter,period_s,rms_deg,nees,diverged,runs. False if it could not be written.
bool write_fig9_csv(const std::filesystem::path& path, const std::vector<Fig9Cell>& cells);

/// The paper's claim tested against what the run measured, one sentence each: vi-s against
/// ekf-ds, vi-1 against ekf-ds, the first-order EKFs' divergence, and a verdict at the longest
/// period. Every sentence is conditional on the numbers and on the filters that were run.
std::vector<std::string> fig9_findings(const Fig9Config& config, const std::vector<Fig9Cell>& cells);

/// DIR/summary.md: the settings, the RMS and NEES tables (this run / the spec), the findings and
/// `plot_note`. False if it could not be written.
bool write_fig9_summary(const std::filesystem::path& out_dir, const Fig9Config& config,
                        const std::vector<Fig9Cell>& cells, double wall_s, const std::string& plot_note);

}  // namespace qvsim::experiments
