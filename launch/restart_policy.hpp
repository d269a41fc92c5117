#pragma once
// When and how `qvsim run` restarts a service process that ended before the run was over: the
// scenario's `supervision:` (core::SupervisionConfig; docs/services.md, "Faults and supervision").
// No processes here: the supervisor (fault_supervisor.hpp) says which process ended, with which
// code and when, and starts the new processes the policy says are due.
//
//   a crash         any exit that is not the end of the service's run (code ≠ 0 before the run is
//                   over). With `restart: on_failure` the service is restarted after
//                   backoff_s · 2^n, at most backoff_max_s (n: its restarts so far), while
//                   n < max_restarts; then the policy gives up. With `restart: never` (the
//                   default), or after giving up, the exit is final and the launcher stops the run.
//   a fault's kill  (expect_kill, before the SIGKILL) restarted restart_after_s after the kill
//                   when the fault names one (the policy's limits do not apply: the scenario asked
//                   for it); otherwise as a crash would be, except that a kill the policy does not
//                   restart is no failure: the run goes on without the service (real time; in
//                   lockstep the others stop at their barrier bound). A kill whose exit comes
//                   once the run is over needs nothing.
// Due restarts are handed out in the order they were decided; once the run is over none is.
//
// How (restart_args): a restarted dynamics resumes from its checkpoint (--resume), every time; a
// service killed by a lockstep fault rejoins the run at the tick the loop holds at
// (--rejoin-tick, core::lockstep_fault_tick); every other restart starts afresh. Real time and
// lockstep differ only there: lockstep kills have a hold tick, real-time kills and crashes none.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/sim_scenario.hpp"

namespace qvsim::launch {

/// What to do about a process that ended (RestartPolicy::on_exit).
struct RestartDecision final {
  using Clock = std::chrono::steady_clock;
  enum class Action {
    exit,       ///< final: the end of its run, or a crash with `restart: never` (the launcher's rules)
    give_up,    ///< final: a crash after max_restarts restarts
    restart,    ///< a new process at `due`
    stay_down,  ///< a fault's kill that is not restarted: the run goes on without the service
    run_over,   ///< a fault's kill that ended the process once the run was over: nothing to do
  };
  Action action = Action::exit;
  Clock::time_point due{};           ///< restart: when the new process starts
  double delay_s = 0.0;              ///< restart: due − the exit (the backoff; a restart_after_s kill: what is left of it)
  std::optional<std::size_t> fault;  ///< a fault's kill: the fault (its index in the injector)

  /// True: the supervision deals with the exit and the run goes on; false: the launcher's usual
  /// rules apply (code 0: the service is done; otherwise the run stops).
  bool handled() const { return action != Action::exit && action != Action::give_up; }
};

/// How a new process of a service starts.
struct RestartArgs final {
  bool resume = false;                      ///< --resume (dynamics: from its checkpoint)
  std::optional<std::uint64_t> rejoin_tick;  ///< --rejoin-tick (lockstep kills)
};

/// A restart whose time has come.
struct DueRestart final {
  std::string service;
  std::optional<std::size_t> fault;  ///< the fault whose kill it follows (none: a crash)
};

class RestartPolicy final {
 public:
  using Clock = std::chrono::steady_clock;

  explicit RestartPolicy(core::SupervisionConfig config);

  /// The delay before the restart of a service that has been restarted `restarts` times:
  /// min(backoff_max_s, backoff_s · 2^restarts).
  double backoff_s(std::uint32_t restarts) const;

  /// A fault is about to SIGKILL `service` at `killed_at`: its next exit is the fault's doing.
  void expect_kill(const std::string& service, std::size_t fault, std::optional<double> restart_after_s,
                   Clock::time_point killed_at);

  /// The process of `service` (restarted `restarts` times so far) exited with `code` at `now`;
  /// `run_over`: the dynamics has ended its run. A restart is scheduled (pending) when decided.
  RestartDecision on_exit(const std::string& service, std::uint32_t restarts, int code, bool run_over,
                          Clock::time_point now);

  /// A restart of `service` is scheduled and not yet due.
  bool pending(const std::string& service) const;

  /// Removes and returns the restarts due at `now`, in the order they were decided. Once the run
  /// is over every scheduled restart is dropped and none returned.
  std::vector<DueRestart> take_due(Clock::time_point now, bool run_over);

  /// The flags of a new process of `service`; `fault_hold_tick`: the lockstep hold tick of the
  /// fault whose kill it follows (none for a crash or a real-time fault).
  static RestartArgs restart_args(const std::string& service, std::optional<std::uint64_t> fault_hold_tick);

 private:
  struct ExpectedKill {
    std::string service;
    std::size_t fault;
    std::optional<double> restart_after_s;
    Clock::time_point killed_at;
  };
  struct Scheduled {
    std::string service;
    Clock::time_point due;
    std::optional<std::size_t> fault;
  };

  core::SupervisionConfig config_;
  std::vector<ExpectedKill> expected_kills_;  // in kill order; an exit takes its service's first
  std::vector<Scheduled> scheduled_;
};

}  // namespace qvsim::launch
