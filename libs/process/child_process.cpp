#include "process/child_process.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <mutex>

#include "process/spawn.hpp"

namespace qvsim::process {
namespace {

std::mutex& output_mutex() {
  static std::mutex m;
  return m;
}

/// Reads both pipes until both reach EOF; every complete line (and a final partial one) is
/// printed with the prefix.
void pump_lines(const std::string& prefix, std::array<int, 2> fds) {
  std::array<std::string, 2> pending;
  std::array<pollfd, 2> polled{};
  for (std::size_t i = 0; i < 2; ++i) {
    polled[i] = pollfd{fds[i], POLLIN, 0};
  }
  int open = 2;
  std::array<char, 4096> buffer{};
  while (open > 0) {
    if (::poll(polled.data(), polled.size(), -1) < 0) {
      if (errno == EINTR) {
        continue;
      }
      break;
    }
    for (std::size_t i = 0; i < 2; ++i) {
      if (polled[i].fd < 0 || polled[i].revents == 0) {
        continue;
      }
      const ssize_t n = ::read(polled[i].fd, buffer.data(), buffer.size());
      if (n < 0 && errno == EINTR) {
        continue;
      }
      if (n <= 0) {
        if (!pending[i].empty()) {
          print_line(prefix + pending[i]);
          pending[i].clear();
        }
        ::close(polled[i].fd);
        polled[i].fd = -1;
        --open;
        continue;
      }
      pending[i].append(buffer.data(), static_cast<std::size_t>(n));
      std::size_t start = 0;
      for (std::size_t nl = pending[i].find('\n'); nl != std::string::npos; nl = pending[i].find('\n', start)) {
        print_line(prefix + pending[i].substr(start, nl - start));
        start = nl + 1;
      }
      pending[i].erase(0, start);
    }
  }
}

}  // namespace

double cpu_seconds(const struct rusage& usage) {
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

void print_line(std::string_view line) {
  const std::lock_guard lock(output_mutex());
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fputc('\n', stderr);
  std::fflush(stderr);
}

ChildProcess::ChildProcess(std::string name, const std::string& path, const std::vector<std::string>& args)
    : name_(std::move(name)) {
  const Spawned child = spawn(SpawnSpec{.program = path, .args = args, .capture = true, .service = true});
  pid_ = child.pid;
  pump_ = std::jthread([prefix = "[" + name_ + "] ", fds = std::array<int, 2>{child.out_fd, child.err_fd}] {
    pump_lines(prefix, fds);
  });
}

ChildProcess::~ChildProcess() {
  if (!exit_code_) {
    wait_for(std::chrono::milliseconds(0));
  }
}

void ChildProcess::signal(int sig) const {
  if (!exit_code_ && pid_ > 0) {
    ::kill(pid_, sig);
  }
}

bool ChildProcess::reap(int options) {
  int status = 0;
  struct rusage usage {};
  pid_t got = 0;
  while ((got = ::wait4(pid_, &status, options, &usage)) < 0 && errno == EINTR) {
  }
  if (got != pid_ && (options & WNOHANG) != 0) {
    return false;  // still running
  }
  exit_code_ = exit_code_of(status);  // a blocking wait that failed (no such child): 0, as before
  if (got == pid_) {
    cpu_s_ = cpu_seconds(usage);
  }
  return true;
}

std::optional<int> ChildProcess::poll() {
  if (!exit_code_) {
    reap(WNOHANG);
  }
  return exit_code_;
}

int ChildProcess::wait_for(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!poll()) {
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(pid_, SIGKILL);
      reap(0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (pump_.joinable()) {
    pump_.join();  // the child is gone, so its pipes reach EOF (unless a grandchild holds them)
  }
  return *exit_code_;
}

}  // namespace qvsim::process
