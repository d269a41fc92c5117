// report::fault_recoveries on synthetic recordings whose every figure is known in closed form
// (times in whole ms from wall_start; the recorder receives each sample 1 ms after its publication
// unless said otherwise):
//
// Real time (1×, tick 10 ms): dynamics truth every tick k, published at k·10 ms; estimates every
// 10 ticks at k·10 + 2 ms, 0.5° off the truth (3° for ticks 520..580; tick 590's stamped with sim
// time 5.0, as the estimator stamps estimates between measurements); commands every 10 ticks at
// k·10 + 3 ms, controller status every 100 ticks at k·10 + 4 ms.
//   estimator_crash  kill, injected at 3005 ms (sim 3.0), "estimator restarted" at 5005 ms (sim
//                    5.0): no estimate published in [3005, 5200); the launcher said "recovered" at
//                    6000 ms;
//   cut              partition of the controller's host from 8005 ms (sim 8.0) to its heal at
//                    16005 ms (sim 16.0): the controller's samples published meanwhile are lost;
//   late             a kill skipped ("kill sensors skipped: not running");
//   lossy            a topic fault (drop on sensors qvsim/measurement/vector).
// Lockstep (tick 10 ms, 1 ms of wall clock a tick): the loop holds at tick 2000 (truth up to 1999
// at k ms), dynamics_crash kills the dynamics at 2100 ms, "dynamics restarted" at 3100 ms; the new
// process resumes from its checkpoint at tick 1900 and publishes tick k at (k − 1900) + 3300 ms
// (again 1 ms a tick); dynamics status every 100 ticks, 0.5 ms after the truth of its tick;
// estimates of every 10th tick not yet estimated 0.5 ms after its truth, received 0.2 ms later.
#include "report/fault_recovery.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>

#include <gtest/gtest.h>

#include "../launch/fault_test_support.hpp"
#include "../support/report_recordings.hpp"
#include "launch/deployment.hpp"
#include "launch/fault_injector.hpp"
#include "messages/event_codes.hpp"

namespace {

using namespace qvsim;
using report_test::detail::Out;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kWall0 = 1'700'000'000'000'000'000;
constexpr double kTick = 0.01;

/// Messages collected with their receipt time and written in receipt order, as the recorder does.
class Builder final {
 public:
  template <class T>
  void put(T sample, std::int64_t publish_ns, std::int64_t log_ns) {
    sample.header.wall_time_ns = kWall0 + publish_ns;
    sample.header.seq = ++seq_[sample.header.source];
    queue_.push_back({log_ns, [sample, log_ns](Out& out) { out.put(sample, static_cast<std::uint64_t>(kWall0 + log_ns)); }});
  }
  void write(const std::filesystem::path& path) {
    std::stable_sort(queue_.begin(), queue_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    Out out(path);
    for (const auto& [log, put] : queue_) {
      put(out);
    }
    out.writer().close();
  }
  /// A new process of `source`: its seq starts again.
  void restart(const std::string& source) { seq_[source] = 0; }

 private:
  std::vector<std::pair<std::int64_t, std::function<void(Out&)>>> queue_;
  std::map<std::string, std::uint64_t> seq_;
};

messages::Header header(std::uint64_t tick, const char* source) {
  messages::Header h;
  h.tick = tick;
  h.sim_time_s = static_cast<double>(tick) * kTick;
  h.source = source;
  return h;
}

Eigen::Quaterniond truth_q(std::uint64_t tick) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * static_cast<double>(tick) * kTick, Eigen::Vector3d::UnitZ()));
}

messages::TruthState truth(std::uint64_t tick) {
  messages::TruthState x;
  x.header = header(tick, "dynamics");
  x.q_BN = truth_q(tick);
  x.omega_BN_B = Eigen::Vector3d(0.0, 0.0, 0.1);
  x.h_wheels_B = Eigen::Vector3d::Zero();
  x.energy_J = 0.04;
  x.H_N = Eigen::Vector3d(0.0, 0.0, 0.8);
  return x;
}

