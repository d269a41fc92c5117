// The restart policy (launch/restart_policy.hpp) without processes: the backoff sequence and its
// bound, max_restarts, what a crash and what a fault's kill lead to under `restart: on_failure`
// and `never`, when restarts come due, and the flags of a new process in real time and lockstep.
#include "launch/restart_policy.hpp"

#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "core/sim_scenario.hpp"
#include "fault_test_support.hpp"
#include "launch/fault_injector.hpp"

namespace qvsim::launch {
namespace {

using Clock = RestartPolicy::Clock;
using Action = RestartDecision::Action;
using std::chrono::milliseconds;

const Clock::time_point t0 = Clock::time_point{} + std::chrono::hours(1);

core::SupervisionConfig on_failure(std::uint32_t max_restarts = 3, double backoff_s = 0.5, double backoff_max_s = 8.0) {
  core::SupervisionConfig c;
  c.restart_on_failure = true;
  c.max_restarts = max_restarts;
  c.backoff_s = backoff_s;
  c.backoff_max_s = backoff_max_s;
  return c;
}

core::SupervisionConfig never() { return core::SupervisionConfig{}; }  // the scenario's default

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

TEST(RestartPolicy, BackoffDoublesWithEveryRestartUpToItsBound) {
  const RestartPolicy p(on_failure(10, 0.5, 8.0));
  const double expected[] = {0.5, 1.0, 2.0, 4.0, 8.0, 8.0, 8.0};
  for (std::uint32_t n = 0; n < std::size(expected); ++n) {
    EXPECT_DOUBLE_EQ(p.backoff_s(n), expected[n]) << "after " << n << " restarts";
  }
  // A bound below the first step caps that too.
  EXPECT_DOUBLE_EQ(RestartPolicy(on_failure(3, 2.0, 1.5)).backoff_s(0), 1.5);
}

TEST(RestartPolicy, ACrashIsRestartedAfterTheBackoffUntilMaxRestartsThenGivenUp) {
  RestartPolicy p(on_failure(3, 0.5, 8.0));
  Clock::time_point now = t0;
  const double delays[] = {0.5, 1.0, 2.0};
  for (std::uint32_t restarts = 0; restarts < 3; ++restarts) {
    const RestartDecision d = p.on_exit("estimator", restarts, 1, false, now);
    ASSERT_EQ(d.action, Action::restart) << "restart " << restarts + 1;
    EXPECT_TRUE(d.handled());
    EXPECT_FALSE(d.fault);  // a crash, no fault's doing
    EXPECT_DOUBLE_EQ(d.delay_s, delays[restarts]);
    EXPECT_NEAR(seconds(d.due - now), delays[restarts], 1e-9);
    EXPECT_TRUE(p.pending("estimator"));
    EXPECT_FALSE(p.pending("sensors"));
    // Not a moment early, and exactly once.
    EXPECT_TRUE(p.take_due(d.due - milliseconds(1), false).empty());
    const auto due = p.take_due(d.due, false);
    ASSERT_EQ(due.size(), 1u);
    EXPECT_EQ(due[0].service, "estimator");
    EXPECT_FALSE(due[0].fault);
    EXPECT_FALSE(p.pending("estimator"));
    EXPECT_TRUE(p.take_due(d.due + std::chrono::hours(1), false).empty());
    now = d.due + std::chrono::seconds(5);  // the new process runs a while, then crashes again
  }
  const RestartDecision last = p.on_exit("estimator", 3, 1, false, now);
  EXPECT_EQ(last.action, Action::give_up);
  EXPECT_FALSE(last.handled());
  EXPECT_FALSE(p.pending("estimator"));
}

TEST(RestartPolicy, ZeroMaxRestartsGivesUpAtTheFirstCrash) {
  RestartPolicy p(on_failure(0));
  EXPECT_EQ(p.on_exit("controller", 0, 1, false, t0).action, Action::give_up);
}

TEST(RestartPolicy, TheEndOfARunAndAnExitWithRestartNeverAreFinal) {
  RestartPolicy restarting(on_failure());
  // Code 0 is the end of the service's run; once the run is over any code is.
  EXPECT_EQ(restarting.on_exit("sensors", 0, 0, false, t0).action, Action::exit);
  EXPECT_EQ(restarting.on_exit("sensors", 0, 1, true, t0).action, Action::exit);
  EXPECT_FALSE(restarting.pending("sensors"));
  // restart: never (the default): a crash is final, the launcher stops the run.
  RestartPolicy p(never());
  const RestartDecision d = p.on_exit("estimator", 0, 137, false, t0);
  EXPECT_EQ(d.action, Action::exit);
  EXPECT_FALSE(d.handled());
  EXPECT_FALSE(p.pending("estimator"));
}

TEST(RestartPolicy, AScheduledKillWithRestartAfterIsRestartedThatLongAfterTheKillWhateverThePolicy) {
  for (const core::SupervisionConfig& config : {never(), on_failure(0)}) {
    RestartPolicy p(config);
    p.expect_kill("estimator", 4, 2.0, t0);
    // The exit is reaped 30 ms after the SIGKILL; the 2 s count from the kill.
    const Clock::time_point reaped = t0 + milliseconds(30);
    const RestartDecision d = p.on_exit("estimator", 0, 137, false, reaped);
    ASSERT_EQ(d.action, Action::restart);
    EXPECT_TRUE(d.handled());
    ASSERT_TRUE(d.fault);
    EXPECT_EQ(*d.fault, 4u);
    EXPECT_NEAR(seconds(d.due - t0), 2.0, 1e-9);
    EXPECT_NEAR(d.delay_s, 1.97, 1e-9);
    EXPECT_TRUE(p.take_due(t0 + milliseconds(1999), false).empty());
    const auto due = p.take_due(t0 + milliseconds(2000), false);
    ASSERT_EQ(due.size(), 1u);
    EXPECT_EQ(due[0].service, "estimator");
    EXPECT_EQ(due[0].fault, std::optional<std::size_t>(4));
  }
}

TEST(RestartPolicy, AKillWithoutRestartAfterFollowsThePolicyOrLeavesTheServiceDown) {
  {  // on_failure: the backoff, counted from the exit, as for a crash
    RestartPolicy p(on_failure(3, 0.5, 8.0));
    p.expect_kill("sensors", 0, std::nullopt, t0);
    const RestartDecision d = p.on_exit("sensors", 2, 137, false, t0 + milliseconds(10));
    ASSERT_EQ(d.action, Action::restart);
    EXPECT_DOUBLE_EQ(d.delay_s, 2.0);
    EXPECT_NEAR(seconds(d.due - t0), 2.01, 1e-9);
    EXPECT_EQ(d.fault, std::optional<std::size_t>(0));
  }
  {  // on_failure with every restart used: no failure, the run goes on without the service
    RestartPolicy p(on_failure(3));
    p.expect_kill("sensors", 1, std::nullopt, t0);
    const RestartDecision d = p.on_exit("sensors", 3, 137, false, t0);
    EXPECT_EQ(d.action, Action::stay_down);
    EXPECT_TRUE(d.handled());
    EXPECT_EQ(d.fault, std::optional<std::size_t>(1));
    EXPECT_FALSE(p.pending("sensors"));
  }
  {  // never: the same, where a crash would stop the run
    RestartPolicy p(never());
    p.expect_kill("controller", 2, std::nullopt, t0);
    EXPECT_EQ(p.on_exit("controller", 0, 137, false, t0).action, Action::stay_down);
    EXPECT_EQ(p.on_exit("controller", 0, 137, false, t0).action, Action::exit);  // the next exit is a crash
  }
}

TEST(RestartPolicy, AKillWhoseExitComesOnceTheRunIsOverNeedsNothing) {
  RestartPolicy p(on_failure());
  p.expect_kill("estimator", 3, 1.0, t0);
  const RestartDecision d = p.on_exit("estimator", 0, 137, true, t0);
  EXPECT_EQ(d.action, Action::run_over);
  EXPECT_TRUE(d.handled());
  EXPECT_EQ(d.fault, std::optional<std::size_t>(3));
  EXPECT_FALSE(p.pending("estimator"));
}

TEST(RestartPolicy, ExpectedKillsAreTakenByTheirServiceInKillOrder) {
  RestartPolicy p(never());
  p.expect_kill("estimator", 0, 1.0, t0);
  p.expect_kill("sensors", 1, 2.0, t0);
  p.expect_kill("estimator", 2, 3.0, t0 + std::chrono::seconds(10));
  // The sensors' exit is theirs, not the estimator's first kill.
  EXPECT_EQ(p.on_exit("sensors", 0, 137, false, t0).fault, std::optional<std::size_t>(1));
  const RestartDecision first = p.on_exit("estimator", 0, 137, false, t0);
  EXPECT_EQ(first.fault, std::optional<std::size_t>(0));
  EXPECT_NEAR(seconds(first.due - t0), 1.0, 1e-9);
  const RestartDecision second = p.on_exit("estimator", 1, 137, false, t0 + std::chrono::seconds(10));
  EXPECT_EQ(second.fault, std::optional<std::size_t>(2));
  EXPECT_NEAR(seconds(second.due - t0), 13.0, 1e-9);
}

TEST(RestartPolicy, RestartsComeDueInTheOrderDecidedAndNoneOnceTheRunIsOver) {
  RestartPolicy p(on_failure(3, 1.0, 8.0));
  p.on_exit("estimator", 0, 1, false, t0);                      // due t0 + 1 s
  p.on_exit("controller", 1, 1, false, t0 - milliseconds(500));  // due t0 + 1.5 s
  p.on_exit("sensors", 0, 1, false, t0 + milliseconds(100));     // due t0 + 1.1 s
  const auto due = p.take_due(t0 + std::chrono::seconds(2), false);
  ASSERT_EQ(due.size(), 3u);
  EXPECT_EQ(due[0].service, "estimator");
  EXPECT_EQ(due[1].service, "controller");
  EXPECT_EQ(due[2].service, "sensors");

  p.on_exit("estimator", 1, 1, false, t0);
  EXPECT_TRUE(p.pending("estimator"));
  EXPECT_TRUE(p.take_due(t0 + std::chrono::hours(1), true).empty());  // the run is over: dropped
  EXPECT_FALSE(p.pending("estimator"));
}

TEST(RestartPolicy, TheDynamicsResumesFromItsCheckpointAndLockstepKillsRejoinAtTheirHoldTick) {
  // A crash, or a real-time fault: no hold tick.
  EXPECT_TRUE(RestartPolicy::restart_args("dynamics", std::nullopt).resume);
  EXPECT_FALSE(RestartPolicy::restart_args("dynamics", std::nullopt).rejoin_tick);
  EXPECT_FALSE(RestartPolicy::restart_args("estimator", std::nullopt).resume);
  EXPECT_FALSE(RestartPolicy::restart_args("estimator", std::nullopt).rejoin_tick);
  // A lockstep kill: the others rejoin where the loop holds; the dynamics resumes from the
  // checkpoint of that tick instead.
  EXPECT_EQ(RestartPolicy::restart_args("estimator", 1300).rejoin_tick, std::optional<std::uint64_t>(1300));
  EXPECT_FALSE(RestartPolicy::restart_args("estimator", 1300).resume);
  EXPECT_TRUE(RestartPolicy::restart_args("dynamics", 1300).resume);
  EXPECT_FALSE(RestartPolicy::restart_args("dynamics", 1300).rejoin_tick);
}

TEST(RestartPolicy, OnlyLockstepKillsHaveAHoldTickToRejoinAt) {
  // The hold tick comes from the schedule (core::lockstep_fault_tick): the demo's sensors sample
  // every second, so a kill at 12.3 s holds the loop at tick 1300; in real time there is none.
  const std::string crash = "  crash: {type: kill, target: estimator, at_s: 12.3, restart_after_s: 1}\n";
  const FaultInjector in_lockstep(fault_testing::scenario_with(crash, true), nullptr);
  ASSERT_EQ(in_lockstep.faults().size(), 1u);
  EXPECT_EQ(RestartPolicy::restart_args("estimator", in_lockstep.faults()[0].hold_tick).rejoin_tick,
            std::optional<std::uint64_t>(1300));
  const FaultInjector in_real_time(fault_testing::scenario_with(crash, false), nullptr);
  ASSERT_EQ(in_real_time.faults().size(), 1u);
  EXPECT_FALSE(RestartPolicy::restart_args("estimator", in_real_time.faults()[0].hold_tick).rejoin_tick);
}

}  // namespace
}  // namespace qvsim::launch
