#include "dynamics/dynamics_service.hpp"

#include "bus/stats_json.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include <spdlog/fmt/fmt.h>

#include "common/lateness_histogram.hpp"
#include "common/run_events.hpp"
#include "common/scenario_wheels.hpp"
#include "common/sha256.hpp"
#include "common/tick_pacer.hpp"
#include "core/tick_schedule.hpp"
#include "dynamics/dynamics_checkpoint.hpp"
#include "dynamics/disturbance_torque.hpp"
#include "physics/reaction_wheels.hpp"
#include "physics/result_guard.hpp"
#include "physics/variational_integrator.hpp"

namespace qvsim::services {
namespace {

using Clock = std::chrono::steady_clock;
using messages::ActuatorCommand;
using messages::EventKind;
using messages::ServiceMode;
using messages::Severity;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

physics::SpacecraftModel make_model(const core::SimScenario& s, const physics::ReactionWheels& wheels) {
  physics::SpacecraftModel model;
  model.inertia_B = s.spacecraft.inertia_B;
  model.rotor_momentum_B = physics::Signal3::constant(wheels.h_wheels_B());
  model.torque_ext_B = s.spacecraft.torque_disturbance_B;
  model.damper = s.spacecraft.damper;
  physics::validate(model);
  return model;
}

/// One run of the service: the integrator, the wheels, the held command and the counters.
class DynamicsRun final {
 public:
  DynamicsRun(const core::SimScenario& scenario, spdlog::logger& log, const DynamicsOptions& options,
              bus::Writer<messages::TruthState>& state_out, bus::Writer<messages::ServiceStatus>& status_out,
              bus::Writer<messages::Event>& event_out, bus::Reader<ActuatorCommand>& command_in,
              const std::atomic<std::int64_t>& released_tick, const messages::ValidationLimits& limits)
      : s_(scenario),
        log_(log),
        options_(options),
        state_out_(state_out),
        status_out_(status_out),
        event_out_(event_out),
        command_in_(command_in),
        released_tick_(released_tick),
        limits_(limits),
        schedule_(scenario),
        control_every_(schedule_.control_every()),
        status_every_(schedule_.status_every()),
        publish_every_(scenario.dynamics.state_publish_every_ticks),
        wheels_(scenario_wheels(scenario)),
        vi_(make_model(scenario, wheels_)) {
    physics::AttitudeState x0;
    x0.q_BN = scenario.initial.q_BN;
    x0.omega_BN_B = scenario.initial.omega_BN_B;
    x0.omega_DN_B = scenario.initial.omega_DN_B;
    vi_.reset(x0);
    held_.wheel_torques = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(wheels_.size()));
    if (scenario.dynamics.disturbance_psd_rad2_s3 > 0.0) {
      disturbance_.emplace(scenario.spacecraft.inertia_B, scenario.dynamics.disturbance_psd_rad2_s3,
                           scenario.dynamics.tick_s, scenario.seed);
    }
    for (const core::FaultSpec& f : scenario.faults) {
      if (const std::optional<std::uint64_t> k = core::lockstep_fault_tick(scenario, f)) {
        hold_ticks_.insert(*k);
      }
    }
    Sha256 text_sha;
    text_sha.update(std::as_bytes(std::span(scenario.text.data(), scenario.text.size())));
    scenario_sha256_ = text_sha.hex_digest();
    if (options_.resume && !options_.checkpoint_dir.empty()) {
      resume();
    }
  }

  DynamicsSummary run(const std::stop_token& stop) {
    const Clock::time_point start = Clock::now();
    mark_once(summary_.startup_s, "run");
    if (wait_for_peers(stop)) {
      loop(stop);
    }
    finish(start);
    return summary_;
  }

 private:
  bool lockstep() const { return s_.dynamics.lockstep; }