messages::AttitudeEstimate estimate(std::uint64_t tick, double error_deg) {
  messages::AttitudeEstimate e;
  e.header = header(tick, "estimator");
  e.q_BN = Eigen::Quaterniond(Eigen::AngleAxisd(error_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitX())) *
           truth_q(tick);
  e.omega_BN_B = Eigen::Vector3d(0.0, 0.0, 0.1);
  e.covariance = Eigen::MatrixXd::Identity(6, 6) * 1e-6;
  return e;
}

messages::ActuatorCommand command(std::uint64_t tick) {
  messages::ActuatorCommand c;
  c.header = header(tick, "controller");
  c.apply_tick = tick + 1;
  c.torque_B = Eigen::Vector3d::Zero();
  c.wheel_torques = Eigen::Vector3d::Zero();
  return c;
}

messages::ServiceStatus status(std::uint64_t tick, const char* source) {
  messages::ServiceStatus s;
  s.header = header(tick, source);
  s.mode = messages::ServiceMode::running;
  s.ticks = tick;
  return s;
}

messages::Event launcher_event(std::uint64_t tick, messages::EventCode code, const std::string& text) {
  messages::Event e;
  e.header = header(tick, "launcher");
  e.kind = code == messages::EventCode::injected ? messages::EventKind::fault : messages::EventKind::resumed;
  e.code = messages::code_value(code);
  e.text = text;
  return e;
}

void put_event(Builder& b, std::uint64_t tick, messages::EventCode code, const std::string& text, std::int64_t at_ms) {
  b.put(launcher_event(tick, code, text), at_ms * kMs, at_ms * kMs + kMs);
}

report::Recording real_time_recording(const report_test::TempDir& dir) {
  Builder b;
  const auto cut = [](std::int64_t publish_ns) { return publish_ns >= 8005 * kMs && publish_ns < 16005 * kMs; };
  for (std::uint64_t k = 0; k <= 2000; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * 10 * kMs;
    b.put(truth(k), t, t + kMs);
    if (k % 10 == 0) {
      if (k == 520) {
        b.restart("estimator");
      }
      if (t + 2 * kMs < 3005 * kMs || t + 2 * kMs >= 5200 * kMs) {
        messages::AttitudeEstimate e = estimate(k, k >= 520 && k <= 580 ? 3.0 : 0.5);
        if (k == 590) {
          e.header.sim_time_s = 5.0;  // stamped with an earlier measurement's time: its tick counts
        }
        b.put(e, t + 2 * kMs, t + 3 * kMs);
      }
      if (!cut(t + 3 * kMs)) {
        b.put(command(k), t + 3 * kMs, t + 4 * kMs);
      }
    }
    if (k % 100 == 0 && !cut(t + 4 * kMs)) {
      b.put(status(k, "controller"), t + 4 * kMs, t + 5 * kMs);
    }
  }
  put_event(b, 300, messages::EventCode::injected,
            "fault 'estimator_crash': kill (SIGKILL) estimator at sim 3.00 s, restart after 2 s", 3005);
  put_event(b, 500, messages::EventCode::restarted, "estimator restarted (restart 1)", 5005);
  put_event(b, 600, messages::EventCode::recovered, "fault 'estimator_crash': recovered 2.995 s after the injection",
            6000);
  put_event(b, 800, messages::EventCode::injected,
            "fault 'cut': partition of host qvsim-h3 (controller) at sim 8.00 s for 8 s", 8005);
  put_event(b, 1600, messages::EventCode::healed, "fault 'cut': partition removed after 8.00 s (12 packets dropped)",
            16005);
  put_event(b, 1700, messages::EventCode::injected, "fault 'late': kill sensors skipped: not running", 17006);
  put_event(b, 1800, messages::EventCode::injected,
            "fault 'lossy': drop on sensors qvsim/measurement/vector from sim 18.00 s for 1 s of sim time (p = 0.5; "
            "applied by sensors's shim by sample tick)",
            18006);
  b.write(dir / "real_time.mcap");
  return report::load_recording(dir / "real_time.mcap", mcap::ReadMode::strict);
}

