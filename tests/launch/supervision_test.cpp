// The launcher's supervision loop on service threads (no processes, no bus) and, for SIGKILL
// after the grace period, one real process.
#include "launch/supervision.hpp"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include <gtest/gtest.h>

namespace qvsim::launch {
namespace {

using namespace std::chrono_literals;

/// A service thread that ends with `code` after `after`, or when asked to stop (then 0).
ServiceSlot thread_slot(const std::string& name, int code, std::chrono::milliseconds after,
                        std::atomic<bool>* asked_to_stop = nullptr) {
  ServiceSlot slot;
  slot.name = name;
  slot.runner = std::make_unique<ThreadRunner>([=](std::stop_token stop) {
    const auto until = std::chrono::steady_clock::now() + after;
    while (std::chrono::steady_clock::now() < until) {
      if (stop.stop_requested()) {
        if (asked_to_stop != nullptr) {
          *asked_to_stop = true;
        }
        return 0;
      }
      std::this_thread::sleep_for(1ms);
    }
    return code;
  });
  return slot;
}

sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGUSR1);  // stands in for SIGINT/SIGTERM, which ctest itself may use
  return set;
}

SupervisionLimits fast() {
  SupervisionLimits l;
  l.poll = 10ms;
  l.end_grace = 200ms;
  l.stop_grace = 200ms;
  return l;
}

TEST(Supervision, EndsWhenEveryServiceHasEndedWithTheirExitCodes) {
  std::vector<ServiceSlot> slots;
  slots.push_back(thread_slot("estimator", 0, 50ms));
  slots.push_back(thread_slot("dynamics", 0, 100ms));
  const SupervisionResult r = supervise(slots, stop_signals(), fast(), {});
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.exit_codes, (std::vector<int>{0, 0}));
}

TEST(Supervision, AFailedServiceStopsTheOthers) {
  std::atomic<bool> asked = false;
  std::vector<ServiceSlot> slots;
  slots.push_back(thread_slot("estimator", 1, 20ms));
  slots.push_back(thread_slot("dynamics", 0, 60s, &asked));
  const SupervisionResult r = supervise(slots, stop_signals(), fast(), {});
  EXPECT_FALSE(r.stopped);  // ended by the failure, not by a signal or the bound
  EXPECT_EQ(r.exit_codes, (std::vector<int>{1, 0}));
  EXPECT_TRUE(asked);
}

TEST(Supervision, TheTimeBoundStopsTheRun) {
  std::atomic<bool> asked = false;
  SupervisionLimits limits = fast();
  limits.timeout_s = 0.1;
  std::vector<ServiceSlot> slots;
  slots.push_back(thread_slot("dynamics", 0, 60s, &asked));
  const SupervisionResult r = supervise(slots, stop_signals(), limits, {});
  EXPECT_TRUE(r.stopped);
  EXPECT_TRUE(asked);
}

TEST(Supervision, OnceTheDynamicsEndedTheOthersAreStoppedAfterTheEndGrace) {
  std::atomic<bool> asked = false;
  std::vector<ServiceSlot> slots;
  slots.push_back(thread_slot("sensors", 0, 60s, &asked));
  slots.push_back(thread_slot("dynamics", 0, 10ms));
  const SupervisionResult r = supervise(slots, stop_signals(), fast(), {});
  EXPECT_FALSE(r.stopped);
  EXPECT_TRUE(asked);
  EXPECT_EQ(r.exit_codes, (std::vector<int>{0, 0}));
}

TEST(Supervision, AStopSignalStopsTheRun) {
  const sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // before the threads: they inherit it
  std::atomic<bool> asked = false;
  std::vector<ServiceSlot> slots;
  slots.push_back(thread_slot("dynamics", 0, 60s, &asked));
  std::jthread sender([] {
    std::this_thread::sleep_for(50ms);
    ::kill(::getpid(), SIGUSR1);
  });
  const SupervisionResult r = supervise(slots, set, fast(), {});
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  EXPECT_TRUE(r.stopped);
  EXPECT_TRUE(asked);
}

TEST(Supervision, AProcessThatIgnoresTheStopIsKilledAfterTheStopGrace) {
  std::vector<ServiceSlot> slots;
  slots.push_back(thread_slot("estimator", 1, 300ms));  // fails once the process has set its trap
  ServiceSlot stubborn;
  stubborn.name = "dynamics";
  stubborn.runner = std::make_unique<ProcessRunner>(
      std::make_unique<process::ChildProcess>("stubborn", "/bin/sh", std::vector<std::string>{"-c", "trap '' INT; exec sleep 30"}));
  slots.push_back(std::move(stubborn));
  const SupervisionResult r = supervise(slots, stop_signals(), fast(), {});
  EXPECT_EQ(r.exit_codes, (std::vector<int>{1, 128 + SIGKILL}));
}

}  // namespace
}  // namespace qvsim::launch
