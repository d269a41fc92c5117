#pragma once
// DIR/summary.md of `qvsim paper`: the measured tables, vi_spec §10.3/§10.4's numpy reference
// values next to them (as "spec (numpy reference)" vs "qvsim (measured)"), and in words where a
// method went unstable.
#include <string>
#include <vector>

#include "experiments/paper_runs.hpp"

namespace qvsim::experiments::paper {

struct PlotResult final {
  bool made = false;
  bool script_crashed = false;
  std::string note;  ///< what happened, for summary.md and stderr
};

void write_summary(const Settings& s, const std::vector<FreeBodyRun>& a, const std::vector<DamperCase>& b,
                   const PlotResult& plots, double total_wall_s);

}  // namespace qvsim::experiments::paper
