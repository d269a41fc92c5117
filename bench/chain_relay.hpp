#pragma once
// The pipeline bench's "relay" part (issue 17, "the vendor's limit, measured beside it"): the
// raw 3-hop chain of one control period — state → estimate → command → the next state — as
// three processes of chain_relay_child, with qvsim's bus, topics, types, lockstep QoS and sample
// sizes and none of its logic, on each vendor assignment the speed part runs (fastdds, cyclone,
// and mixed with the roles of the mixed run: dynamics and estimator Fast DDS, controller
// Cyclone). Three variants, each run alone:
//   listener  inside the bus reader's callback, on the vendor's receive thread: the vendor's floor;
//   wait      from a thread blocked in Reader::wait, as qvsim's services do;
//   wait+fanout  the same with qvsim's other readers as two more processes that only count:
//             the sensors (every state) and the launcher's monitor (every state and estimate).
// Per run: the head's period times (steady clock between consecutive state writes) after a
// warm-up, as mean, p50 and p99. Then qvsim's own time per control period in lockstep —
// control period ÷ the speed part's steady speed (sim s per wall s) — as a ratio to the relay's
// mean period of the same bench run, the vendor's limit being the faster plain chain (listener or
// wait; a listener chain can stall, chain_relay_child.cpp): issue 17's goal is ≤ 2×.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace qvsim::bench {

struct RelayOptions final {
  std::filesystem::path bindir;  ///< holds chain_relay_child
  std::filesystem::path work;    ///< logs and period files
  int reps = 3;
  std::uint64_t periods = 3000;  ///< measured, per run: the 300 s demo's control periods
  std::uint64_t warmup = 200;    ///< first periods left out: discovery, matching, first allocations
  std::vector<std::string> backends;               ///< labels to run (empty: fastdds, cyclone, mixed)
  std::function<std::uint32_t()> next_domain;      ///< a fresh DDS domain id per run
};

/// Runs and prints the relay; with qvsim's steady speed per backend label (the speed part's
/// medians; none: no ratio) it prints qvsim's per-period time ÷ the relay's. False if a run failed.
bool relay_part(const RelayOptions& options, const std::map<std::string, double>& qvsim_steady_speed,
                double control_period_s);

}  // namespace qvsim::bench
