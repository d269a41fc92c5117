#pragma once
// The dynamics service (docs/services.md): owns simulation time and the true attitude state.
//
// Every tick k (t_k = k·h, h = dynamics.tick_s) it publishes TruthState(k), then steps the
// variational integrator from k to k+1 with
//   ρ(t) = G h_w(t_k) + G τ_w (t − t_k)      (wheels under a held torque, physics/reaction_wheels.hpp)
//   τ(t) = torque_B + τ_disturbance(t) + τ_k (the command's external torque plus the scenario's
//                                             signal, plus dynamics.disturbance_torque's random
//                                             torque held over tick k: disturbance_torque.hpp)
// so that the body feels −G τ_w exactly and the inertial momentum changes only by the external
// torque. Commands are held (zero-order hold) from their apply_tick until the next one.
//
// Pacing: with real_time_factor r > 0 tick k starts at start + k·h/r on the steady clock
// (common/tick_pacer.hpp: absolute-deadline sleeps, so lateness does not accumulate; timer slack
// 1 ns; dynamics.spin_margin_s of busy wait; opt-in SCHED_FIFO); the lateness of each tick start
// is the tick jitter (p50/p99/max in the summary, RMS/max in every status). r = 0: as fast as
// possible.
//
// State: TruthState(k) is published on the ticks k that are multiples of
// dynamics.state_publish_every_ticks and on the last tick (and, when the run ends early, on the
// last tick it reached); the loader makes every consumer's period a multiple of it.
//
// Lockstep: on control ticks (multiples of controller.period_s) the step waits for the command
// with apply_tick = k; the wait is bounded by dynamics.lockstep_timeout_s of wall clock (and the
// stop token): passing it publishes an error Event and ends the run with ok = false. Before tick
// 0 it waits, with the same bound, until the controller's command writer and the state readers
// (the sensors service, plus the controller with use_truth) are matched, so no sample is lost.
// Real-time mode: nothing waits; a command not renewed within dynamics.stale_command_timeout_s
// of sim time is stale and the torques are zeroed (an Event on each transition).
//
// Commands the bus rejects (non-finite, out of range, ...) are counted by reason and never seen;
// a valid command with the wrong number of wheel torques, or one for a tick already past, is
// counted and dropped here. An IntegrationError (a step Newton could not solve, even subdivided)
// publishes an error Event{integration_error}, keeps the last good state and ends the run with
// ok = false.
//
// Hostile numbers: a state is never published unless it passes the checks `qvsim propagate`
// applies (physics/result_guard.hpp: finite t, q, ω, ω_D, energy and H_N; | |q| − 1 | within the
// VI's tolerance; at most 90° and h·|ω| ≤ π/2 per unsplit step) — the initial (or resumed) state
// once, every step's result on every tick, published or not — and, on the ticks it sends, the
// bounds every reader accepts (the bus's messages::ValidationLimits, checked by the writer). A
// refused state publishes an error Event{state_refused} whose text names the check (a refused
// step is put back: the last good state is kept; a state past the bus's bounds, finite, stays as
// the summary's final state) and ends the run with ok = false: the summary's
// failure says why, and the service exits 1. The checks are always on: they cost a few ns of a
// tick that costs microseconds (docs/performance.md, "Numerics at every scale"). The run always
// ends with Event{run_complete} and a final status.
//
// truth_sha256: SHA-256 over the raw bytes, in order, of every tick's tick number (published or
// not, so the digest does not depend on state_publish_every_ticks),
// t_k, q_BN (x, y, z, w), ω, ρ, the per-wheel momenta, ω_D (with a damper), H_N and the energy:
// equal digests mean bit-identical runs. The checkpoint carries the digest's running state, so a
// resumed process continues the digest of the whole run (the ticks replayed after a restart are
// hashed as they came out the second time, once).
//
// Checkpoints and resumption (dynamics_checkpoint.hpp): with dynamics.checkpoint_every_ticks = n
// > 0 and a checkpoint_dir, the state at every n-th tick is saved before its TruthState goes out.
// With resume, a checkpoint of the same scenario in checkpoint_dir makes the run start at its tick
// instead of 0: the same state, wheel momenta and held command, so simulation time and attitude go
// on without a jump. The ticks between the checkpoint and the last one published before the
// restart are published again, and consumers drop them as already seen. The checkpoint also holds
// the integrator's momenta and warm start (VariationalIntegrator::carry()) and the digest's
// running state, so in lockstep, given the same commands, the resumed steps are bit for bit the
// uninterrupted run's and the final truth_sha256 is that of a run that was never killed. In real
// time the pacing clock restarts so that the resumed tick is due at once.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>

#include <Eigen/Core>
#include <spdlog/logger.h>

#include "common/startup_marks.hpp"
#include "bus/bus.hpp"
#include "bus/stats_json.hpp"
#include "core/json_file.hpp"
#include "common/tick_pacer.hpp"
#include "core/sim_scenario.hpp"
#include "physics/spacecraft_model.hpp"

