#pragma once
// The process half of `qvsim run`: starts a service binary as a child process, streams its
// stdout/stderr line by line to our stderr with a "[name] " prefix, forwards signals, and waits
// with a bound.
//
// Why this shape:
//  * each child gets its own process group, so a terminal's Ctrl-C reaches only the launcher,
//    which then stops the services in a controlled way (SIGINT to each, wait, SIGKILL the rest);
//  * PR_SET_PDEATHSIG(SIGTERM): if the launcher dies without cleaning up (a test killed on a
//    timeout), the services do not linger on the bus;
//  * every descriptor above 2 is closed in the child before exec, so a child holds neither the
//    other children's pipes (their EOF would never come) nor the launcher's DDS sockets.
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace qvsim::process {

/// Writes one whole line to stderr; lines from several threads never interleave.
void print_line(std::string_view line);

class ChildProcess final {
 public:
  /// fork + execv(path, {path, args...}). Throws std::runtime_error if the pipes or the fork fail
  /// (an exec failure shows as exit code 127 with a logged line).
  ChildProcess(std::string name, const std::string& path, const std::vector<std::string>& args);
  /// Kills the child if it still runs (SIGKILL), reaps it and joins the log pump.
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }
  /// Sends sig to the child unless it has been reaped.
  void signal(int sig) const;
  /// The exit code if the child has exited (128 + signal number if a signal ended it).
  std::optional<int> poll();
  /// Waits up to `timeout` for the exit; then SIGKILL and reap. Returns the exit code.
  int wait_for(std::chrono::milliseconds timeout);

 private:
  std::string name_;
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
  std::jthread pump_;  // reads both pipes until EOF
};

}  // namespace qvsim::process
