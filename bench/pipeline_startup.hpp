#pragma once
// pipeline_bench --parts startup (issue 17): where the time from `qvsim run` to the first tick
// goes, per backend (fastdds, cyclone, mixed), and how long the shut-down takes.
//
// Each rep runs `qvsim run` of the demo (recorded, as qvsim run does by default; lockstep) as a
// child and reads the start-up marks every process leaves in its summary (startup_s: seconds of
// CLOCK_MONOTONIC, one clock for every process of the host; services/common/startup_marks.hpp):
// the launcher's (its participants, each spawn, its holds for the recorder's and the monitor's
// matches, the services' exit, the recorder's) and each service's (run: participant and
// endpoints exist; "<peers> k/n": the k-th peer of a start-up wait matched; matched: its wait is
// over; the dynamics' first and last tick). Every mark is printed as seconds since the bench
// forked qvsim, as the median over the reps, in time order: the start-up's timeline. The last
// peer count a service marked before "matched" is the pair that held it longest.
//
//   first tick  fork of qvsim run → the dynamics' tick 0 (target ≤ 0.6 s, PASS/FAIL on the median)
//   shut-down   the dynamics' last tick → qvsim run reaped (every process has exited by then)
//
// With a baseline (--baseline-bindir DIR, another build's bin/ with the same marks), every rep
// runs both builds back to back, in alternating order, and the ratios after ÷ before are printed.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace qvsim::bench {

struct StartupBenchOptions final {
  std::filesystem::path bindir;           ///< qvsim and the service binaries
  std::filesystem::path baseline_bindir;  ///< empty: no A/B
  std::filesystem::path work;             ///< run folders go below
  std::filesystem::path scenario;         ///< scenarios/demo.yaml
  double duration_s = 0.0;                ///< qvsim run --duration; 0: the scenario's (the demo's digest)
  int reps = 3;
  std::vector<std::string> backends;  ///< labels among fastdds, cyclone, mixed; empty: all three
  std::function<std::uint32_t()> next_domain;
};

/// Runs the part and prints it; false if a run failed (its folder is kept).
bool startup_part(const StartupBenchOptions& options);

}  // namespace qvsim::bench
