#pragma once
// Real-time pacing of one thread to absolute deadlines (the dynamics' tick loop; measured in
// docs/performance.md, "1 kHz real-time tick jitter").
//
// wait_until(due) returns at or after `due` (never before) and gives the lateness now − due:
//  1. clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) to due − spin_margin: an absolute sleep, so
//     a preemption between reading the clock and sleeping cannot push the wake-up later (a
//     relative sleep computed from `due`, which std::this_thread::sleep_until does, can);
//  2. with spin_margin > 0, a busy wait on the clock for the rest: the kernel's wake-up latency
//     (timer slack, the scheduler's wake-up path) is taken out of the tick start, at the cost of
//     up to spin_margin of CPU per tick on this thread.
// std::chrono::steady_clock is CLOCK_MONOTONIC (libstdc++), so its time points are the deadlines.
//
// The constructor configures the calling thread, and the destructor restores it (the pacer must
// live and die on that thread):
//  - timer slack (prctl PR_SET_TIMERSLACK): the kernel may fire a sleeper's timer up to this late
//    to batch wake-ups; the default of 50 µs is 5 % of a 1 kHz tick;
//  - fifo_priority 1..99: SCHED_FIFO at that priority and mlockall(MCL_CURRENT | MCL_FUTURE) (no
//    page fault stalls a tick; process-wide, undone with munlockall). Not permitted (no
//    CAP_SYS_NICE / CAP_IPC_LOCK, an RT-throttled cgroup): a warning and the report says so, the
//    run goes on under the normal policy. 0: the thread's policy is left alone.
#include <chrono>
#include <cstdint>
#include <string>

#include <spdlog/logger.h>

#include "core/json_fields.hpp"

namespace qvsim::services {

struct PacingOptions final {
  double spin_margin_s = 0.0;         ///< ≥ 0: busy-wait this last part of every wait
  std::uint64_t timer_slack_ns = 1;   ///< ≥ 1 (0 would mean "the default slack" to the kernel)
  int fifo_priority = 0;              ///< 0: off; 1..99: SCHED_FIFO + mlockall
};

/// What the constructor managed to apply (for the summary and the logs).
struct PacingReport final {
  std::uint64_t timer_slack_ns = 0;  ///< as read back from the kernel; 0 if it could not be set
  bool fifo = false;                 ///< the thread runs SCHED_FIFO at the asked priority
  bool memory_locked = false;
  std::string refused;  ///< why an asked-for setting was not applied ("" when all were)
};

template <core::FieldsOf<PacingReport> S, class Visit>
void fields(S& s, Visit& v) {
  v("timer_slack_ns", s.timer_slack_ns);
  v("fifo", s.fifo);
  v("memory_locked", s.memory_locked);
  v("refused", s.refused);
}

class TickPacer final {
 public:
  using Clock = std::chrono::steady_clock;

  TickPacer(const PacingOptions& options, spdlog::logger& log);
  ~TickPacer();
  TickPacer(const TickPacer&) = delete;
  TickPacer& operator=(const TickPacer&) = delete;

  /// Blocks until `due` (see the header); returns max(0, now − due) in seconds.
  double wait_until(Clock::time_point due) const;

  const PacingReport& report() const { return report_; }

 private:
  Clock::duration spin_margin_;
  PacingReport report_;
  std::uint64_t previous_slack_ns_ = 0;
  int previous_policy_ = 0;
  int previous_priority_ = 0;
};

}  // namespace qvsim::services
