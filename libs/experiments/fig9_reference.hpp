#pragma once
// mekf_spec §9.1: the Fig. 9 table of the spec's independent numpy reference (20 seeds 0–19, its
// own RNG, q_w = 1e-10), as data. `qvsim fig9` prints it next to what it measured, and the
// experiment's tests hold their results against it (bands: the RNGs differ).
#include <span>

#include "experiments/fig9_experiment.hpp"

namespace qvsim::experiments {

struct Fig9Reference final {
  FilterId filter = FilterId::ekf_ds;
  double period_s = 0.0;
  /// Pooled RMS attitude error (deg) of the runs that did not diverge; < 0: all 20 diverged.
  double rms_deg = -1.0;
  int diverged = 0;    ///< of the 20 runs ("1.6025 (6)": 6 diverged)
  double nees = 0.0;   ///< mean NEES (6-dof); 0: the spec does not list it
  /// On the edge of divergence (heavy-tailed across seeds): a wider band, diverged runs allowed.
  bool fragile = false;
};

inline constexpr int kFig9ReferenceRuns = 20;

/// Every cell of the table, filter by filter.
std::span<const Fig9Reference> fig9_reference();
/// The cell for (filter, period), or nullptr for a period the table does not have.
const Fig9Reference* fig9_reference_cell(FilterId filter, double period_s);

}  // namespace qvsim::experiments
