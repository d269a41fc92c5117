// The dynamics service alone on the in-process bus, driven by a scripted command publisher:
// momentum exchange with the wheels (inertial H conserved, the body matches an RK4 reference),
// wheel saturation (analytic ramps), lockstep waits and their determinism, the lockstep timeout,
// the stale-command timeout in real-time mode, bad commands (rejected, counted, never used), a
// failing integrator (error event, nothing non-finite published), the hostile-number checks (a
// refused initial state, a refused step, a state past the bus's bounds: never published, an
// error event and the reason), publishing every n-th state (the digest and the published
// states as when every state is published) and the random disturbance torque (each tick's own
// torque in the inertial momentum, the seed's draws, also after a resume).
#include "dynamics/dynamics_service.hpp"

#include "dynamics/disturbance_torque.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "service_test_support.hpp"
#include "wheel_plant.hpp"

namespace qvsim::services {
namespace {

using messages::ActuatorCommand;
using messages::TruthState;
using testing::Recorder;

/// Plays the controller: on each control tick's TruthState it publishes what `reply` returns,
/// after `delay` (a lockstep run must not depend on it).
class ScriptedCommander final {
 public:
  using Reply = std::function<std::vector<ActuatorCommand>(const TruthState&)>;

  ScriptedCommander(
      const bus::Bus& bus, std::uint64_t control_every, Reply reply,
      std::function<std::chrono::microseconds()> delay = [] { return std::chrono::microseconds(0); })
      : state_in_(bus.reader<TruthState>()),
        command_out_(bus.writer<ActuatorCommand>()),
        thread_([this, control_every, reply = std::move(reply), delay = std::move(delay)](std::stop_token stop) {
          while (!stop.stop_requested()) {
            state_in_.wait(std::chrono::milliseconds(5));
            for (const TruthState& s : state_in_.take()) {
              if (s.header.tick % control_every != 0) {
                continue;
              }
              std::this_thread::sleep_for(delay());
              for (ActuatorCommand& c : reply(s)) {
                if (c.header.seq != 0) {
                  command_out_.write_raw(c);  // pre-stamped: sent exactly as given
                } else {
                  command_out_.write(c);
                }
              }
            }
          }
        }) {}

