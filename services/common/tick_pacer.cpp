#include "common/tick_pacer.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace qvsim::services {
namespace {

static_assert(std::chrono::steady_clock::is_steady);

timespec to_timespec(TickPacer::Clock::time_point t) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  timespec ts{};
  ts.tv_sec = static_cast<std::time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

std::string error_text(int err) { return std::strerror(err); }

}  // namespace

TickPacer::TickPacer(const PacingOptions& options, spdlog::logger& log)
    : spin_margin_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.spin_margin_s))) {
  const int slack = ::prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
  previous_slack_ns_ = slack > 0 ? static_cast<std::uint64_t>(slack) : 0;
  if (::prctl(PR_SET_TIMERSLACK, static_cast<unsigned long>(options.timer_slack_ns), 0, 0, 0) == 0) {
    const int now = ::prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
    report_.timer_slack_ns = now > 0 ? static_cast<std::uint64_t>(now) : 0;
  } else {
    report_.refused = "timer slack: " + error_text(errno);
  }
  sched_param param{};
  (void)::pthread_getschedparam(::pthread_self(), &previous_policy_, &param);
  previous_priority_ = param.sched_priority;
  if (options.fifo_priority > 0) {
    sched_param fifo{};
    fifo.sched_priority = options.fifo_priority;
    if (const int err = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &fifo); err == 0) {
      report_.fifo = true;
    } else {
      report_.refused += (report_.refused.empty() ? "" : "; ") + std::string("SCHED_FIFO ") +
                         std::to_string(options.fifo_priority) + ": " + error_text(err);
    }
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      report_.memory_locked = true;
    } else {
      report_.refused += (report_.refused.empty() ? "" : "; ") + std::string("mlockall: ") + error_text(errno);
    }
  }
  if (!report_.refused.empty()) {
    log.warn("real-time pacing: not applied: {}; running without it", report_.refused);
  }
  log.info("real-time pacing: timer slack {} ns, spin margin {} us, {}{}", report_.timer_slack_ns,
           std::chrono::duration<double, std::micro>(spin_margin_).count(),
           report_.fifo ? "SCHED_FIFO " + std::to_string(options.fifo_priority) : std::string("normal scheduling"),
           report_.memory_locked ? ", memory locked" : "");
}

TickPacer::~TickPacer() {
  if (report_.memory_locked) {
    ::munlockall();
  }
  if (report_.fifo) {
    sched_param param{};
    param.sched_priority = previous_priority_;
    ::pthread_setschedparam(::pthread_self(), previous_policy_, &param);
  }
  if (previous_slack_ns_ > 0) {
    ::prctl(PR_SET_TIMERSLACK, static_cast<unsigned long>(previous_slack_ns_), 0, 0, 0);
  }
}

double TickPacer::wait_until(Clock::time_point due) const {
  const timespec wake = to_timespec(due - spin_margin_);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
  }
  Clock::time_point now = Clock::now();
  while (now < due) {
    cpu_relax();
    now = Clock::now();
  }
  return std::chrono::duration<double>(now - due).count();
}

}  // namespace qvsim::services
