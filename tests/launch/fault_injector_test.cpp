// The fault schedule (launch/fault_injector.hpp) run on a test clock against a sink that records
// what the injector does: which poll (tick) a fault fires at in real time and in lockstep, when
// pauses and network faults end, the order of faults due at once, the topic faults'
// FaultCommands, network faults that cannot apply, and the launcher kinds of qvsim/fault.
#include "launch/fault_injector.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fault_test_support.hpp"

namespace qvsim::launch {
namespace {

using namespace fault_testing;  // NOLINT(google-build-using-namespace): the tests' support
using Lines = std::vector<std::string>;

constexpr double kTick = 0.01;  // the demo's

/// One poll of the launcher that sees truth tick `k`, at wall time `wall_s` after kT0.
void poll(FaultInjector& injector, RecordingSink& sink, std::uint64_t k, double wall_s,
          const std::vector<messages::FaultCommand>& commands = {}, const std::set<std::uint64_t>& holds = {},
          bool run_over = false) {
  sink.run.last_tick = k;
  sink.run.sim_time_s = static_cast<double>(k) * kTick;
  sink.clock = at(wall_s);
  injector.step(sink.clock, sink.run.sim_time_s, run_over, commands, holds, sink);
}

/// The tick of the first poll (one every `every` ticks, at 1× real time) at which `what` happened.
std::optional<std::uint64_t> first_tick_of(const std::string& what, FaultInjector& injector, RecordingSink& sink,
                                           std::uint64_t every, std::uint64_t last) {
  for (std::uint64_t k = 0; k <= last; k += every) {
    poll(injector, sink, k, static_cast<double>(k) * kTick);
    if (!sink.only(what).empty()) {
      return k;
    }
  }
  return std::nullopt;
}

/// The launcher and the dynamics on h1, sensors and estimator on h2, the controller on h3.
Deployment three_hosts() {
  Deployment d;
  d.launcher_host = "h1";
  for (const auto& [service, host] : {std::pair<const char*, const char*>{"dynamics", "h1"},
                                      {"sensors", "h2"}, {"estimator", "h2"}, {"controller", "h3"}}) {
    DeploymentService s;
    s.host = host;
    d.services[service] = s;
  }
  return d;
}

/// `value`: the number the kind reads (restart_after_s, probability, delay_s); `other`: a loss's
/// peer, or a topic fault's topic.
messages::FaultCommand command(messages::FaultKind kind, const std::string& target, std::uint64_t id,
                               double value = 0.0, std::uint64_t duration_ticks = 0, const std::string& other = "") {
  using messages::FaultKind;
  messages::FaultCommand c;
  c.header.source = "operator";
  c.kind = kind;
  c.target = target;
  c.fault_id = id;
  (kind == FaultKind::kill ? c.restart_after_s : kind == FaultKind::delay ? c.delay_s : c.probability) = value;
  c.duration_ticks = duration_ticks;
  (kind == FaultKind::loss ? c.peer : c.topic) = other;
  return c;
}

TEST(FaultInjector, ARealTimeKillAt12_3sFiresAtThePollThatFirstSeesTick1230) {
  const core::SimScenario s = scenario_with("  crash: {type: kill, target: estimator, at_s: 12.3, restart_after_s: 1}\n");
  {  // a poll at every tick: tick 1229 (12.29 s) is too early, 1230 is it
    FaultInjector injector(s, nullptr);
    RecordingSink sink;
    EXPECT_EQ(first_tick_of("kill", injector, sink, 1, 1400), std::optional<std::uint64_t>(1230));
    const FaultRecord& f = injector.faults().at(0);
    EXPECT_FALSE(f.hold_tick);  // real time: no hold
    EXPECT_TRUE(f.injected);
    EXPECT_DOUBLE_EQ(f.injected_sim_s, 12.3);
    EXPECT_NEAR(since_t0(f.injected_at), 12.3, 1e-6);
    // Measured first, then the signal, then the Event.
    ASSERT_EQ(sink.actions.size(), 3u);
    EXPECT_EQ(sink.actions[0], "injected crash");
    EXPECT_EQ(sink.actions[1], "kill estimator");
    EXPECT_EQ(sink.actions[2], "event 100 fault 'crash': kill (SIGKILL) estimator at sim 12.30 s, restart after 1 s");
    for (std::uint64_t k = 1231; k < 1400; ++k) {  // once
      poll(injector, sink, k, static_cast<double>(k) * kTick);
    }
    EXPECT_EQ(sink.kills, std::vector<std::size_t>{0});
  }
  {  // polls every 7 ticks: the first one at or after tick 1230 (1232), with the sim time it saw
    FaultInjector injector(s, nullptr);
    RecordingSink sink;
    EXPECT_EQ(first_tick_of("kill", injector, sink, 7, 1400), std::optional<std::uint64_t>(1232));
    EXPECT_DOUBLE_EQ(injector.faults().at(0).injected_sim_s, 1232 * kTick);
  }
}

TEST(FaultInjector, ALockstepKillWaitsForTheDynamicsHoldAtTheNextTickEverySensorSamplesOn) {
  const std::string kill = "  crash: {type: kill, target: estimator, at_s: 12.3, restart_after_s: 1}\n";
  // The demo's sensors sample every second: the hold is at tick 1300.
  FaultInjector injector(scenario_with(kill, true), nullptr);
  RecordingSink sink;
  ASSERT_EQ(injector.faults().at(0).hold_tick, std::optional<std::uint64_t>(1300));
  for (std::uint64_t k = 1200; k < 1300; ++k) {  // past 12.3 s of sim time, no hold yet: nothing
    poll(injector, sink, k, static_cast<double>(k) * kTick);
  }
  EXPECT_TRUE(sink.actions.empty());
  // The dynamics holds before tick 1300 (the monitor's newest is 1299): injected there, then released.
  poll(injector, sink, 1299, 13.5, {}, {1300});
  EXPECT_EQ(sink.only("kill"), (Lines{"kill estimator"}));
  EXPECT_EQ(sink.actions.back(), "release 1300");
  EXPECT_DOUBLE_EQ(injector.faults().at(0).injected_sim_s, 13.0);  // the hold tick's, not the monitor's
  // A restarted dynamics asks again at the same tick: released, nothing injected twice.
  sink.actions.clear();
  poll(injector, sink, 1299, 15.0, {}, {1300});
  EXPECT_EQ(sink.actions, (Lines{"release 1300"}));

  // Sensors every 0.1 s: the next such tick is 1230 itself; a kill at 12.35 s waits for 1240.
  std::string yaml_faults = kill + "  later: {type: pause, target: sensors, at_s: 12.35, duration_s: 1}\n";
  std::string fast_sensors(demo_scenario_text());
  const core::SimScenario tenth = [&] {
    std::string y = fast_sensors;
    for (int i = 0; i < 2; ++i) {
      replace_once(y, "period_s: 1}", "period_s: 0.1}");
    }
    replace_once(y, "lockstep_timeout_s: 10", "lockstep_timeout_s: 30");
    return core::parse_sim_scenario(y + "faults:\n" + yaml_faults, "tenth.yaml");
  }();
  const FaultInjector fast(tenth, nullptr);
  EXPECT_EQ(fast.faults().at(0).hold_tick, std::optional<std::uint64_t>(1230));
  EXPECT_EQ(fast.faults().at(1).hold_tick, std::optional<std::uint64_t>(1240));
}

TEST(FaultInjector, APauseEndsAtThePollDurationSecondsOfWallClockAfterItsInjection) {
  FaultInjector injector(scenario_with("  stall: {type: pause, target: sensors, at_s: 30, duration_s: 5}\n"), nullptr);
  RecordingSink sink;
  std::optional<double> paused_at;
  std::optional<double> resumed_at;
  for (std::uint64_t k = 2900; k <= 3600; k += 10) {  // a poll every 0.1 s at 1×
    const double wall = static_cast<double>(k) * kTick;
    poll(injector, sink, k, wall);
    if (!paused_at && !sink.only("pause").empty()) {
      paused_at = wall;
    }
    if (!resumed_at && !sink.only("resume").empty()) {
      resumed_at = wall;
    }
    if (paused_at && !resumed_at) {
      EXPECT_TRUE(injector.paused("sensors")) << wall;  // its restart/kill faults wait
    }
  }
  ASSERT_TRUE(paused_at && resumed_at);
  EXPECT_DOUBLE_EQ(*paused_at, 30.0);
  EXPECT_DOUBLE_EQ(*resumed_at, 35.0);
  EXPECT_FALSE(injector.paused("sensors"));
  const FaultRecord& f = injector.faults().at(0);
  ASSERT_TRUE(f.back_at);
  EXPECT_NEAR(since_t0(*f.back_at), 35.0, 1e-6);
  EXPECT_DOUBLE_EQ(f.back_sim_s, 35.0);
  EXPECT_EQ(sink.events.back().first, messages::EventCode::resumed);
  EXPECT_EQ(sink.events.back().second, "sensors resumed (SIGCONT)");
}

TEST(FaultInjector, InLockstepAPauseLastsWallClockWhileSimTimeStandsStill) {
  FaultInjector injector(scenario_with("  stall: {type: pause, target: controller, at_s: 30, duration_s: 5}\n", true),
                         nullptr);
  RecordingSink sink;
  ASSERT_EQ(injector.faults().at(0).hold_tick, std::optional<std::uint64_t>(3000));
  poll(injector, sink, 2999, 7.0, {}, {3000});  // lockstep runs faster than real time
  EXPECT_EQ(sink.only("pause"), (Lines{"pause controller"}));
  for (double wall = 7.1; wall < 11.95; wall += 0.1) {
    poll(injector, sink, 3000, wall);  // the loop stands at tick 3000
  }
  EXPECT_TRUE(sink.only("resume").empty());
  poll(injector, sink, 3000, 12.0);
  EXPECT_EQ(sink.only("resume"), (Lines{"resume controller"}));
}

TEST(FaultInjector, TheEndOfTheRunResumesEveryPauseAndHealsEveryNetworkFaultAtOnce) {
  const Deployment d = three_hosts();
  FaultInjector injector(scenario_with("  stall: {type: pause, target: sensors, at_s: 1, duration_s: 100}\n"
                                       "  cut: {type: partition, target: controller, at_s: 1, duration_s: 100}\n"),
                         &d);
  RecordingSink sink;
  poll(injector, sink, 100, 1.0);
  EXPECT_EQ(sink.only("pause"), (Lines{"pause sensors"}));
  EXPECT_EQ(sink.only("partition"), (Lines{"partition 2 h3"}));
  // The run is over: no new faults (commands and holds are not looked at), everything ends.
  poll(injector, sink, 200, 2.0, {command(messages::FaultKind::kill, "estimator", 9)}, {300}, true);
  EXPECT_EQ(sink.only("resume"), (Lines{"resume sensors"}));
  EXPECT_EQ(sink.only("remove"), (Lines{"remove 2"}));
  EXPECT_TRUE(sink.only("kill").empty());
  EXPECT_TRUE(sink.only("release").empty());
  EXPECT_EQ(injector.faults().size(), 2u);
}

TEST(FaultInjector, SimultaneousFaultsActInScheduleOrder) {
  // Schedule order: by at_s, ties in file order (the loader's stable sort).
  FaultInjector injector(
      scenario_with("  z_stall: {type: pause, target: sensors, at_s: 20, duration_s: 1}\n"
                    "  a_crash: {type: kill, target: estimator, at_s: 20, restart_after_s: 1}\n"
                    "  m_late: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 20, duration_s: 1,"
                    " delay_s: 0.2}\n"
                    "  early: {type: pause, target: controller, at_s: 10, duration_s: 1}\n"),
      nullptr);
  RecordingSink sink;
  std::vector<std::string> names;
  for (const FaultRecord& f : injector.faults()) {
    names.push_back(f.spec.name);
  }
  EXPECT_EQ(names, (Lines{"early", "z_stall", "a_crash", "m_late"}));
  poll(injector, sink, 0, 0.0);  // the run has started: m_late's FaultCommand goes out now
  EXPECT_EQ(sink.only("send"), (Lines{"send 4 delay"}));
  poll(injector, sink, 1990, 19.9);
  sink.actions.clear();
  poll(injector, sink, 2000, 20.0);  // all three due in this poll
  EXPECT_EQ(sink.only("injected"), (Lines{"injected z_stall", "injected a_crash", "injected m_late"}));
  EXPECT_EQ(sink.actions[1], "pause sensors");
  EXPECT_EQ(sink.actions[4], "kill estimator");

  // Within one poll: qvsim/fault commands first (arrival order), then the schedule.
  FaultInjector again(scenario_with("  stall: {type: pause, target: sensors, at_s: 20, duration_s: 1}\n"), nullptr);
  RecordingSink other;
  poll(again, other, 2000, 20.0,
       {command(messages::FaultKind::kill, "controller", 7), command(messages::FaultKind::pause, "estimator", 8, 0, 100)});
  EXPECT_EQ(other.only("injected"), (Lines{"injected runtime-7-kill", "injected runtime-8-pause", "injected stall"}));
}

TEST(FaultInjector, InLockstepAPollServesItsHoldsBeforeTheFaultsDueBySimTime) {
  // A delay due at 19.5 s and a pause held at tick 2000 reach the same poll: the hold comes first.
  FaultInjector injector(
      scenario_with("  late: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 19.5, duration_s: 1,"
                    " delay_s: 0.2}\n"
                    "  stall: {type: pause, target: controller, at_s: 20, duration_s: 1}\n",
                    true),
      nullptr);
  RecordingSink sink;
  poll(injector, sink, 1999, 3.0, {}, {2000});
  EXPECT_EQ(sink.only("injected"), (Lines{"injected stall", "injected late"}));
  EXPECT_EQ(sink.only("release"), (Lines{"release 2000"}));
}

TEST(FaultInjector, ATopicFaultIsSentOnceTheRunHasStartedWithItsWindowInTicks) {
  FaultInjector injector(
      scenario_with("  late: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 12.3, duration_s: 2,"
                    " delay_s: 0.2}\n"
                    "  holes: {type: drop, target: controller, topic: qvsim/command, at_s: 0, duration_s: 0.5,"
                    " probability: 0.25}\n"),
      nullptr);
  RecordingSink sink;
  // Not before the first truth tick, nor before the services' listeners are matched.
  sink.clock = at(0.0);
  injector.step(sink.clock, 0.0, false, {}, {}, sink);
  sink.matched = false;
  poll(injector, sink, 0, 0.1);
  EXPECT_TRUE(sink.sent.empty());
  sink.matched = true;
  poll(injector, sink, 3, 0.2);
  ASSERT_EQ(sink.sent.size(), 2u);
  const messages::FaultCommand& holes = sink.sent[0];  // schedule order: at_s 0 first
  EXPECT_EQ(holes.kind, messages::FaultKind::drop);
  EXPECT_EQ(holes.fault_id, 1u);
  EXPECT_EQ(holes.start_tick, 1u);  // tick 0 has passed: "0" would mean "from the next sample"
  EXPECT_EQ(holes.duration_ticks, 50u);
  EXPECT_DOUBLE_EQ(holes.probability, 0.25);
  EXPECT_DOUBLE_EQ(holes.delay_s, 0.0);
  const messages::FaultCommand& late = sink.sent[1];
  EXPECT_EQ(late.kind, messages::FaultKind::delay);
  EXPECT_EQ(late.fault_id, 2u);
  EXPECT_EQ(late.target, "sensors");
  EXPECT_EQ(late.topic, "qvsim/measurement/vector");
  EXPECT_EQ(late.start_tick, 1230u);
  EXPECT_EQ(late.duration_ticks, 200u);  // [1230, 1430): 2 s of sim time
  EXPECT_DOUBLE_EQ(late.delay_s, 0.2);
  EXPECT_DOUBLE_EQ(late.probability, 0.0);
  EXPECT_EQ(late.header.tick, 3u);  // stamped with the run's newest tick
  EXPECT_TRUE(injector.faults()[1].armed);
  // The shim applies it by tick; the launcher's own "injected" comes when the sim time gets there.
  EXPECT_FALSE(injector.faults()[1].injected);
  for (std::uint64_t k = 10; k <= 1240; k += 10) {
    poll(injector, sink, k, static_cast<double>(k) * kTick);
  }
  EXPECT_EQ(sink.sent.size(), 2u);  // sent once
  EXPECT_TRUE(injector.faults()[1].injected);
  EXPECT_DOUBLE_EQ(injector.faults()[1].injected_sim_s, 12.3);

  // A FaultCommand that could not be published is sent again at the next poll.
  FaultInjector resending(scenario_with("  late: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 5,"
                                    " duration_s: 2, delay_s: 0.2}\n"),
                      nullptr);
  RecordingSink failing;
  failing.send_ok = false;
  poll(resending, failing, 1, 0.0);
  EXPECT_FALSE(resending.faults()[0].armed);
  failing.send_ok = true;
  poll(resending, failing, 11, 0.1);
  EXPECT_EQ(failing.sent.size(), 2u);
  EXPECT_TRUE(resending.faults()[0].armed);
}

TEST(FaultInjector, NetworkFaultsApplyBetweenTheHostsAndHealAfterTheirDuration) {
  const Deployment d = three_hosts();
  const core::SimScenario s =
      scenario_with("  wan: {type: loss, target: controller, peer: dynamics, at_s: 5, duration_s: 6, percent: 30}\n"
                    "  shared: {type: loss, target: sensors, peer: estimator, at_s: 6, duration_s: 1, percent: 10}\n"
                    "  self: {type: partition, target: dynamics, at_s: 6, duration_s: 1}\n"
                    "  broken: {type: partition, target: controller, at_s: 7, duration_s: 1}\n");
  FaultInjector injector(s, &d);
  RecordingSink sink;
  sink.failing_rules = {4};
  sink.dropped[1] = 398;
  for (std::uint64_t k = 0; k <= 1200; k += 10) {
    poll(injector, sink, k, static_cast<double>(k) * kTick);
  }
  EXPECT_EQ(sink.only("loss"), (Lines{"loss 1 h3 h1 0.3"}));  // id: the fault's index + 1
  EXPECT_TRUE(sink.only("partition").empty());
  const auto& f = injector.faults();
  EXPECT_NEAR(since_t0(f[0].injected_at), 5.0, 1e-6);
  ASSERT_TRUE(f[0].back_at);
  EXPECT_NEAR(since_t0(*f[0].back_at), 11.0, 1e-6);  // 6 s of wall clock after the rules went in
  EXPECT_EQ(f[0].dropped_packets, 398);
  EXPECT_EQ(f[1].skipped, "sensors and estimator share host h2");
  EXPECT_EQ(f[2].skipped, "h1 is the launcher's host (the launcher would be cut off from the run)");
  EXPECT_EQ(f[3].skipped, "nft: no such namespace");
  EXPECT_EQ(sink.only("remove"), (Lines{"remove 4", "remove 1"}));  // the failed one's leftovers, the heal
  EXPECT_EQ(sink.only("event 107"), (Lines{"event 107 fault 'wan': loss removed after 6.00 s (398 packets dropped)"}));

  // Without a deployment every network fault is skipped, with the reason.
  FaultInjector loopback(s, nullptr);
  RecordingSink local;
  poll(loopback, local, 800, 8.0);
  for (const FaultRecord& r : loopback.faults()) {
    EXPECT_EQ(r.skipped,
              "no --deployment (network faults need emulated hosts: qvsim hosts up 3, qvsim run --deployment FILE)");
  }
  EXPECT_EQ(local.only("event 106").size(), 4u);
}

TEST(FaultInjector, EveryEventIsStampedWithTheInstantOfTheStepItReports) {
  // Each SIGKILL, SIGSTOP/SIGCONT and nft call takes 40 ms (a loaded machine): the Events still
  // carry the times the fault's figures use, so that a recording's figures are the summary's.
  const Deployment d = three_hosts();
  FaultInjector injector(scenario_with("  stall: {type: pause, target: sensors, at_s: 2, duration_s: 1}\n"
                                       "  wan: {type: loss, target: controller, peer: dynamics, at_s: 4, duration_s: 2, "
                                       "percent: 30}\n"
                                       "  crash: {type: kill, target: estimator, at_s: 7, restart_after_s: 1}\n"),
                         &d);
  RecordingSink sink;
  sink.action_time = std::chrono::milliseconds(40);
  for (std::uint64_t k = 0; k <= 800; k += 10) {
    poll(injector, sink, k, static_cast<double>(k) * kTick);
  }
  const auto& f = injector.faults();
  ASSERT_TRUE(f[0].back_at && f[1].back_at);
  const auto stamp_of = [&](messages::EventCode code, const std::string& text) {
    for (std::size_t i = 0; i < sink.events.size(); ++i) {
      if (sink.events[i].first == code && sink.events[i].second.find(text) != std::string::npos) {
        return std::optional(sink.event_stamps[i]);
      }
    }
    return std::optional<Clock::time_point>();
  };
  EXPECT_EQ(stamp_of(messages::EventCode::injected, "'stall'"), f[0].injected_at);
  EXPECT_EQ(stamp_of(messages::EventCode::resumed, "sensors resumed"), f[0].back_at);
  EXPECT_EQ(stamp_of(messages::EventCode::injected, "'wan'"), f[1].injected_at);
  EXPECT_EQ(stamp_of(messages::EventCode::healed, "'wan'"), f[1].back_at);
  // The loss starts once its rules are in: one nft call (40 ms) after the poll that injected it.
  EXPECT_NEAR(since_t0(f[1].injected_at), 4.04, 1e-9);
  // A pause and a kill start once their signal is sent (a sample published before it is of before).
  EXPECT_NEAR(since_t0(f[0].injected_at), 2.04, 1e-9);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(stamp_of(messages::EventCode::injected, "'crash'"), f[2].injected_at);
  EXPECT_NEAR(since_t0(f[2].injected_at), 7.04, 1e-9);
}

TEST(FaultInjector, AClearEndsAPauseAtTheNextPollAndHealsANetworkFaultAtOnce) {
  const Deployment d = three_hosts();
  FaultInjector injector(scenario_with(""), &d);
  RecordingSink sink;
  // Runtime faults: a pause until cleared (0 ticks) and a partition for 500 ticks (5 s of wall clock).
  poll(injector, sink, 100, 1.0,
       {command(messages::FaultKind::pause, "sensors", 8), command(messages::FaultKind::partition, "controller", 9, 0, 500)});
  EXPECT_EQ(sink.only("pause"), (Lines{"pause sensors"}));
  EXPECT_EQ(sink.only("partition"), (Lines{"partition 2 h3"}));
  for (int wall = 2; wall < 20; ++wall) {
    poll(injector, sink, 100, wall);
  }
  EXPECT_TRUE(sink.only("resume").empty());  // until cleared
  EXPECT_EQ(injector.faults()[1].injected_at, at(1.0));
  ASSERT_TRUE(injector.faults()[1].back_at);
  EXPECT_EQ(*injector.faults()[1].back_at, at(6.0));  // healed at the first poll from then on  // 500 ticks × 0.01 s of wall clock
  // clear 0 at '*': every fault. The poll takes a millisecond; the SIGCONT goes at the next one.
  sink.clock = at(20.001);
  injector.step(at(20.0), 1.0, false, {command(messages::FaultKind::clear, "*", 0)}, {}, sink);
  EXPECT_TRUE(sink.only("resume").empty());
  poll(injector, sink, 100, 20.1);
  EXPECT_EQ(sink.only("resume"), (Lines{"resume sensors"}));

  // A clear of one fault by id leaves the others alone; a clear heals a network fault at once.
  FaultInjector two(scenario_with(""), &d);
  RecordingSink s2;
  poll(two, s2, 100, 1.0,
       {command(messages::FaultKind::partition, "controller", 3), command(messages::FaultKind::pause, "estimator", 4)});
  poll(two, s2, 100, 2.0, {command(messages::FaultKind::clear, "*", 3)});
  EXPECT_EQ(s2.only("remove"), (Lines{"remove 1"}));
  poll(two, s2, 100, 3.0);
  EXPECT_TRUE(s2.only("resume").empty());
  EXPECT_TRUE(two.paused("estimator"));
}

TEST(FaultInjector, RuntimeCommandsBecomeFaultsOfTheRunOrAreRefused) {
  const auto kill = FaultInjector::runtime_fault(command(messages::FaultKind::kill, "estimator", 5, 2.0), 42.0, kTick);
  ASSERT_TRUE(kill);
  EXPECT_EQ(kill->spec.name, "runtime-5-kill");
  EXPECT_EQ(kill->spec.type, messages::FaultKind::kill);
  EXPECT_EQ(kill->spec.restart_after_s, std::optional<double>(2.0));
  EXPECT_DOUBLE_EQ(kill->spec.at_s, 42.0);
  EXPECT_TRUE(kill->runtime);
  EXPECT_FALSE(kill->hold_tick);
  // restart_after_s 0: the restart policy decides.
  EXPECT_FALSE(FaultInjector::runtime_fault(command(messages::FaultKind::kill, "estimator", 5), 0, kTick)->spec.restart_after_s);
  const auto pause = FaultInjector::runtime_fault(command(messages::FaultKind::pause, "sensors", 6, 0, 300), 0, kTick);
  EXPECT_DOUBLE_EQ(pause->spec.duration_s, 3.0);  // ticks × tick_s, of wall clock
  const auto loss =
      FaultInjector::runtime_fault(command(messages::FaultKind::loss, "controller", 7, 0.3, 600, "dynamics"), 0, kTick);
  EXPECT_EQ(loss->spec.peer, "dynamics");
  EXPECT_DOUBLE_EQ(loss->spec.probability, 0.3);
  EXPECT_DOUBLE_EQ(loss->spec.duration_s, 6.0);
  // Refused: not a service ('*' is for the services' shims and for clear), a loss to itself,
  // a topic kind (the services apply those).
  EXPECT_FALSE(FaultInjector::runtime_fault(command(messages::FaultKind::kill, "*", 1), 0, kTick));
  EXPECT_FALSE(FaultInjector::runtime_fault(command(messages::FaultKind::loss, "sensors", 1, 0.1, 1, "sensors"), 0, kTick));
  EXPECT_FALSE(FaultInjector::runtime_fault(command(messages::FaultKind::loss, "sensors", 1, 0.1, 1, "recorder"), 0, kTick));
  EXPECT_FALSE(FaultInjector::runtime_fault(command(messages::FaultKind::drop, "sensors", 1, 0.1, 1, "qvsim/status"), 0, kTick));

  FaultInjector injector(scenario_with(""), nullptr);
  RecordingSink sink;
  poll(injector, sink, 500, 5.0, {command(messages::FaultKind::kill, "*", 11)});
  EXPECT_TRUE(injector.faults().empty());
  EXPECT_EQ(sink.only("event 106"),
            (Lines{"event 106 qvsim/fault 11: kill for '*'/'' refused (target and peer must be services)"}));
  poll(injector, sink, 510, 5.1, {command(messages::FaultKind::kill, "estimator", 12, 1.5)});
  ASSERT_EQ(injector.faults().size(), 1u);
  EXPECT_DOUBLE_EQ(injector.faults()[0].injected_sim_s, 5.1);
  EXPECT_EQ(injector.faults()[0].fault_id, 12u);
  EXPECT_EQ(sink.kills, std::vector<std::size_t>{0});
}

TEST(FaultInjector, AKillOrPauseOfAServiceThatIsNotRunningIsSkippedAndItsServiceLost) {
  FaultInjector injector(scenario_with("  crash: {type: kill, target: estimator, at_s: 1, restart_after_s: 1}\n"
                                       "  stall: {type: pause, target: sensors, at_s: 1, duration_s: 1}\n"),
                         nullptr);
  RecordingSink sink;
  sink.stopped = {"estimator", "sensors"};
  poll(injector, sink, 100, 1.0);
  EXPECT_TRUE(sink.only("kill").empty());
  EXPECT_TRUE(sink.only("pause").empty());
  EXPECT_EQ(sink.only("event 100"), (Lines{"event 100 fault 'crash': kill estimator skipped: not running",
                                                  "event 100 fault 'stall': pause sensors skipped: not running"}));
  EXPECT_TRUE(injector.faults()[0].lost);
  EXPECT_TRUE(injector.faults()[1].lost);
  EXPECT_FALSE(injector.paused("sensors"));
}

}  // namespace
}  // namespace qvsim::launch
