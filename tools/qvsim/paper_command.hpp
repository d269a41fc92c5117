#pragma once
// `qvsim paper --out DIR [--quick]`: the seed's numerical examples, §9A (free rigid body) and §9B
// (Kane damper), with I = diag(1, 2, 3), ω0 = [π/4, −π/5, π/6] rad/s, q0 = identity:
//
//   (A) VI, RK4 and implicit midpoint at h = 0.2 s for 1e6 steps (2e5 s; --quick: 1e5 steps), and
//       RK45 (Dormand–Prince, ode45 default tolerances) over the same span at 0.2 s output
//       intervals. RK45 diverges there, so its run is bounded: it stops once its relative energy
//       error exceeds 100, or at an internal-step or wall-time budget, and says which.
//   (B) damper I_D = 0.2, co-rotating start, C ∈ {0.1, 1, 10, 100}, h = 0.3 s for 300 s: VI, RK4,
//       midpoint, RK45 (default tolerances, 0.3 s output), and a tight-tolerance Dormand–Prince
//       reference (rtol 1e-12) for the energy error. A run that blows up (E > 10 E0, or a
//       non-finite step) is stopped, reported, and the others continue.
//
// Writes decimated CSVs (the propagate format), manifest.csv, PNG plots made by
// tools/plots/paper_plots.py with Debian's /usr/bin/python3 + matplotlib (skipped, with the
// reason in summary.md and on stderr, if either is missing), and DIR/summary.md with the measured
// numbers next to vi_spec §10.3/§10.4's numpy reference values. Exit 0 on success (also when
// plots were skipped), 1 if an output could not be written or the plot script crashed, 2 for bad
// flags.
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_paper_command(Command qvsim);

}  // namespace qvsim::cli