 private:
  bus::Reader<TruthState> state_in_;
  bus::Writer<ActuatorCommand> command_out_;
  std::jthread thread_;  // last: stops before the endpoints go
};

ActuatorCommand command(std::uint64_t tick, const Eigen::Vector3d& wheel_torques) {
  ActuatorCommand c;
  c.header.tick = tick;
  c.header.sim_time_s = static_cast<double>(tick) * 0.01;
  c.apply_tick = tick;
  c.wheel_torques = wheel_torques;
  return c;
}

ScriptedCommander::Reply constant(const Eigen::Vector3d& tau) {
  return [tau](const TruthState& s) { return std::vector<ActuatorCommand>{command(s.header.tick, tau)}; };
}

struct Outcome final {
  DynamicsSummary summary;
  std::vector<TruthState> truth;
  std::vector<messages::Event> events;
};

Outcome run_dynamics(
    const core::SimScenario& s, std::uint32_t domain, const ScriptedCommander::Reply& reply,
    std::function<std::chrono::microseconds()> delay = [] { return std::chrono::microseconds(0); }) {
  const bus::Bus bus = testing::make_bus(domain, "dynamics", s.dynamics.lockstep);
  Recorder<TruthState> truth(bus);
  Recorder<messages::Event> events(bus);
  DynamicsService service(s, bus, testing::quiet_logger("dynamics"));
  std::optional<ScriptedCommander> commander;
  commander.emplace(bus, core::ticks_per(s.controller.period_s, s.dynamics.tick_s), reply, std::move(delay));
  Outcome out;
  out.summary = service.run(std::stop_token{});
  commander.reset();
  out.truth = truth.samples();
  out.events = events.samples();
  return out;
}

/// The same with DynamicsOptions (checkpoints, resumption); no commander when `reply` is empty.
Outcome run_dynamics_with(const core::SimScenario& s, std::uint32_t domain, const ScriptedCommander::Reply& reply,
                          const DynamicsOptions& options) {
  const bus::Bus bus = testing::make_bus(domain, "dynamics", s.dynamics.lockstep);
  Recorder<TruthState> truth(bus);
  DynamicsService service(s, bus, testing::quiet_logger("dynamics"), options);
  std::optional<ScriptedCommander> commander;
  if (reply) {
    commander.emplace(bus, core::ticks_per(s.controller.period_s, s.dynamics.tick_s), reply);
  }
  Outcome out;
  out.summary = service.run(std::stop_token{});
  commander.reset();
  out.truth = truth.samples();
  return out;
}

Eigen::Vector3d inertial_momentum(const core::SimScenario& s, const TruthState& x) {
  return x.q_BN.toRotationMatrix() * (s.spacecraft.inertia_B * x.omega_BN_B + x.h_wheels_B);
}

TEST(DynamicsService, WheelTorqueExchangesMomentumWithTheBodyAndKeepsInertialH) {
  const core::SimScenario s = testing::small_scenario(5.0);
  const Eigen::Vector3d tau(0.01, -0.02, 0.015);
  const Outcome out = run_dynamics(s, 11, constant(tau));
  ASSERT_TRUE(out.summary.ok) << out.summary.failure;
  ASSERT_EQ(out.truth.size(), 501u);
  EXPECT_EQ(out.summary.last_tick, 500u);
  EXPECT_EQ(out.summary.steps, 500u);
  EXPECT_EQ(out.summary.commands_applied, 50u);
  const Eigen::Vector3d H0 = inertial_momentum(s, out.truth.front());
  for (std::size_t k = 0; k < out.truth.size(); ++k) {
    const TruthState& x = out.truth[k];
    ASSERT_EQ(x.header.tick, k);
    EXPECT_EQ(x.header.sim_time_s, static_cast<double>(k) * 0.01);
    EXPECT_LT((x.h_wheels_B - tau * x.header.sim_time_s).norm(), 1e-14) << k;  // ḣ_w = τ_w
    EXPECT_LT((inertial_momentum(s, x) - H0).norm(), 1e-13) << "tick " << k;
  }
  // The body feels −τ_w: compare with an independent RK4 plant at a tenth of the step.
  physics::AttitudeState x0;
  x0.omega_BN_B = s.initial.omega_BN_B;
  testing::WheelPlant reference(s.spacecraft.inertia_B, Eigen::Matrix3d::Identity(), x0, Eigen::Vector3d::Zero());
  reference.hold(tau, 5.0, 0.001);
  const TruthState& last = out.truth.back();
  EXPECT_LT(physics::angle_between(last.q_BN, reference.state().q_BN), 2e-6);
  EXPECT_LT((last.omega_BN_B - reference.state().omega_BN_B).norm(), 1e-7);
}

TEST(DynamicsService, WheelsSaturateInTorqueAndMomentum) {
  core::SimScenario s = testing::small_scenario(6.0);
  s.spacecraft.wheels[0].max_momentum_N_m_s = 0.2;  // 0.05 N m fills it in 4 s
  const Outcome out = run_dynamics(s, 12, constant(Eigen::Vector3d(1.0, -0.01, 0.0)));
  ASSERT_TRUE(out.summary.ok) << out.summary.failure;
  for (const TruthState& x : out.truth) {
    const double t = x.header.sim_time_s;
    EXPECT_NEAR(x.h_wheels_B.x(), std::min(0.05 * t, 0.2), 1e-12) << t;
    EXPECT_NEAR(x.h_wheels_B.y(), -0.01 * t, 1e-12) << t;
  }
  EXPECT_EQ(out.summary.torque_limited_ticks, 600u) << "wheel x is asked for 1 N m every tick";
  EXPECT_GT(out.summary.momentum_limited_ticks, 190u);
  EXPECT_NEAR(out.summary.final_wheel_momenta_N_m_s[0], 0.2, 1e-15);
}

TEST(DynamicsService, LockstepRunsWaitForCommandsAndAreBitIdenticalWhateverTheTiming) {
  const core::SimScenario s = testing::small_scenario(1.0);
  // The command depends on the state, so any mix-up of ticks would change the trajectory.
  const auto reply = [](const TruthState& x) {
    return std::vector<ActuatorCommand>{command(x.header.tick, -0.5 * x.omega_BN_B)};
  };
  const Outcome prompt = run_dynamics(s, 13, reply);
  std::mt19937 rng(3);
  const Outcome slow = run_dynamics(
      s, 14, reply, [&rng] { return std::chrono::microseconds(std::uniform_int_distribution<int>(0, 3000)(rng)); });
  ASSERT_TRUE(prompt.summary.ok && slow.summary.ok);
  EXPECT_GT(slow.summary.lockstep_waits, 5u) << "a slow controller is waited for";
  EXPECT_EQ(slow.summary.lockstep_timeouts, 0u);
  EXPECT_EQ(prompt.summary.truth_sha256.size(), 64u);
  EXPECT_EQ(prompt.summary.truth_sha256, slow.summary.truth_sha256);
  EXPECT_EQ(prompt.summary.commands_applied, 10u);
  // The digest covers the trajectory: another command gives another digest.
  const Outcome other = run_dynamics(s, 15, [](const TruthState& x) {
    return std::vector<ActuatorCommand>{command(x.header.tick, -0.4 * x.omega_BN_B)};
  });
  EXPECT_NE(other.summary.truth_sha256, prompt.summary.truth_sha256);
}

TEST(DynamicsService, PublishingEveryNthStateKeepsTheDigestAndTheStatesOfThoseTicks) {
  core::SimScenario every_tick = testing::small_scenario(1.03);  // last tick 103: not a multiple of 5
  core::SimScenario every_5th = every_tick;
  every_5th.dynamics.state_publish_every_ticks = 5;
  const auto reply = [](const TruthState& x) {
    return std::vector<ActuatorCommand>{command(x.header.tick, -0.4 * x.omega_BN_B)};
  };
  const Outcome all = run_dynamics(every_tick, 120, reply);
  const Outcome some = run_dynamics(every_5th, 121, reply);
  ASSERT_TRUE(all.summary.ok) << all.summary.failure;
  ASSERT_TRUE(some.summary.ok) << some.summary.failure;
  ASSERT_EQ(all.truth.size(), 104u);
  EXPECT_EQ(some.summary.truth_sha256, all.summary.truth_sha256) << "the digest covers every tick, published or not";
  EXPECT_EQ(some.summary.steps, 103u);
  EXPECT_EQ(some.summary.last_tick, 103u);
  EXPECT_EQ(some.summary.state_stats.published, 22u);  // 0, 5, ..., 100 and the last tick
  ASSERT_EQ(some.truth.size(), 22u);
  for (std::size_t i = 0; i < some.truth.size(); ++i) {
    const TruthState& x = some.truth[i];
    const std::uint64_t k = i + 1 < some.truth.size() ? 5 * i : 103;
    ASSERT_EQ(x.header.tick, k);
    const TruthState& ref = all.truth[k];  // the same tick of the run that published every one
    EXPECT_EQ(x.header.sim_time_s, ref.header.sim_time_s);
    EXPECT_EQ(x.q_BN.coeffs(), ref.q_BN.coeffs()) << k;
    EXPECT_EQ(x.omega_BN_B, ref.omega_BN_B) << k;
    EXPECT_EQ(x.h_wheels_B, ref.h_wheels_B) << k;
    EXPECT_EQ(x.energy_J, ref.energy_J) << k;
  }
}

TEST(DynamicsService, ALockstepWaitThatTimesOutEndsTheRunWithAnError) {
  core::SimScenario s = testing::small_scenario(1.0);
  s.dynamics.lockstep_timeout_s = 0.2;
  const auto start = std::chrono::steady_clock::now();
  const Outcome out = run_dynamics(s, 16, [](const TruthState&) { return std::vector<ActuatorCommand>{}; });
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
  EXPECT_FALSE(out.summary.ok);
  EXPECT_EQ(out.summary.lockstep_timeouts, 1u);
  EXPECT_EQ(out.summary.steps, 0u);
  EXPECT_EQ(out.truth.size(), 1u) << "tick 0 only";
  EXPECT_TRUE(testing::has_event(out.events, messages::EventKind::error, EventCode::lockstep_timeout));
  EXPECT_TRUE(testing::has_event(out.events, messages::EventKind::info, EventCode::run_complete));
}

TEST(DynamicsService, AResumedRunContinuesTheDigestAndSaysHowFarTheRunGot) {
  core::SimScenario s = testing::small_scenario(1.0);  // ticks 0..100, a command every 10
  s.dynamics.checkpoint_every_ticks = 20;
  s.dynamics.lockstep_timeout_s = 0.3;
  const auto reply = [](const TruthState& x) {
    return std::vector<ActuatorCommand>{command(x.header.tick, -0.5 * x.omega_BN_B)};
  };
  const auto silent_from_60 = [&reply](const TruthState& x) {
    return x.header.tick >= 60 ? std::vector<ActuatorCommand>{} : reply(x);
  };
  const std::string dir = ::testing::TempDir() + "qvsim_resume_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Outcome whole = run_dynamics_with(s, 17, reply, {});
  ASSERT_TRUE(whole.summary.ok) << whole.summary.failure;

  // The controller goes silent at tick 60: the run fails there, after the checkpoint of tick 60.
  const Outcome cut = run_dynamics_with(s, 18, silent_from_60, {.checkpoint_dir = dir, .resume = false});
  EXPECT_FALSE(cut.summary.ok);
  EXPECT_EQ(cut.summary.last_tick, 60u);

  // A restart that cannot even start (no controller: the lockstep start times out) still says
  // the run got to tick 59, with the digest of ticks 0..59: that of a run that ends at tick 59.
  const Outcome stuck = run_dynamics_with(s, 19, {}, {.checkpoint_dir = dir, .resume = true});
  EXPECT_FALSE(stuck.summary.ok);
  EXPECT_EQ(stuck.summary.resumed_from_tick, std::optional<std::uint64_t>(60));
  EXPECT_EQ(stuck.summary.last_tick, 59u);
  core::SimScenario first_59 = s;
  first_59.duration_s = 0.59;
  const Outcome short_run = run_dynamics_with(first_59, 20, reply, {});
  ASSERT_TRUE(short_run.summary.ok) << short_run.summary.failure;
  EXPECT_EQ(stuck.summary.truth_sha256, short_run.summary.truth_sha256);

  // A restart with the controller back resumes at tick 60, and its digest is the whole run's.
  const Outcome resumed = run_dynamics_with(s, 21, reply, {.checkpoint_dir = dir, .resume = true});
  ASSERT_TRUE(resumed.summary.ok) << resumed.summary.failure;
  EXPECT_EQ(resumed.summary.resumed_from_tick, std::optional<std::uint64_t>(60));
  ASSERT_FALSE(resumed.truth.empty());
  EXPECT_EQ(resumed.truth.front().header.tick, 60u);
  EXPECT_EQ(resumed.summary.last_tick, 100u);
  EXPECT_EQ(resumed.summary.truth_sha256, whole.summary.truth_sha256);
  std::filesystem::remove_all(dir);
}

TEST(DynamicsService, TheRandomDisturbanceIsTheTorqueOfItsTickAndTheSeedsAloneAlsoAfterAResume) {
  // dynamics.disturbance_torque: tick k is stepped with DisturbanceTorque's τ_k as external torque.
  // Wheel torques are internal, so the VI's inertial momentum changes by exactly that torque,
  // ΔH_N = (h/2)(R(q_k) + R(q_k+1)) τ_k (vi_spec §4: p_k+1 = R(f)ᵀ(p_k + hτ/2) + hτ/2), to round-off.
  core::SimScenario off = testing::small_scenario(1.0);
  core::SimScenario on = off;
  on.dynamics.disturbance_psd_rad2_s3 = 1e-6;  // τ ~ J·0.01 rad/s² = 0.1 N m: ΔH ~ 1e-3 N m s per tick
  const auto reply = [](const TruthState& x) {
    return std::vector<ActuatorCommand>{command(x.header.tick, -0.5 * x.omega_BN_B)};
  };
  const Outcome a = run_dynamics(on, 22, reply);
  ASSERT_TRUE(a.summary.ok) << a.summary.failure;
  ASSERT_EQ(a.truth.size(), 101u);
  const DisturbanceTorque disturbance(on.spacecraft.inertia_B, 1e-6, 0.01, on.seed);
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < a.truth.size(); ++k) {
    const Eigen::Vector3d expected = 0.005 * (a.truth[k].q_BN.toRotationMatrix() + a.truth[k + 1].q_BN.toRotationMatrix()) *
                                     disturbance.torque_B(k);
    worst = std::max(worst, (a.truth[k + 1].H_N - a.truth[k].H_N - expected).norm());
  }
  EXPECT_LT(worst, 1e-13) << "each tick feels its own torque";
  EXPECT_GT((a.truth.back().H_N - a.truth.front().H_N).norm(), 1e-3);
  // Same seed, same torques (bits); another seed or none, another trajectory.
  EXPECT_EQ(run_dynamics(on, 23, reply).summary.truth_sha256, a.summary.truth_sha256);
  core::SimScenario other_seed = on;
  other_seed.seed += 1;
  EXPECT_NE(run_dynamics(other_seed, 24, reply).summary.truth_sha256, a.summary.truth_sha256);
  const Outcome quiet = run_dynamics(off, 25, reply);
  EXPECT_NE(quiet.summary.truth_sha256, a.summary.truth_sha256);
  EXPECT_LT((quiet.truth.back().H_N - quiet.truth.front().H_N).norm(), 1e-13) << "off: H_N conserved";

