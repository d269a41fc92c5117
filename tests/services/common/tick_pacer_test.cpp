// TickPacer: never returns before its deadline (absolute sleep, with and without the busy-wait
// margin), reports the lateness it measured, and sets and restores the calling thread's timer
// slack and scheduling policy, warning instead of failing when a policy is refused. Timing
// quality (how late) is not asserted: it belongs to the machine (docs/performance.md).
#include "common/tick_pacer.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "service_test_support.hpp"

namespace qvsim::services {
namespace {

using Clock = TickPacer::Clock;

int policy_of_this_thread() {
  int policy = -1;
  sched_param param{};
  ::pthread_getschedparam(::pthread_self(), &policy, &param);
  return policy;
}

long timer_slack_ns() { return ::prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0); }

/// Runs f on a thread of its own, so that nothing a failed check leaves behind reaches the others.
template <class F>
void on_own_thread(F f) {
  std::jthread([&f] { f(); }).join();
}

void expect_never_early(double spin_margin_s) {
  const TickPacer pacer({.spin_margin_s = spin_margin_s}, *testing::quiet_logger("pacer"));
  const Clock::time_point t0 = Clock::now();
  for (int k = 1; k <= 200; ++k) {
    const Clock::time_point due = t0 + k * std::chrono::microseconds(500);
    const double late_s = pacer.wait_until(due);
    const Clock::time_point after = Clock::now();
    ASSERT_GE(after, due) << "tick " << k << " returned before its deadline";
    EXPECT_GE(late_s, 0.0);
    EXPECT_LE(late_s, std::chrono::duration<double>(after - due).count()) << "tick " << k;
  }
}

TEST(TickPacer, NeverReturnsBeforeTheDeadlineWithoutASpinMargin) {
  on_own_thread([] { expect_never_early(0.0); });
}

TEST(TickPacer, NeverReturnsBeforeTheDeadlineWithASpinMargin) {
  // A margin wider than the period: every wait is mostly spent spinning.
  on_own_thread([] { expect_never_early(800e-6); });
}

TEST(TickPacer, ADeadlineInThePastReturnsAtOnceWithItsLateness) {
  on_own_thread([] {
    const TickPacer pacer({}, *testing::quiet_logger("pacer"));
    const double late_s = pacer.wait_until(Clock::now() - std::chrono::milliseconds(5));
    EXPECT_GE(late_s, 0.005);
    EXPECT_LT(late_s, 1.0);
  });
}

TEST(TickPacer, SetsTheTimerSlackForItsLifetimeOnly) {
  on_own_thread([] {
    const long before = timer_slack_ns();
    ASSERT_GT(before, 0);
    {
      const TickPacer pacer({.timer_slack_ns = 1}, *testing::quiet_logger("pacer"));
      EXPECT_EQ(timer_slack_ns(), 1);
      EXPECT_EQ(pacer.report().timer_slack_ns, 1u);
      EXPECT_TRUE(pacer.report().refused.empty()) << pacer.report().refused;
    }
    EXPECT_EQ(timer_slack_ns(), before);
  });
}

TEST(TickPacer, FifoIsAppliedAndUndoneOrRefusedWithAReport) {
  on_own_thread([] {
    const int before = policy_of_this_thread();
    ASSERT_NE(before, SCHED_FIFO);
    {
      const TickPacer pacer({.fifo_priority = 1}, *testing::quiet_logger("pacer"));
      // Either way the report says what the thread runs under.
      EXPECT_EQ(policy_of_this_thread() == SCHED_FIFO, pacer.report().fifo);
      EXPECT_EQ(pacer.report().fifo && pacer.report().memory_locked, pacer.report().refused.empty())
          << pacer.report().refused;
    }
    EXPECT_EQ(policy_of_this_thread(), before);
  });
}

TEST(TickPacer, AnImpossiblePriorityIsAWarningNotAFailure) {
  on_own_thread([] {
    const int before = policy_of_this_thread();
    const TickPacer pacer({.fifo_priority = 100}, *testing::quiet_logger("pacer"));  // above SCHED_FIFO's 99
    EXPECT_FALSE(pacer.report().fifo);
    EXPECT_NE(pacer.report().refused.find("SCHED_FIFO 100"), std::string::npos) << pacer.report().refused;
    EXPECT_EQ(policy_of_this_thread(), before);
    EXPECT_GE(pacer.wait_until(Clock::now()), 0.0) << "the pacer still paces";
  });
}

}  // namespace
}  // namespace qvsim::services
