#pragma once
// The process half of `qvsim run`: starts a service binary as a child process, streams its
// stdout/stderr line by line to our stderr with a "[name] " prefix, forwards signals, and waits
// with a bound.
//
// The child is started by spawn.hpp as a service: its own process group (a terminal's Ctrl-C
// reaches only the launcher, which then stops the services in order: SIGINT to each, wait,
// SIGKILL the rest), SIGTERM when the launcher dies without cleaning up (a test killed on a
// timeout), so no service lingers on the bus, and no descriptor above 2 inherited.
#include <sys/resource.h>
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace qvsim::process {

/// User + system CPU seconds of a getrusage/wait4 record.
double cpu_seconds(const struct rusage& usage);

/// Writes one whole line to stderr; lines from several threads never interleave.
void print_line(std::string_view line);

class ChildProcess final {
 public:
  /// execv(path, {path, args...}) in a new child. Throws std::runtime_error if the pipes or the
  /// fork fail, or "cannot run PATH: reason" if exec does.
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
  /// The CPU time (user + system, s) the child used, once it has been reaped (wait4's rusage:
  /// exact, where sampling /proc would miss a short-lived child's last stretch).
  std::optional<double> cpu_s() const { return cpu_s_; }

 private:
  /// wait4 with `options`; true (exit code and CPU time set) if the child was reaped.
  bool reap(int options);
  std::string name_;
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
  std::optional<double> cpu_s_;
  std::jthread pump_;  // reads both pipes until EOF
};

}  // namespace qvsim::process