const report::FaultRecovery& named(const std::vector<report::FaultRecovery>& all, const std::string& name) {
  const auto it = std::find_if(all.begin(), all.end(), [&](const auto& f) { return f.name == name; });
  if (it == all.end()) {
    throw std::runtime_error("no fault " + name);
  }
  return *it;
}

const report::StreamOutage& stream(const report::FaultRecovery& f, const std::string& topic) {
  const auto it = std::find_if(f.streams.begin(), f.streams.end(), [&](const auto& s) { return s.topic == topic; });
  if (it == f.streams.end()) {
    throw std::runtime_error(f.name + " has no stream " + topic);
  }
  return *it;
}

std::uint64_t log_ns(double ms) { return static_cast<std::uint64_t>(kWall0 + static_cast<std::int64_t>(ms * 1e6)); }

TEST(FaultRecovery, AKilledEstimatorsOutageAndRecoveryFromItsSamples) {
  const report_test::TempDir dir;
  const std::vector<report::FaultRecovery> all = report::fault_recoveries(real_time_recording(dir));
  ASSERT_EQ(all.size(), 4u);
  const report::FaultRecovery& f = named(all, "estimator_crash");
  EXPECT_EQ(f.kind, "kill");
  EXPECT_EQ(f.target, "estimator");
  EXPECT_EQ(f.skipped, "");
  EXPECT_EQ(f.injected_tick, 300u);
  EXPECT_DOUBLE_EQ(f.injected_sim_s, 3.0);
  EXPECT_EQ(f.injected_ns, log_ns(3005));
  ASSERT_EQ(f.streams.size(), 1u) << "the estimator's only periodic stream";
  const report::StreamOutage& e = stream(f, "qvsim/estimate");
  // Last published before the kill: tick 300 at 3002 ms, received 3003; first after: tick 520.
  EXPECT_EQ(e.last_before.tick, 300u);
  EXPECT_EQ(e.last_before.log_time_ns, log_ns(3003));
  ASSERT_TRUE(e.first_after.has_value());
  EXPECT_EQ(e.first_after->tick, 520u);
  EXPECT_NEAR(*e.silent_s, 5.203 - 3.003, 1e-9);
  EXPECT_NEAR(*e.sim_gap_s, 5.2 - 3.0, 1e-12);
  EXPECT_NEAR(*e.resumed_after_s, 5.203 - 3.005, 1e-9);
  EXPECT_NEAR(e.step_sim_s, 0.1, 1e-12);
  EXPECT_NEAR(*f.streams_back_after_s, 5.203 - 3.005, 1e-9);
  EXPECT_NEAR(*f.back_after_s, 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(*f.back_sim_s, 5.0);
  // Truth after the restart at 5011 ms, an estimate at 5203, but the first within 1° of the truth
  // is tick 590's, received at 5903 ms (its truth at 5901).
  EXPECT_NEAR(*f.recovered_after_s, 5.903 - 3.005, 1e-9);
  EXPECT_NEAR(*f.launcher_recovered_after_s, 6.0 - 3.005, 1e-9);
}

TEST(FaultRecovery, APartitionedHostsStreamsComeBackAfterTheHeal) {
  const report_test::TempDir dir;
  const report::FaultRecovery f = named(report::fault_recoveries(real_time_recording(dir)), "cut");
  EXPECT_EQ(f.kind, "partition");
  EXPECT_EQ(f.target, "controller");
  ASSERT_EQ(f.streams.size(), 2u);
  const report::StreamOutage& c = stream(f, "qvsim/command");
  EXPECT_EQ(c.last_before.tick, 800u);  // published at 8003 ms, before the cut at 8005
  EXPECT_EQ(c.first_after->tick, 1610u);  // the first published after the heal at 16005
  EXPECT_NEAR(*c.silent_s, 16.104 - 8.004, 1e-9);
  EXPECT_NEAR(*c.sim_gap_s, 8.1, 1e-12);
  const report::StreamOutage& s = stream(f, "qvsim/status");
  EXPECT_EQ(s.last_before.tick, 800u);
  EXPECT_EQ(s.first_after->tick, 1700u);
  EXPECT_NEAR(*s.resumed_after_s, 17.005 - 8.005, 1e-9);
  EXPECT_NEAR(s.step_sim_s, 1.0, 1e-12);
  EXPECT_NEAR(*f.back_after_s, 8.0, 1e-9);
  EXPECT_DOUBLE_EQ(*f.back_sim_s, 16.0);
  EXPECT_NEAR(*f.streams_back_after_s, 9.0, 1e-9);
  // A network fault is over when the cut-off service's streams are back too: its status at 17005.
  EXPECT_NEAR(*f.recovered_after_s, 9.0, 1e-9);
  EXPECT_FALSE(f.launcher_recovered_after_s.has_value());
}

TEST(FaultRecovery, SkippedAndTopicFaultsAreListedWithoutFigures) {
  const report_test::TempDir dir;
  const std::vector<report::FaultRecovery> all = report::fault_recoveries(real_time_recording(dir));
  const report::FaultRecovery& late = named(all, "late");
  EXPECT_EQ(late.kind, "kill");
  EXPECT_EQ(late.target, "sensors");
  EXPECT_EQ(late.skipped, "not running");
  EXPECT_TRUE(late.streams.empty());
  EXPECT_FALSE(late.back_after_s.has_value());
  const report::FaultRecovery& lossy = named(all, "lossy");
  EXPECT_EQ(lossy.kind, "drop");
  EXPECT_EQ(lossy.target, "sensors");
  EXPECT_NE(lossy.skipped.find("topic fault"), std::string::npos);
  EXPECT_FALSE(lossy.recovered_after_s.has_value());
}

report::Recording lockstep_recording(const report_test::TempDir& dir) {
  Builder b;
  std::uint64_t estimated = 0;
  const auto publish = [&](std::uint64_t k, std::int64_t t) {
    b.put(truth(k), t, t + kMs / 5);
    if (k % 100 == 0) {
      b.put(status(k, "dynamics"), t + kMs / 2, t + kMs / 2 + kMs / 5);
    }
    if (k % 10 == 0 && (k > estimated || k == 0)) {
      estimated = k;
      b.put(estimate(k, 0.5), t + kMs / 2, t + kMs / 2 + kMs / 5);
    }
  };
  for (std::uint64_t k = 0; k < 2000; ++k) {
    publish(k, static_cast<std::int64_t>(k) * kMs);
  }
  put_event(b, 1999, messages::EventCode::injected, "fault 'dynamics_crash': kill (SIGKILL) dynamics at sim 20.00 s, "
            "restart after 1 s", 2100);
  put_event(b, 1999, messages::EventCode::restarted, "dynamics restarted (restart 1, resuming from its checkpoint)", 3100);
  b.restart("dynamics");
  for (std::uint64_t k = 1900; k <= 3000; ++k) {
    publish(k, static_cast<std::int64_t>(k - 1900 + 3300) * kMs);
  }
  b.write(dir / "lockstep.mcap");
  return report::load_recording(dir / "lockstep.mcap", mcap::ReadMode::strict);
}

TEST(FaultRecovery, InLockstepTheSimTimeStandsStillAndAResumedDynamicsRepublishes) {
  const report_test::TempDir dir;
  const std::vector<report::FaultRecovery> all = report::fault_recoveries(lockstep_recording(dir));
  ASSERT_EQ(all.size(), 1u);
  const report::FaultRecovery& f = all.front();
  EXPECT_EQ(f.target, "dynamics");
  ASSERT_EQ(f.streams.size(), 2u);
  const report::StreamOutage& truth = stream(f, "qvsim/state");
  EXPECT_EQ(truth.last_before.tick, 1999u);
  EXPECT_EQ(truth.first_after->tick, 1900u) << "the checkpoint's tick, published again";
  EXPECT_NEAR(*truth.sim_gap_s, -0.99, 1e-12);
  EXPECT_NEAR(*truth.silent_s, 3.3 - 1.999, 1e-9);
  EXPECT_NEAR(*truth.resumed_after_s, 3.3002 - 2.1, 1e-9);
  EXPECT_NEAR(truth.step_sim_s, 0.01, 1e-12);
  const report::StreamOutage& st = stream(f, "qvsim/status");
  EXPECT_EQ(st.last_before.tick, 1900u);
  EXPECT_EQ(st.first_after->tick, 1900u);
  EXPECT_NEAR(*st.sim_gap_s, 0.0, 1e-12);
  EXPECT_NEAR(st.step_sim_s, 1.0, 1e-12);
  EXPECT_NEAR(*f.back_after_s, 1.0, 1e-9);
  EXPECT_NEAR(*f.streams_back_after_s, 3.3007 - 2.1, 1e-9);  // the status of tick 1900, 0.5 ms after its truth
  // The loop flows again when the first estimate after the restart arrives: tick 2000's, whose
  // truth the new process publishes at 3400 ms (estimate at 3400.5, received at 3400.7).
  EXPECT_NEAR(*f.recovered_after_s, 3.4007 - 2.1, 1e-9);
}

// The injection texts are the launcher's: made here by launch::FaultInjector itself (real time,
// three hosts, the controller not running for the last kill), so a change of wording fails here.
TEST(FaultRecovery, ReadsTheLaunchersOwnInjectionEvents) {
  namespace ft = launch::fault_testing;
  const core::SimScenario scenario = ft::scenario_with(
      "  crash: {type: kill, target: estimator, at_s: 1, restart_after_s: 1}\n"
      "  stall: {type: pause, target: sensors, at_s: 2, duration_s: 1}\n"
      "  late: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 3, duration_s: 1, delay_s: 0.1}\n"
      "  wan: {type: loss, target: controller, peer: dynamics, at_s: 4, duration_s: 1, percent: 30}\n"
      "  cut: {type: partition, target: controller, at_s: 5, duration_s: 1}\n"
      "  gone: {type: kill, target: controller, at_s: 6.5, restart_after_s: 1}\n");
  launch::Deployment hosts;
  hosts.launcher_host = "h1";
  for (const auto& [service, host] : {std::pair<const char*, const char*>{"dynamics", "h1"}, {"sensors", "h2"},
                                      {"estimator", "h2"}, {"controller", "h3"}}) {
    hosts.services[service].host = host;
  }
  launch::FaultInjector injector(scenario, &hosts);
  ft::RecordingSink sink;
  for (std::uint64_t k = 0; k <= 800; ++k) {
    if (k == 640) {
      sink.stopped.insert("controller");
    }
    sink.run.last_tick = k;
    sink.run.sim_time_s = static_cast<double>(k) * kTick;
    sink.clock = ft::at(sink.run.sim_time_s);
    injector.step(sink.clock, sink.run.sim_time_s, false, {}, {}, sink);
  }
  Builder b;
  std::int64_t at_ms = 0;
  for (const auto& [code, text] : sink.events) {
    put_event(b, 0, code, text, at_ms += 100);
  }
  const report_test::TempDir dir;
  b.write(dir / "launcher_events.mcap");
  const std::vector<report::FaultRecovery> all =
      report::fault_recoveries(report::load_recording(dir / "launcher_events.mcap", mcap::ReadMode::strict));
  std::vector<std::string> seen;
  for (const report::FaultRecovery& f : all) {
    seen.push_back(f.name + " " + f.kind + " " + f.target + (f.skipped.empty() ? "" : " skipped: " + f.skipped));
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"crash kill estimator", "stall pause sensors",
                                            "late delay sensors skipped: topic fault (its samples are altered, not "
                                            "interrupted)",
                                            "wan loss controller", "cut partition controller",
                                            "gone kill controller skipped: not running"}));
  const report::FaultRecovery& cut = named(all, "cut");
  EXPECT_NEAR(*cut.back_after_s, 0.1 * 2, 1e-9) << "its healed Event, two Events after the injection";
}

TEST(FaultRecovery, TheFaultNameIsTheQuotedPrefix) {
  EXPECT_EQ(report::fault_name_of("fault 'a b': kill (SIGKILL) x"), "a b");
  EXPECT_EQ(report::fault_name_of("fault 'x' detected after 0.1 s"), "x");
  EXPECT_FALSE(report::fault_name_of("estimator restarted (restart 1)").has_value());
  EXPECT_FALSE(report::fault_name_of("fault 'unterminated").has_value());
}

}  // namespace
