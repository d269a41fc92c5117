#pragma once
// The one fork + exec of qvsim (ChildProcess and run_to_end are built on it). Every child gets
// stdin from /dev/null, an empty signal mask (the launcher blocks SIGINT/SIGTERM, and exec keeps
// masks), and no descriptor above 2: it holds neither another child's pipes (whose EOF would
// then never come) nor the parent's DDS sockets.
#include <sys/types.h>

#include <string>
#include <vector>

namespace qvsim::process {

struct SpawnSpec final {
  std::string program;            ///< a path; or, with search_path, a name looked up on PATH
  std::vector<std::string> args;  ///< after argv[0] (= program)
  bool search_path = false;       ///< execvp instead of execv
  bool capture = true;            ///< stdout and stderr to pipes; false: the parent's own, or log_fd
  int log_fd = -1;                ///< without capture, >= 0: stdout and stderr go to it (a log file)
  /// A service of a run: its own process group (a terminal's Ctrl-C reaches only the launcher,
  /// which stops the services in order) and SIGTERM when the parent dies (PR_SET_PDEATHSIG), so
  /// a launcher killed on a timeout leaves no service on the bus.
  bool service = false;
  /// The pipeline bench's jitter experiments; both are inherited by everything the child starts.
  unsigned long timer_slack_ns = 0;  ///< > 0: PR_SET_TIMERSLACK (Linux default 50 µs)
  int fifo_priority = 0;             ///< > 0: SCHED_FIFO at this priority (needs root)
};

struct Spawned final {
  pid_t pid = -1;
  int out_fd = -1;  ///< read end of the child's stdout (capture), else -1; the caller closes it
  int err_fd = -1;  ///< read end of the child's stderr (capture), else -1
};

/// Starts the program and returns once it runs (exec succeeded). Throws std::runtime_error
/// "cannot run PROGRAM: reason" if exec fails (no such file, not executable) or the scheduling
/// cannot be set, and if no pipe or process can be made.
Spawned spawn(const SpawnSpec& spec);

/// The exit code of a waitpid status: the program's own, or 128 + N when signal N ended it.
int exit_code_of(int status);

}  // namespace qvsim::process
