#include "launch/service_runner.hpp"

#include <signal.h>

namespace qvsim::launch {

void ProcessRunner::request_stop() {
  child_->signal(SIGCONT);
  child_->signal(SIGINT);
}

bool ProcessRunner::signal(int sig) {
  child_->signal(sig);
  return true;
}

ThreadRunner::ThreadRunner(std::function<int(std::stop_token)> body)
    : thread_([this, body = std::move(body)](std::stop_token stop) { code_ = body(stop); }) {}

std::optional<int> ThreadRunner::poll() {
  const int code = code_;
  return code >= 0 ? std::optional<int>(code) : std::nullopt;
}

int ThreadRunner::finish(std::chrono::milliseconds) {
  if (thread_.joinable()) {
    thread_.join();
  }
  return code_;
}

}  // namespace qvsim::launch
