#include "process/spawn.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <linux/close_range.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace qvsim::process {
namespace {

// What the child writes to the status pipe before it gives up: {stage, errno}.
constexpr int kExecFailed = 1;
constexpr int kSchedulingFailed = 2;

void close_all(std::initializer_list<int> fds) {
  for (const int fd : fds) {
    if (fd >= 0) {
      ::close(fd);
    }
  }
}

}  // namespace

int exit_code_of(int status) {
  if (WIFEXITED(status)) {
    return WEXITSTATUS(status);
  }
  if (WIFSIGNALED(status)) {
    return 128 + WTERMSIG(status);
  }
  return 255;
}

Spawned spawn(const SpawnSpec& spec) {
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  std::vector<std::string> argv_text{spec.program};
  argv_text.insert(argv_text.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);

  // exec_status: the child writes {stage, errno} to it when it gives up; a successful exec closes
  // it (O_CLOEXEC), so the parent reads EOF.
  int out_pipe[2] = {-1, -1};
  int err_pipe[2] = {-1, -1};
  int exec_status[2] = {-1, -1};
  const auto close_pipes = [&] {
    close_all({out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1], exec_status[0], exec_status[1]});
  };
  if ((spec.capture && (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0)) ||
      ::pipe2(exec_status, O_CLOEXEC) != 0) {
    const std::string reason = std::strerror(errno);
    close_pipes();
    throw std::runtime_error("pipe: " + reason);
  }
  const int null_in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const std::string reason = std::strerror(errno);
    close_pipes();
    close_all({null_in});
    throw std::runtime_error("fork: " + reason);
  }
  if (pid == 0) {
    if (spec.service) {
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) {  // the parent died before prctl took effect
        ::_exit(1);
      }
    }
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (null_in >= 0) {
      ::dup2(null_in, STDIN_FILENO);
    }
    if (spec.capture) {
      ::dup2(out_pipe[1], STDOUT_FILENO);
      ::dup2(err_pipe[1], STDERR_FILENO);
    } else if (spec.log_fd >= 0) {
      ::dup2(spec.log_fd, STDOUT_FILENO);
      ::dup2(spec.log_fd, STDERR_FILENO);
    }
    if (spec.timer_slack_ns > 0) {
      ::prctl(PR_SET_TIMERSLACK, spec.timer_slack_ns);
    }
    if (spec.fifo_priority > 0) {
      const sched_param param{spec.fifo_priority};
      if (::sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
        const int failure[2] = {kSchedulingFailed, errno};
        [[maybe_unused]] const ssize_t n = ::write(exec_status[1], failure, sizeof failure);
        ::_exit(126);
      }
    }
    // Every descriptor above 2 closes at exec, exec_status[1] among them: the status pipe stays
    // open until then. (Before Linux 5.11 there is no CLOSE_RANGE_CLOEXEC: close all but it.)
    if (::close_range(3, ~0U, CLOSE_RANGE_CLOEXEC) != 0) {
      ::close_range(3, static_cast<unsigned>(exec_status[1] - 1), 0);
      ::close_range(static_cast<unsigned>(exec_status[1] + 1), ~0U, 0);
    }
    if (spec.search_path) {
      ::execvp(argv[0], argv.data());
    } else {
      ::execv(argv[0], argv.data());
    }
    const int failure[2] = {kExecFailed, errno};
    [[maybe_unused]] const ssize_t n = ::write(exec_status[1], failure, sizeof failure);
    ::_exit(127);
  }
  close_all({out_pipe[1], err_pipe[1], exec_status[1], null_in});
  int failure[2] = {0, 0};
  ssize_t n = 0;
  do {
    n = ::read(exec_status[0], failure, sizeof failure);
  } while (n < 0 && errno == EINTR);
  ::close(exec_status[0]);
  if (n == static_cast<ssize_t>(sizeof failure)) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    close_all({out_pipe[0], err_pipe[0]});
    throw std::runtime_error("cannot run " + spec.program +
                             (failure[0] == kSchedulingFailed ? " under SCHED_FIFO: " : ": ") + std::strerror(failure[1]));
  }
  return Spawned{pid, out_pipe[0], err_pipe[0]};
}

}  // namespace qvsim::process
