#pragma once
// One service of a run as the launcher's supervision loop sees it, however it runs: a process of
// its own (ProcessRunner: a service binary, process/child_process.hpp) or a thread of the
// launcher (ThreadRunner: the in-process run, the service a library class). The loop
// (launcher.cpp) polls each for its end, asks it to stop, bounds the wait and samples its
// resources the same way for both; signals (a fault's kill and pause) reach processes only, and
// an in-process run refuses a scenario with faults.
#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <stop_token>
#include <thread>

#include "process/child_process.hpp"

namespace qvsim::launch {

class ServiceRunner {
 public:
  virtual ~ServiceRunner() = default;
  /// Its exit code once it has ended: a process's own (128 + N for signal N), a thread's 0 (ok)
  /// or 1 (failed).
  virtual std::optional<int> poll() = 0;
  /// Asks it to stop cleanly: a process gets SIGCONT (paused, it could not act) and SIGINT; a
  /// thread's stop token is requested.
  virtual void request_stop() = 0;
  /// Waits up to `grace` for the end, then a process gets SIGKILL; a thread is joined (it watches
  /// its stop token). The exit code.
  virtual int finish(std::chrono::milliseconds grace) = 0;
  /// Sends `sig` to a process (true); a thread cannot take one (false).
  virtual bool signal(int sig) = 0;
  /// The process to sample (resource_usage.hpp); a thread has none of its own.
  virtual std::optional<pid_t> pid() const = 0;
  /// A process's CPU time (user + system, s) once it has ended; a thread has none of its own.
  virtual std::optional<double> cpu_s() const = 0;
};

class ProcessRunner final : public ServiceRunner {
 public:
  explicit ProcessRunner(std::unique_ptr<process::ChildProcess> child) : child_(std::move(child)) {}
  std::optional<int> poll() override { return child_->poll(); }
  void request_stop() override;
  int finish(std::chrono::milliseconds grace) override { return child_->wait_for(grace); }
  bool signal(int sig) override;
  std::optional<pid_t> pid() const override { return child_->pid(); }
  std::optional<double> cpu_s() const override { return child_->cpu_s(); }

 private:
  std::unique_ptr<process::ChildProcess> child_;
};

class ThreadRunner final : public ServiceRunner {
 public:
  /// Runs `body` on a new thread; what it returns is the exit code (it reports its own errors).
  explicit ThreadRunner(std::function<int(std::stop_token)> body);
  /// Requests stop and joins.
  ~ThreadRunner() override = default;
  std::optional<int> poll() override;
  void request_stop() override { thread_.request_stop(); }
  int finish(std::chrono::milliseconds grace) override;
  bool signal(int) override { return false; }
  std::optional<pid_t> pid() const override { return std::nullopt; }
  std::optional<double> cpu_s() const override { return std::nullopt; }

 private:
  std::atomic<int> code_{-1};
  std::jthread thread_;  // last: it uses code_
};

}  // namespace qvsim::launch
