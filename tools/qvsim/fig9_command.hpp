#pragma once
// `qvsim fig9 --out DIR [--seeds N] [--periods LIST] [--filters LIST] [--threads N]`: the
// Fig. 9 reproduction of mekf_spec §2/§9 (estimation::run_fig9): every filter at every sample
// period over N seeds (default 20; periods 0.1,0.5,1,2,5,10,20 s; filters
// ekf-eu,ekf-e1,ekf-es,ekf-ds,vi-1,vi-s; ekf-d1 may be asked for too).
//
// Writes DIR/fig9.csv (header `filter,period_s,rms_deg,nees,diverged,runs`; "nan" where every
// run diverged), DIR/fig9.png (tools/plots/fig9_plots.py with Debian's /usr/bin/python3 +
// matplotlib; skipped with the reason on stderr and in summary.md if either is missing) and
// DIR/summary.md: the tables next to the spec's §9.1 values and what the numbers say about the
// paper's claim. Progress goes to stderr; the runs use --threads workers (default 2).
// Exit 0 on success (also when the plot was skipped), 1 if an output could not be written or the
// plot script failed, 2 for bad flags.
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_fig9_command(Command qvsim);

}  // namespace qvsim::cli