  // Killed after the checkpoint of tick 60 and resumed: the torques of ticks 60..99 are drawn
  // again from (seed, tick), nothing of the disturbance is in the checkpoint, and the digest is
  // the uninterrupted run's.
  on.dynamics.checkpoint_every_ticks = 20;
  on.dynamics.lockstep_timeout_s = 0.3;
  const std::string dir = ::testing::TempDir() + "qvsim_disturbed_resume_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Outcome whole = run_dynamics_with(on, 26, reply, {});
  const Outcome cut = run_dynamics_with(
      on, 27, [&reply](const TruthState& x) { return x.header.tick >= 60 ? std::vector<ActuatorCommand>{} : reply(x); },
      {.checkpoint_dir = dir, .resume = false});
  EXPECT_EQ(cut.summary.last_tick, 60u);
  const Outcome resumed = run_dynamics_with(on, 28, reply, {.checkpoint_dir = dir, .resume = true});
  ASSERT_TRUE(resumed.summary.ok) << resumed.summary.failure;
  EXPECT_EQ(resumed.summary.resumed_from_tick, std::optional<std::uint64_t>(60));
  EXPECT_EQ(resumed.summary.truth_sha256, whole.summary.truth_sha256);
  std::filesystem::remove_all(dir);
}

TEST(DynamicsService, BadCommandsAreRejectedCountedAndNeverUsed) {
  const core::SimScenario s = testing::small_scenario(1.0);
  const Eigen::Vector3d tau(0.01, 0.0, -0.01);
  const Outcome clean = run_dynamics(s, 17, constant(tau));
  const Outcome dirty = run_dynamics(s, 18, [tau](const TruthState& x) {
    std::vector<ActuatorCommand> out;
    if (x.header.tick == 30) {
      ActuatorCommand nan = command(30, Eigen::Vector3d(std::nan(""), 0.0, 0.0));
      nan.header.seq = 1000;
      nan.header.source = "intruder";
      nan.header.wall_time_ns = 1'700'000'000'000'000'000;
      out.push_back(nan);  // the bus must refuse it
      ActuatorCommand two_wheels = command(30, Eigen::Vector3d::Zero());
      two_wheels.wheel_torques = Eigen::Vector2d(0.05, 0.05);
      out.push_back(two_wheels);  // valid on the bus, useless here
    }
    out.push_back(command(x.header.tick, tau));
    return out;
  });
  ASSERT_TRUE(dirty.summary.ok) << dirty.summary.failure;
  EXPECT_EQ(dirty.summary.command_stats.rejected[static_cast<std::size_t>(messages::Reason::non_finite)], 1u);
  EXPECT_EQ(dirty.summary.command_stats.rejected_total(), 1u);
  EXPECT_EQ(dirty.summary.commands_bad_wheel_count, 1u);
  EXPECT_EQ(dirty.summary.truth_sha256, clean.summary.truth_sha256) << "neither bad command was used";
}

TEST(DynamicsService, StaleCommandsAreZeroedInRealTimeMode) {
  core::SimScenario s = testing::small_scenario(12.0);
  s.dynamics.lockstep = false;
  s.dynamics.real_time_factor = 4.0;  // 12 s of sim in 3 s
  // 1 s of wall time: a loaded machine that delays a command that long does not make it stale
  // while the commands come (one every 0.1 s of sim).
  s.dynamics.stale_command_timeout_s = 4.0;
  std::uint64_t last_commanded = 0;  // written by the commander's thread, read once it has stopped
  const Outcome out = run_dynamics(s, 19, [&last_commanded](const TruthState& x) {
    if (x.header.sim_time_s >= 1.0) {
      return std::vector<ActuatorCommand>{};
    }
    last_commanded = x.header.tick;
    return std::vector<ActuatorCommand>{command(x.header.tick, Eigen::Vector3d(0.01, 0, 0))};
  });
  ASSERT_TRUE(out.summary.ok) << out.summary.failure;
  EXPECT_EQ(out.summary.last_tick, 1200u);
  ASSERT_EQ(out.truth.size(), 1201u);
  // The wheel torque acts from the first command that arrives until the stale timeout (4 s)
  // after the last one: it stops 4 s after the last command's tick plus the hand-over latency,
  // not after the 12 s it would be held. Read off the truth: the last tick whose wheel momentum
  // still grew. Measured, not assumed, as they depend on the machine's load: when the first
  // command arrives, and which is the last (the commander sees only the newest state, best
  // effort keep_last 1, so a loaded one skips control ticks; the truth at 0.9 s when idle). The
  // bound on the stop allows 6 s of sim, 1.5 s of wall time, of hand-over latency.
  std::optional<double> t_first;
  double t_stop = 0.0;
  for (std::size_t k = 1; k < out.truth.size(); ++k) {
    if (out.truth[k].h_wheels_B.x() > out.truth[k - 1].h_wheels_B.x() + 1e-12) {
      t_first = t_first.value_or(out.truth[k - 1].header.sim_time_s);
      t_stop = out.truth[k].header.sim_time_s;
    }
  }
  ASSERT_TRUE(t_first.has_value()) << "no command acted";
  const double t_last_command = 0.01 * static_cast<double>(last_commanded);
  EXPECT_GE(t_stop, t_last_command + 4.0 - 1e-9) << "the last command was for " << t_last_command << " s";
  EXPECT_LE(t_stop, t_last_command + 10.0) << "held long after the stale timeout";
  // The torque stops on the tick the dynamics announces the commands stale.
  std::optional<double> t_stale;
  for (const messages::Event& e : out.events) {
    if (e.kind == messages::EventKind::fault && e.code == static_cast<std::uint32_t>(EventCode::stale_input)) {
      t_stale = e.header.sim_time_s;  // the last one: a late first command may have been one too
    }
  }
  ASSERT_TRUE(t_stale.has_value()) << "no stale_input fault event";
  EXPECT_DOUBLE_EQ(*t_stale, t_stop);
  const double h_x = out.summary.final_wheel_momenta_N_m_s[0];
  EXPECT_NEAR(h_x, 0.01 * (t_stop - *t_first), 0.01 * 0.02) << "0.01 N m from " << *t_first << " s to " << t_stop << " s";
  EXPECT_GT(out.summary.stale_command_ticks, 100u);
  EXPECT_GT(out.summary.jitter_max_s, 0.0) << "a paced run measures its tick starts";
  EXPECT_LE(out.summary.jitter_p50_s, out.summary.jitter_p99_s);
  EXPECT_LE(out.summary.jitter_p99_s, out.summary.jitter_max_s);
}

TEST(DynamicsService, AFailingIntegratorStopsTheRunAndPublishesNothingNonFinite) {
  core::SimScenario s = testing::small_scenario(1.0);
  s.spacecraft.torque_disturbance_B = physics::Signal3::constant(Eigen::Vector3d(1e300, 0, 0));
  const Outcome out = run_dynamics(s, 20, constant(Eigen::Vector3d::Zero()));
  EXPECT_FALSE(out.summary.ok);
  EXPECT_NE(out.summary.failure.find("integration failed"), std::string::npos) << out.summary.failure;
  EXPECT_EQ(out.summary.steps, 0u);
  ASSERT_EQ(out.truth.size(), 1u);
  EXPECT_TRUE(out.summary.final_state.omega_BN_B.allFinite()) << "the last good state is kept";
  EXPECT_TRUE(out.summary.final_state.omega_BN_B.isApprox(s.initial.omega_BN_B, 1e-14));
  EXPECT_TRUE(testing::has_event(out.events, messages::EventKind::error, EventCode::integration_error));
  EXPECT_TRUE(testing::has_event(out.events, messages::EventKind::info, EventCode::run_complete));
}

/// Nothing the run published is non-finite or past the bounds every reader accepts.
void expect_only_sane_truth(const std::vector<TruthState>& truth) {
  const messages::ValidationLimits limits;
  for (const TruthState& x : truth) {
    EXPECT_TRUE(x.q_BN.coeffs().allFinite() && x.omega_BN_B.allFinite() && x.H_N.allFinite() &&
                std::isfinite(x.energy_J))
        << "tick " << x.header.tick;
    EXPECT_LE(x.omega_BN_B.norm(), limits.max_rate_rad_s) << "tick " << x.header.tick;
  }
}

/// The run ended with an error Event{state_refused} and an error run_complete, both naming `why`.
void expect_refused(const Outcome& out, const std::string& why) {
  EXPECT_FALSE(out.summary.ok);
  EXPECT_NE(out.summary.failure.find(why), std::string::npos) << out.summary.failure;
  EXPECT_NE(to_json(out.summary).at("failure").get<std::string>().find(why), std::string::npos);
  std::optional<messages::Event> refused, complete;
  for (const messages::Event& e : out.events) {
    if (e.code == static_cast<std::uint32_t>(EventCode::state_refused)) {
      refused = e;
    } else if (e.code == static_cast<std::uint32_t>(EventCode::run_complete)) {
      complete = e;
    }
  }
  ASSERT_TRUE(refused.has_value()) << "no state_refused event";
  EXPECT_EQ(refused->kind, messages::EventKind::error);
  EXPECT_EQ(refused->severity, messages::Severity::error);
  EXPECT_NE(refused->text.find(why), std::string::npos) << refused->text;
  ASSERT_TRUE(complete.has_value()) << "no run_complete event";
  EXPECT_EQ(complete->severity, messages::Severity::error);
  EXPECT_NE(complete->text.find("run ended at tick"), std::string::npos) << complete->text;
  EXPECT_NE(complete->text.find(why), std::string::npos) << complete->text;
  EXPECT_FALSE(testing::has_event(out.events, messages::EventKind::error, EventCode::integration_error));
}

TEST(DynamicsService, AnInitialStateWithInfiniteEnergyIsRefusedBeforeAnythingIsPublished) {
  // Finite rates whose energy ½ ω·I ω is not (issue 15's ω0 ~ 1e154); the scenario loader
  // refuses such a rate, a program that builds its scenario does not.
  core::SimScenario s = testing::small_scenario(1.0);
  s.initial.omega_BN_B = Eigen::Vector3d(1e154, 1e154, 1e154);
  const Outcome out = run_dynamics(s, 21, constant(Eigen::Vector3d::Zero()));
  expect_refused(out, "the kinetic energy is not finite (inf)");
  EXPECT_NE(out.summary.failure.find("tick 0: the initial state is refused"), std::string::npos) << out.summary.failure;
  EXPECT_TRUE(out.truth.empty()) << out.truth.size() << " states published";
  EXPECT_EQ(out.summary.steps, 0u);
}

TEST(DynamicsService, AStepPastTheMethodsAccuracyIsRefusedAndPutBack) {
  // 1.8e5 N m on I_x = 10 kg m²: the first step turns the body by ~64° (φ·φ = 0.28 passes the
  // VI's own 90° limit, ½) but leaves it at |ω| = 180 rad/s, h·|ω| = 1.8 rad > π/2: past any
  // integrator's accuracy.
  core::SimScenario s = testing::small_scenario(1.0);
  s.spacecraft.torque_disturbance_B = physics::Signal3::constant(Eigen::Vector3d(1.8e5, 0, 0));
  const Outcome out = run_dynamics(s, 22, constant(Eigen::Vector3d::Zero()));
  expect_refused(out, "vi: a step of h*|omega| = 1.8 rad");
  EXPECT_NE(out.summary.failure.find("tick 0: the state of tick 1 is refused"), std::string::npos)
      << out.summary.failure;
  ASSERT_EQ(out.truth.size(), 1u);
  expect_only_sane_truth(out.truth);
  EXPECT_EQ(out.summary.steps, 0u);
  EXPECT_EQ(out.summary.final_state.t_s, 0.0) << "the last good state is kept";
  EXPECT_EQ(out.summary.final_state.omega_BN_B, out.truth[0].omega_BN_B);
  EXPECT_EQ(out.summary.final_state.q_BN.coeffs(), out.truth[0].q_BN.coeffs());
}

TEST(DynamicsService, AStatePastTheBusBoundsIsRefusedWithTheFieldNamed) {
  // 500 N m on I_x = 10 kg m²: ω_x = 0.05 + 0.5 k rad/s at tick k passes the 20 rad/s every
  // reader accepts (messages::ValidationLimits) at tick 40; every step is well within the VI's
  // accuracy (h·|ω| ≤ 0.2 rad).
  core::SimScenario s = testing::small_scenario(1.0);
  s.spacecraft.torque_disturbance_B = physics::Signal3::constant(Eigen::Vector3d(500, 0, 0));
  const Outcome out = run_dynamics(s, 23, constant(Eigen::Vector3d::Zero()));
  expect_refused(out, "out_of_range (omega_BN_B)");
  expect_only_sane_truth(out.truth);
  ASSERT_FALSE(out.truth.empty());
  EXPECT_EQ(out.truth.back().header.tick, 39u);
  EXPECT_EQ(out.summary.last_tick, 39u);
  EXPECT_NE(out.summary.failure.find("tick 40: the truth state is refused"), std::string::npos) << out.summary.failure;
}

}  // namespace
}  // namespace qvsim::services