  /// Continues from checkpoint_dir's checkpoint (the header says what that means).
  void resume() {
    const std::optional<DynamicsCheckpoint> c = read_checkpoint(options_.checkpoint_dir);
    if (!c) {
      log_.warn("--resume: no checkpoint in {}; starting at tick 0", options_.checkpoint_dir);
      return;
    }
    if (c->scenario_sha256 != scenario_sha256_ ||
        c->wheel_momenta_N_m_s.size() != static_cast<Eigen::Index>(wheels_.size()) ||
        c->held_wheel_torques_N_m.size() != static_cast<Eigen::Index>(wheels_.size()) ||
        c->tick > schedule_.last_tick()) {
      throw std::runtime_error("the checkpoint in " + options_.checkpoint_dir + " belongs to another scenario");
    }
    wheels_ = physics::ReactionWheels(wheels_.wheels(), c->wheel_momenta_N_m_s);
    // ρ first: reset() forms the body momentum p = I ω + ρ(t) from the inputs in force.
    vi_.set_inputs(physics::Signal3::constant(wheels_.h_wheels_B()), s_.spacecraft.torque_disturbance_B);
    if (c->integrator) {
      vi_.resume(c->state, *c->integrator);  // bit for bit the uninterrupted run's next steps
    } else {
      vi_.reset(c->state);
    }
    held_.wheel_torques = c->held_wheel_torques_N_m;
    held_.torque_B = c->held_torque_B_N_m;
    last_fresh_tick_ = c->last_fresh_tick;
    stale_ = c->stale;
    first_tick_ = c->tick;
    summary_.resumed_from_tick = c->tick;
    // The digest goes on from where the checkpoint left it, and until this incarnation publishes,
    // the last tick the run is known to have reached is the one before the checkpoint's: a resumed
    // run that fails before its first step still says how far the run got.
    if (c->truth_digest) {
      sha_.restore(*c->truth_digest);
    }
    summary_.last_tick = c->tick > 0 ? c->tick - 1 : 0;
    log_.info("resuming from the checkpoint of tick {} (t = {} s)", c->tick, c->state.t_s);
  }

  void save_checkpoint(std::uint64_t k) {
    DynamicsCheckpoint c;
    c.scenario_sha256 = scenario_sha256_;
    c.tick = k;
    c.state = vi_.state();
    c.wheel_momenta_N_m_s = wheels_.momenta();
    c.held_wheel_torques_N_m = held_.wheel_torques;
    c.held_torque_B_N_m = held_.torque_B;
    c.last_fresh_tick = last_fresh_tick_;
    c.stale = stale_;
    c.integrator = vi_.carry();
    c.truth_digest = sha_.state();  // ticks 0..k-1: tick k is hashed after this
    write_checkpoint(options_.checkpoint_dir, c);
    ++summary_.checkpoints_written;
  }

  void fail(const std::string& reason, EventCode code, std::uint64_t k) {
    log_.error("{}", reason);
    summary_.ok = false;
    summary_.failure = reason;
    event_out_.write(make_event(EventKind::error, Severity::error, code, reason, k, schedule_.time_of(k)));
  }