namespace qvsim::services {

struct DynamicsSummary final {
  bool ok = true;
  std::string failure;                         ///< why not ok ("" when ok)
  bool stopped = false;                        ///< ended early by the stop token (still ok)
  std::uint64_t last_tick = 0;                 ///< tick of the last TruthState published
  std::uint64_t steps = 0;                     ///< integrator steps taken
  std::uint64_t commands_accepted = 0;         ///< valid commands taken from the bus
  std::uint64_t commands_applied = 0;          ///< commands that became the held command
  std::uint64_t commands_bad_wheel_count = 0;  ///< dropped: wheel_torques not one per wheel
  std::uint64_t commands_late = 0;             ///< dropped: apply_tick already passed (or superseded)
  std::uint64_t lockstep_waits = 0;            ///< control ticks whose command had not yet arrived
  std::uint64_t lockstep_timeouts = 0;
  std::uint64_t fault_holds = 0;  ///< lockstep holds for scheduled kills and pauses, released
  std::uint64_t stale_command_ticks = 0;   ///< real-time ticks stepped with torques zeroed
  std::uint64_t torque_limited_ticks = 0;  ///< ticks with a wheel at max_torque
  std::uint64_t momentum_limited_ticks = 0;
  std::uint64_t newton_iterations = 0;
  std::uint64_t substeps = 0;  ///< > steps when the VI subdivided
  double jitter_p50_s = 0.0;   ///< tick-start lateness (paced runs; 0 otherwise)
  double jitter_p99_s = 0.0;
  double jitter_max_s = 0.0;
  std::optional<PacingReport> pacing;  ///< what the real-time pacing applied (paced runs only)
  double wall_time_s = 0.0;
  std::string truth_sha256;
  std::optional<std::uint64_t> resumed_from_tick;  ///< the checkpoint's tick when resumed
  std::uint64_t checkpoints_written = 0;
  physics::AttitudeState final_state;
  Eigen::VectorXd final_wheel_momenta_N_m_s;
  Eigen::Vector3d final_H_N = Eigen::Vector3d::Zero();
  bus::ReaderStats command_stats;
  bus::WriterStats state_stats;
  StartupMarks startup_s;  ///< the start-up timeline (common/startup_marks.hpp)
};

/// dynamics.json's members ("ok" is the envelope's, run_service_main), for writing and reading
/// back (core/json_fields.hpp). No resumed_from_tick when it started from tick 0.
template <core::FieldsOf<DynamicsSummary> S, class Visit>
void fields(S& s, Visit& v) {
  v("failure", s.failure);
  v("stopped", s.stopped);
  v("last_tick", s.last_tick);
  v("steps", s.steps);
  v("commands_accepted", s.commands_accepted);
  v("commands_applied", s.commands_applied);
  v("commands_bad_wheel_count", s.commands_bad_wheel_count);
  v("commands_late", s.commands_late);
  v("lockstep_waits", s.lockstep_waits);
  v("lockstep_timeouts", s.lockstep_timeouts);
  v("fault_holds", s.fault_holds);
  v("stale_command_ticks", s.stale_command_ticks);
  v("torque_limited_ticks", s.torque_limited_ticks);
  v("momentum_limited_ticks", s.momentum_limited_ticks);
  v("newton_iterations", s.newton_iterations);
  v("substeps", s.substeps);
  v("tick_jitter_p50_s", s.jitter_p50_s);
  v("tick_jitter_p99_s", s.jitter_p99_s);
  v("tick_jitter_max_s", s.jitter_max_s);
  v("pacing", s.pacing);
  v("wall_time_s", s.wall_time_s);
  v("truth_sha256", s.truth_sha256);
  v("resumed_from_tick", s.resumed_from_tick);
  v("checkpoints_written", s.checkpoints_written);
  v.object("final", [&](auto& f) {
    f("t_s", s.final_state.t_s);
    f("q_BN_xyzw", s.final_state.q_BN.coeffs());
    f("omega_BN_B_rad_s", s.final_state.omega_BN_B);
    f("wheel_momenta_N_m_s", s.final_wheel_momenta_N_m_s);
    f("H_N_N_m_s", s.final_H_N);
  });
  v.object("topics", [&](auto& t) {
    t("qvsim/command", s.command_stats);
    t("qvsim/state", s.state_stats);
  });
  v("startup_s", s.startup_s);
}

/// The summary as written to dynamics.json.
core::Json to_json(const DynamicsSummary& summary);

struct DynamicsOptions final {
  std::string checkpoint_dir;  ///< empty: no checkpoints
  bool resume = false;         ///< start from checkpoint_dir's checkpoint if there is one
};

class DynamicsService final {
 public:
  /// Creates the service's writers and its command reader at once, so a test (or `qvsim run`)
  /// that constructs every service before running any loses no sample.
  DynamicsService(const core::SimScenario& scenario, const bus::Bus& bus, std::shared_ptr<spdlog::logger> log,
                  DynamicsOptions options = {});

  /// Runs until the last tick (or a stop request, or a failure); returns the summary. Once.
  DynamicsSummary run(std::stop_token stop);

 private:
  core::SimScenario scenario_;
  std::shared_ptr<spdlog::logger> log_;
  DynamicsOptions options_;
  messages::ValidationLimits limits_;  // the bus's
  bus::Writer<messages::TruthState> state_out_;
  bus::Writer<messages::ServiceStatus> status_out_;
  bus::Writer<messages::Event> event_out_;
  bus::Reader<messages::ActuatorCommand> command_in_;
  /// Lockstep runs with kills or pauses: the newest tick the launcher released a hold at (-1: none),
  /// set from the launcher's fault_release events (declared before the reader that sets it).
  std::atomic<std::int64_t> released_tick_{-1};
  std::optional<bus::Reader<messages::Event>> release_in_;
};

}  // namespace qvsim::services
