#include "process/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>

namespace qvsim::process {
namespace {

std::mutex& output_mutex() {
  static std::mutex m;
  return m;
}

int exit_code_of(int status) {
  if (WIFEXITED(status)) {
    return WEXITSTATUS(status);
  }
  if (WIFSIGNALED(status)) {
    return 128 + WTERMSIG(status);
  }
  return 255;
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

void print_line(std::string_view line) {
  const std::lock_guard lock(output_mutex());
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fputc('\n', stderr);
  std::fflush(stderr);
}

ChildProcess::ChildProcess(std::string name, const std::string& path, const std::vector<std::string>& args)
    : name_(std::move(name)) {
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  std::vector<std::string> argv_text;
  argv_text.push_back(path);
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);

  int out_pipe[2];
  int err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) {
    throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  }
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  }
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) {
    for (const int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) {
      ::close(fd);
    }
    throw std::runtime_error("fork: " + std::string(std::strerror(errno)));
  }
  if (pid_ == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) {  // the launcher died before prctl took effect
      ::_exit(1);
    }
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);  // the launcher blocks SIGINT/SIGTERM; exec keeps masks
    ::dup2(out_pipe[1], STDOUT_FILENO);
    ::dup2(err_pipe[1], STDERR_FILENO);
    ::close_range(3, ~0U, 0);
    ::execv(path.c_str(), argv.data());
    static constexpr char kMessage[] = "exec failed\n";
    [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  pump_ = std::jthread([prefix = "[" + name_ + "] ", fds = std::array<int, 2>{out_pipe[0], err_pipe[0]}] {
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

std::optional<int> ChildProcess::poll() {
  if (!exit_code_) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exit_code_ = exit_code_of(status);
    }
  }
  return exit_code_;
}

int ChildProcess::wait_for(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!poll()) {
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      exit_code_ = exit_code_of(status);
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
