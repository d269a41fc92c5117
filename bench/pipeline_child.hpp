#pragma once
// A child process with a wall-clock bound, for the pipeline bench, started by libs/process's spawn:
// stdout and stderr to a log file, no inherited descriptor (the child must not hold the bench's
// DDS sockets), its own process group and SIGTERM when the bench dies, so it never outlives the
// bench. Past the bound it gets SIGTERM, then SIGKILL after a grace period. Only this pid is ever
// signalled. Optionally the child runs with a smaller timer slack or under SCHED_FIFO (the jitter
// experiments).
#include <chrono>
#include <string>
#include <vector>

namespace qvsim::bench {

/// How the child is scheduled; both are inherited by everything it starts (threads, processes).
struct ChildScheduling final {
  unsigned long timer_slack_ns = 0;  ///< 0: leave the inherited slack (Linux default 50 µs)
  int fifo_priority = 0;             ///< > 0: SCHED_FIFO at this priority (needs root)
};

struct ChildResult final {
  int exit_code = -1;      ///< the child's exit status; −1 if it died by a signal
  bool timed_out = false;  ///< the bound passed and the child was signalled
  double wall_s = 0.0;     ///< fork to reap, as seen by the bench
};

/// Runs path with args to completion (or the bound). Throws std::runtime_error if the child cannot
/// be started (fork, exec, SCHED_FIFO refused) or the log cannot be opened.
ChildResult run_child(const std::string& path, const std::vector<std::string>& args, const std::string& log_path,
                      std::chrono::seconds bound, const ChildScheduling& scheduling = {});

}  // namespace qvsim::bench
