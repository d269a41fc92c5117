#include "pipeline_child.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <stdexcept>
#include <thread>

#include "process/spawn.hpp"

namespace qvsim::bench {
namespace {

using Clock = std::chrono::steady_clock;

/// Polls for the child's exit until the deadline; its status, or nothing.
bool reap_until(pid_t pid, Clock::time_point deadline, int& status) {
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      return true;
    }
    if (r < 0 || Clock::now() >= deadline) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

ChildResult run_child(const std::string& path, const std::vector<std::string>& args, const std::string& log_path,
                      std::chrono::seconds bound, const ChildScheduling& scheduling) {
  const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) {
    throw std::runtime_error("cannot open " + log_path);
  }
  const Clock::time_point start = Clock::now();
  process::Spawned child;
  try {
    child = process::spawn(process::SpawnSpec{.program = path,
                                              .args = args,
                                              .capture = false,
                                              .log_fd = log,
                                              .service = true,
                                              .timer_slack_ns = scheduling.timer_slack_ns,
                                              .fifo_priority = scheduling.fifo_priority});
  } catch (...) {
    ::close(log);
    throw;
  }
  ::close(log);

  ChildResult result;
  int status = 0;
  if (!reap_until(child.pid, start + bound, status)) {
    result.timed_out = true;
    ::kill(child.pid, SIGTERM);
    if (!reap_until(child.pid, Clock::now() + std::chrono::seconds(15), status)) {
      ::kill(child.pid, SIGKILL);
      ::waitpid(child.pid, &status, 0);
    }
  }
  result.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace qvsim::bench