  /// Until the controller's command writer and the state readers are matched (docs: lockstep).
  bool wait_for_peers(const std::stop_token& stop) {
    // sensors (+ controller on truth) + a launcher's monitor
    const std::uint32_t state_readers = (s_.controller.use_truth ? 2 : 1) + s_.dynamics.monitor_state_readers;
    const Clock::time_point deadline = Clock::now() + seconds(s_.dynamics.lockstep_timeout_s);
    const auto matched = [&] {
      const std::uint32_t writers = command_in_.stats().matched_writers;
      const std::uint32_t readers = state_out_.stats().matched_readers;
      mark_matched(summary_.startup_s, "command writers", writers, 1);
      mark_matched(summary_.startup_s, "state readers", readers, state_readers);
      return writers >= 1 && readers >= state_readers;
    };
    while (!matched()) {
      if (stop.stop_requested()) {
        summary_.stopped = true;
        return false;
      }
      if (Clock::now() >= deadline) {
        const std::string what = fmt::format(
            "peers not matched within {} s (command writers {}/1, state readers {}/{})", s_.dynamics.lockstep_timeout_s,
            command_in_.stats().matched_writers, state_out_.stats().matched_readers, state_readers);
        if (lockstep()) {
          ++summary_.lockstep_timeouts;
          fail(what + ": cannot run in lockstep", EventCode::lockstep_timeout, 0);
          return false;
        }
        log_.warn("{}; starting anyway (real-time mode)", what);
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    mark_once(summary_.startup_s, "matched");
    return true;
  }

  void loop(const std::stop_token& stop) {
    const double rtf = s_.dynamics.real_time_factor;
    const std::uint64_t checkpoint_every = options_.checkpoint_dir.empty() ? 0 : s_.dynamics.checkpoint_every_ticks;
    log_.info("running {} ticks of {} s ({}, real-time factor {}, state every {} tick(s))", schedule_.last_tick(),
              schedule_.tick_s(), lockstep() ? "lockstep" : "real-time", rtf, publish_every_);
    if (const std::optional<std::string> reason = physics::unusable_state(vi_)) {
      fail(fmt::format("tick {}: the initial state is refused: {}; nothing published, stopping", first_tick_, *reason),
           EventCode::state_refused, first_tick_);
      return;
    }
    std::optional<TickPacer> pacer;  // on this thread, for the loop's lifetime only
    if (rtf > 0.0) {
      pacer.emplace(PacingOptions{.spin_margin_s = s_.dynamics.spin_margin_s,
                                  .timer_slack_ns = 1,
                                  .fifo_priority = s_.dynamics.fifo_priority},
                    log_);
      summary_.pacing = pacer->report();
    }
    // Tick first_tick_ (0, or a resumed checkpoint's) is due now: read after the pacer is set up,
    // whose mlockall under SCHED_FIFO takes tens of ms here and made the first ticks that late
    // (the 17-24 ms maximum lateness of every 1 kHz FIFO run).
    const Clock::time_point t0 = Clock::now() - (rtf > 0.0 ? seconds(schedule_.time_of(first_tick_) / rtf) : Clock::duration{});
    for (std::uint64_t k = first_tick_;; ++k) {
      if (stop.stop_requested()) {
        summary_.stopped = true;
        log_.info("stop requested at tick {}", k);
        return;
      }
      if (pacer) {
        record_jitter(pacer->wait_until(t0 + seconds(schedule_.time_of(k) / rtf)));
      }
      if (checkpoint_every > 0 && k % checkpoint_every == 0 && k != first_tick_) {
        save_checkpoint(k);
      }
      if (hold_ticks_.contains(k) && !hold_for_faults(k, stop)) {
        return;
      }
      if (!publish_truth(k)) {
        return;
      }
      if (k == first_tick_) {
        mark_once(summary_.startup_s, "first_tick");
      }
      if (k % status_every_ == 0) {
        publish_status(k, ServiceMode::running);
      }
      if (k == schedule_.last_tick()) {
        mark_once(summary_.startup_s, "last_tick");
        return;
      }
      take_commands(k);
      if (lockstep() && core::TickSchedule::due(k, control_every_) && !wait_for_command(k, stop)) {
        return;
      }
      select_command(k);
      if (!step(k)) {
        return;
      }
    }
  }

  /// Lockstep: stands at tick k, before TruthState(k), until the launcher has injected the kills
  /// and pauses scheduled there and released the hold (core::lockstep_fault_tick). Every service
  /// has then done all it can before tick k, so the fault hits the same state in every run. The
  /// hold event is repeated while waiting: matching is one-sided, and a restarted dynamics may be
  /// heard before it hears the launcher.
  bool hold_for_faults(std::uint64_t k, const std::stop_token& stop) {
    // Every truth sample before tick k reaches every reader before a fault can hit. The recorder
    // is no barrier partner and may lag: a killed dynamics would take the samples it had not yet
    // delivered along, and the resumed one starts at its checkpoint, so the recording would miss
    // them unnoticed (seen: 7 ticks in 1 of 4 test runs).
    const auto bound = std::chrono::duration_cast<std::chrono::milliseconds>(seconds(s_.dynamics.lockstep_timeout_s));
    if (!state_out_.wait_acknowledged(bound)) {
      log_.warn("fault hold at tick {}: not every state reader acknowledged the truth within {} s", k,
                s_.dynamics.lockstep_timeout_s);
    }
    const Clock::time_point deadline = Clock::now() + seconds(s_.dynamics.lockstep_timeout_s);
    Clock::time_point next_announce = Clock::now();
    while (released_tick_.load() < static_cast<std::int64_t>(k)) {
      if (stop.stop_requested()) {
        summary_.stopped = true;
        return false;
      }
      const Clock::time_point now = Clock::now();
      if (now >= deadline) {
        ++summary_.lockstep_timeouts;
        fail(fmt::format("lockstep: the launcher did not release the fault hold at tick {} within {} s", k,
                         s_.dynamics.lockstep_timeout_s),
             EventCode::lockstep_timeout, k);
        return false;
      }
      if (now >= next_announce) {
        event_out_.write(make_event(EventKind::info, Severity::info, EventCode::fault_hold,
                                    "holding at tick " + std::to_string(k) + " for the faults scheduled there", k,
                                    schedule_.time_of(k)));
        next_announce = now + std::chrono::milliseconds(200);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ++summary_.fault_holds;
    return true;
  }

  void record_jitter(double late_s) {
    jitter_.add(late_s);
    summary_.jitter_max_s = jitter_.max();
  }

  /// Hashes tick k's truth; publishes it on the ticks of state_publish_every_ticks and the last.
  bool publish_truth(std::uint64_t k) {
    const physics::AttitudeState& x = vi_.state();
    messages::TruthState& truth = last_truth_.emplace();
    truth.header.tick = k;
    truth.header.sim_time_s = schedule_.time_of(k);
    truth.q_BN = x.q_BN;
    truth.omega_BN_B = x.omega_BN_B;
    truth.h_wheels_B = wheels_.h_wheels_B();
    truth.has_damper = s_.spacecraft.damper.has_value();
    truth.omega_DN_B = truth.has_damper ? x.omega_DN_B : Eigen::Vector3d::Zero();
    truth.energy_J = vi_.energy();
    truth.H_N = vi_.angular_momentum_N();
    truth.newton_iterations = last_newton_iterations_;
    // The writer validates what it sends (with the bus's limits): a bad state ends the run at the
    // next published tick at the latest.
    last_truth_published_ = false;
    if ((k % publish_every_ == 0 || k == schedule_.last_tick()) && !write_last_truth()) {
      return false;
    }
    hash_truth(truth);
    return true;
  }

  bool write_last_truth() {
    const std::uint64_t k = last_truth_->header.tick;
    if (!state_out_.write(*last_truth_)) {
      return fail_truth(k);
    }
    last_truth_published_ = true;
    summary_.last_tick = k;
    return true;
  }

  /// The writer refused tick k's truth: out of the bus's bounds (named by the verdict of a copy
  /// stamped as the writer would) or not sent. The state stays, finite (the guard in step()
  /// passed it), as the summary's final state.
  bool fail_truth(std::uint64_t k) {
    truth_refused_ = true;
    messages::TruthState stamped = *last_truth_;
    stamped.header.seq = 1;
    stamped.header.source = "dynamics";
    stamped.header.wall_time_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
    const messages::Verdict verdict = messages::validate(stamped, limits_);
    if (verdict.ok()) {
      fail(fmt::format("tick {}: the truth state could not be sent; stopping", k), EventCode::integration_error, k);
    } else {
      fail(fmt::format("tick {}: the truth state is refused: {} ({}), past the bounds every reader accepts "
                       "(messages::ValidationLimits); not published, stopping",
                       k, messages::reason_name(verdict.reason), verdict.field),
           EventCode::state_refused, k);
    }
    return false;
  }

  void hash_truth(const messages::TruthState& truth) {
    sha_.update_value(truth.header.tick);
    sha_.update_value(truth.header.sim_time_s);
    for (int i = 0; i < 4; ++i) {
      sha_.update_value(truth.q_BN.coeffs()[i]);  // x, y, z, w
    }
    const auto hash3 = [this](const Eigen::Vector3d& v) {
      for (int i = 0; i < 3; ++i) {
        sha_.update_value(v[i]);
      }
    };
    hash3(truth.omega_BN_B);
    hash3(truth.h_wheels_B);
    for (Eigen::Index i = 0; i < wheels_.momenta().size(); ++i) {
      sha_.update_value(wheels_.momenta()[i]);
    }
    if (truth.has_damper) {
      hash3(truth.omega_DN_B);
    }
    hash3(truth.H_N);
    sha_.update_value(truth.energy_J);
  }

  void publish_status(std::uint64_t k, ServiceMode mode) {
    const bus::ReaderStats in = command_in_.stats();
    messages::ServiceStatus status;
    status.header.tick = k;
    status.header.sim_time_s = schedule_.time_of(k);
    status.mode = mode;
    status.heartbeat = ++heartbeat_;
    status.ticks = summary_.steps;
    status.samples_published = state_out_.stats().published;
    status.samples_received = in.accepted;
    status.samples_rejected = in.rejected_total() + summary_.commands_bad_wheel_count;
    status.deadlines_missed = summary_.lockstep_timeouts + stale_events_;
    status.tick_jitter_rms_s = jitter_.rms();
    status.tick_jitter_max_s = summary_.jitter_max_s;
    status_out_.write(status);
  }

  /// Moves valid commands from the bus into pending_, dropping those this service cannot use.
  void take_commands(std::uint64_t k) {
    for (ActuatorCommand& c : command_in_.take()) {
      if (c.wheel_torques.size() != static_cast<Eigen::Index>(wheels_.size())) {
        ++summary_.commands_bad_wheel_count;
        log_.warn("tick {}: command seq {} has {} wheel torques for {} wheels: dropped", k, c.header.seq,
                  c.wheel_torques.size(), wheels_.size());
        continue;
      }
      ++summary_.commands_accepted;
      if (lockstep() && c.apply_tick < k) {
        ++summary_.commands_late;
        log_.warn("tick {}: command for tick {} arrived after its tick: dropped", k, c.apply_tick);
        continue;
      }
      pending_.push_back(std::move(c));
    }
  }

  bool has_command_for(std::uint64_t k) const {
    return std::any_of(pending_.begin(), pending_.end(), [k](const ActuatorCommand& c) { return c.apply_tick == k; });
  }

  bool wait_for_command(std::uint64_t k, const std::stop_token& stop) {
    if (has_command_for(k)) {
      return true;
    }
    ++summary_.lockstep_waits;
    const Clock::time_point deadline = Clock::now() + seconds(s_.dynamics.lockstep_timeout_s);
    while (!has_command_for(k)) {
      if (stop.stop_requested()) {
        summary_.stopped = true;
        log_.info("stop requested while waiting for the command of tick {}", k);
        return false;
      }
      const Clock::time_point now = Clock::now();
      if (now >= deadline) {
        ++summary_.lockstep_timeouts;
        fail(fmt::format("lockstep: no command for tick {} within {} s; stopping the run", k,
                         s_.dynamics.lockstep_timeout_s),
             EventCode::lockstep_timeout, k);
        return false;
      }
      command_in_.wait(std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(50)));
      take_commands(k);
    }
    return true;
  }

  /// Zero-order hold: the newest pending command due by tick k (the last one to arrive among
  /// equal apply ticks) replaces the held one; older due ones are superseded.
  void select_command(std::uint64_t k) {
    std::optional<std::size_t> best;
    std::deque<ActuatorCommand> later;
    std::vector<ActuatorCommand> due;
    for (ActuatorCommand& c : pending_) {
      if (c.apply_tick <= k) {
        due.push_back(std::move(c));
      } else {
        later.push_back(std::move(c));
      }
    }
    pending_ = std::move(later);
    for (std::size_t i = 0; i < due.size(); ++i) {
      if (!best || due[i].apply_tick >= due[*best].apply_tick) {
        best = i;
      }
    }
    if (best) {
      summary_.commands_late += due.size() - 1;
      held_ = std::move(due[*best]);
      ++summary_.commands_applied;
      mark_once(summary_.startup_s, "first_command");  // the loop has closed once
      last_fresh_tick_ = k;
      if (stale_) {
        stale_ = false;
        log_.info("tick {}: commands fresh again", k);
        event_out_.write(make_event(EventKind::info, Severity::info, EventCode::stale_input, "commands fresh again", k,
                                    schedule_.time_of(k)));
      }
    }
    const double age_s = schedule_.time_of(k) - schedule_.time_of(last_fresh_tick_);
    if (!lockstep() && !stale_ && age_s > s_.dynamics.stale_command_timeout_s) {
      stale_ = true;
      ++stale_events_;
      const std::string what = fmt::format("no command for {:.3f} s: torques zeroed", age_s);
      log_.warn("tick {}: {}", k, what);
      event_out_.write(
          make_event(EventKind::fault, Severity::warning, EventCode::stale_input, what, k, schedule_.time_of(k)));
    }
  }

  bool step(std::uint64_t k) {
    const double h = schedule_.tick_s();
    Eigen::VectorXd commanded = held_.wheel_torques;
    physics::Signal3 torque = s_.spacecraft.torque_disturbance_B;
    if (disturbance_) {  // off: not even a + 0.0, so the digests without it stay as they were
      torque.offset += disturbance_->torque_B(k);
    }
    if (stale_) {
      commanded.setZero();
      ++summary_.stale_command_ticks;
    } else {
      torque.offset += held_.torque_B;
    }
    const physics::ReactionWheels::Step wheel_step = wheels_.feasible(commanded, h);
    summary_.torque_limited_ticks += wheel_step.torque_limited > 0 ? 1 : 0;
    summary_.momentum_limited_ticks += wheel_step.momentum_limited > 0 ? 1 : 0;
    const double t = vi_.state().t_s;
    physics::StepReport report;
    before_ = vi_.state();  // as published at tick k (set_inputs re-forms ω from p)
    before_carry_ = vi_.carry();
    try {
      vi_.set_inputs(
          physics::Signal3::ramp(wheels_.h_wheels_B(), wheels_.h_dot_wheels_B(wheel_step.torques_N_m), t), torque);
      report = vi_.advance(h);
    } catch (const std::exception& e) {  // IntegrationError; the VI state is left untouched
      fail("tick " + std::to_string(k) + ": integration failed: " + e.what() + "; last good state kept, stopping",
           EventCode::integration_error, k);
      return false;
    }
    // The hostile-number checks of `qvsim propagate` on every step, published or not (the bus
    // validates only what is sent): a refused result is put back, so the state kept is the last good one.
    if (const std::optional<std::string> reason = physics::unusable_step(before_, vi_, report)) {
      vi_.resume(before_, before_carry_);
      fail(fmt::format("tick {}: the state of tick {} is refused: {}; not published, last good state kept, stopping",
                       k, k + 1, *reason),
           EventCode::state_refused, k);
      return false;
    }
    last_newton_iterations_ = static_cast<std::uint32_t>(report.newton_iterations);
    summary_.newton_iterations += static_cast<std::uint64_t>(report.newton_iterations);
    summary_.substeps += static_cast<std::uint64_t>(report.substeps);
    wheels_.advance(wheel_step.torques_N_m, h);
    ++summary_.steps;
    return true;
  }

  void finish(Clock::time_point start) {
    // A run that ended between published ticks (stopped, or a failed step: the state is the last
    // good one) still shows its last hashed tick.
    if (last_truth_ && !last_truth_published_ && !truth_refused_) {
      write_last_truth();
    }
    const std::uint64_t k = summary_.last_tick;
    publish_status(k, summary_.ok ? ServiceMode::stopping : ServiceMode::failed);
    const std::string what =
        summary_.ok && !summary_.stopped
            ? "run complete: " + std::to_string(k) + " ticks"
            : "run ended at tick " + std::to_string(k) + (summary_.ok ? " (stop requested)" : ": " + summary_.failure);
    event_out_.write(make_event(EventKind::info, summary_.ok ? Severity::info : Severity::error,
                                EventCode::run_complete, what, k, schedule_.time_of(k)));
    log_.info("{}", what);
    summary_.jitter_p50_s = jitter_.quantile(0.50);
    summary_.jitter_p99_s = jitter_.quantile(0.99);
    summary_.wall_time_s = seconds_between(start, Clock::now());
    summary_.truth_sha256 = sha_.hex_digest();
    summary_.final_state = vi_.state();
    summary_.final_wheel_momenta_N_m_s = wheels_.momenta();
    summary_.final_H_N = vi_.angular_momentum_N();
    summary_.command_stats = command_in_.stats();
    summary_.state_stats = state_out_.stats();
  }

  const core::SimScenario& s_;
  spdlog::logger& log_;
  const DynamicsOptions& options_;
  bus::Writer<messages::TruthState>& state_out_;
  bus::Writer<messages::ServiceStatus>& status_out_;
  bus::Writer<messages::Event>& event_out_;
  bus::Reader<ActuatorCommand>& command_in_;
  const std::atomic<std::int64_t>& released_tick_;
  const messages::ValidationLimits& limits_;  // the bus's: what every reader accepts
  std::set<std::uint64_t> hold_ticks_;  // lockstep kill/pause ticks (core::lockstep_fault_tick)
  const core::TickSchedule schedule_;
  const std::uint64_t control_every_;
  const std::uint64_t status_every_;
  const std::uint64_t publish_every_;
  physics::ReactionWheels wheels_;
  physics::VariationalIntegrator vi_;
  std::optional<DisturbanceTorque> disturbance_;  // dynamics.disturbance_torque; none when off
  physics::AttitudeState before_;  // the state and carry a step starts from, to put back a refused result
  physics::VariationalIntegrator::Carry before_carry_;
  ActuatorCommand held_;                 // zero torques until the first command
  std::deque<ActuatorCommand> pending_;  // valid commands not yet due
  std::uint64_t last_fresh_tick_ = 0;
  bool stale_ = false;
  std::uint64_t stale_events_ = 0;
  std::uint32_t last_newton_iterations_ = 0;
  std::uint64_t heartbeat_ = 0;
  LatenessHistogram jitter_;  // bounded: a long run must not grow with its ticks
  Sha256 sha_;
  std::optional<messages::TruthState> last_truth_;  // the last tick hashed
  bool last_truth_published_ = false;
  bool truth_refused_ = false;  // the writer refused a truth state: never send it again
  std::string scenario_sha256_;
  std::uint64_t first_tick_ = 0;  // 0, or the resumed checkpoint's tick
  DynamicsSummary summary_;
};

}  // namespace

core::Json to_json(const DynamicsSummary& s) { return core::write_fields(s); }

DynamicsService::DynamicsService(const core::SimScenario& scenario, const bus::Bus& bus,
                                 std::shared_ptr<spdlog::logger> log, DynamicsOptions options)
    : scenario_(scenario),
      log_(std::move(log)),
      options_(std::move(options)),
      limits_(bus.config().limits),
      state_out_(bus.writer<messages::TruthState>()),
      status_out_(bus.writer<messages::ServiceStatus>()),
      event_out_(bus.writer<messages::Event>()),
      command_in_(bus.reader<ActuatorCommand>(bus::ReaderOptions<ActuatorCommand>{
          .on_sample = {}, .on_reject = [logger = log_](const messages::Verdict& v) {
            logger->warn("rejected a command: {} ({})", messages::reason_name(v.reason), v.field);
          }})) {
  const bool holds = std::any_of(scenario_.faults.begin(), scenario_.faults.end(), [this](const core::FaultSpec& f) {
    return core::lockstep_fault_tick(scenario_, f).has_value();
  });
  if (holds) {
    release_in_.emplace(bus.reader<messages::Event>({.on_sample = [this](const messages::Event& e) {
                                                       if (e.header.source == "launcher" &&
                                                           e.code == static_cast<std::uint32_t>(EventCode::fault_release)) {
                                                         const auto k = static_cast<std::int64_t>(e.header.tick);
                                                         std::int64_t seen = released_tick_.load();
                                                         while (k > seen && !released_tick_.compare_exchange_weak(seen, k)) {
                                                         }
                                                       }
                                                     }}));
  }
}

DynamicsSummary DynamicsService::run(std::stop_token stop) {
  DynamicsRun run(scenario_, *log_, options_, state_out_, status_out_, event_out_, command_in_, released_tick_,
                  limits_);
  return run.run(stop);
}

}  // namespace qvsim::services
