#pragma once
// The one scenario file every service of a run reads (`qvsim run SCENARIO`): the spacecraft, the
// initial state, each service's rate and settings, and the seed. Every service derives the whole
// run's schedule from it (which ticks carry a measurement, an estimate, a command), which is what
// makes the lockstep barrier possible without a coordinator (docs/services.md, "Lockstep
// (deterministic) schedule"; docs/design/architecture.md, "Data flow per tick (lockstep)").
//
// Schema: see scenarios/README.md ("Simulation scenarios"); every key is declared with type and
// range in sim_scenario.cpp, unknown keys are errors, messages are "FILE:LINE: key 'a.b': reason".
// Periods must be whole multiples of dynamics.tick_s (checked), so every sample lands on a tick.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/tick_grid.hpp"  // ticks_per, for every period of the scenario
#include "estimation/filter_registry.hpp"
#include "messages/fault_command.hpp"
#include "physics/quaternion.hpp"
#include "physics/spacecraft_model.hpp"

namespace qvsim::core {

/// A reaction wheel: spin axis in body axes (unit), torque and momentum limits.
struct WheelConfig final {
  physics::Vector3d axis_B = physics::Vector3d::UnitX();
  double max_torque_N_m = 0.0;      ///< > 0; commands beyond it saturate
  double max_momentum_N_m_s = 0.0;  ///< > 0; the wheel cannot store more (torque cut at the limit)
};

struct SpacecraftConfig final {
  physics::Matrix3d inertia_B = physics::Matrix3d::Identity();  ///< I_G, SPD
  std::vector<WheelConfig> wheels;
  std::optional<physics::KaneDamper> damper;
  physics::Signal3 torque_disturbance_B;  ///< external disturbance torque τ(t), body axes
};

struct InitialConfig final {
  physics::Quat q_BN = physics::Quat::Identity();
  physics::Vector3d omega_BN_B = physics::Vector3d::Zero();
  Eigen::VectorXd wheel_momenta_N_m_s;  ///< one per wheel (default zeros)
  physics::Vector3d omega_DN_B = physics::Vector3d::Zero();  ///< default co-rotating
};

struct DynamicsConfig final {
  double tick_s = 0.01;                  ///< fixed VI step h, > 0 and feasible (h·|ω| well below 1)
  double real_time_factor = 0.0;         ///< 1 = wall clock, 0 = as fast as possible
  bool lockstep = true;                  ///< wait for the controller's command on control ticks
  double stale_command_timeout_s = 0.5;  ///< no fresh command for this long: torque zeroed
  double status_period_s = 1.0;
  /// Wall-clock bound on any lockstep wait (dynamics for a command, controller for its input);
  /// passing it ends the run with an error rather than hanging.
  double lockstep_timeout_s = 10.0;
  /// State readers besides the services' own that the lockstep start waits for: `qvsim run`
  /// sets 1 for its monitor, which would otherwise count as the sensors and let tick 0 go out
  /// before the sensors are matched.
  std::uint32_t monitor_state_readers = 0;
  /// The same for the other lockstep topics, each beyond its service consumer: estimate readers
  /// besides the controller, measurement readers besides the estimator, command readers besides
  /// the dynamics (`qvsim run`: its monitor and its recorder). Each writer waits, before its first
  /// sample, until it has matched them all: "matched" is one-sided, and a reader the writer has
  /// not discovered yet gets nothing (a Fast DDS reader created before a Cyclone writer's
  /// participant was discovered by that writer only after a short run had ended).
  std::uint32_t monitor_estimate_readers = 0;
  std::uint32_t monitor_measurement_readers = 0;
  std::uint32_t monitor_command_readers = 0;
  /// Write a checkpoint (DIR/dynamics.checkpoint, atomic write + rename) every this many ticks,
  /// for a restarted dynamics to resume from; 0 = never.
  std::uint64_t checkpoint_every_ticks = 0;
  /// TruthState goes out on the ticks that are multiples of this (and on the last tick); every
  /// tick is still stepped and hashed (truth_sha256). It must divide every state consumer's period
  /// in ticks: each sensor's, estimator.output_period_s (where the launcher and the report match
  /// estimates with truth) and, with controller.use_truth, controller.period_s.
  std::uint64_t state_publish_every_ticks = 1;
  /// Real-time pacing (services/common/tick_pacer.hpp): busy-wait this last part of each wait for
  /// a tick start, >= 0 and (when given) below one tick of wall clock. 50 µs: the smallest margin
  /// that took the median lateness of a bare 1 kHz loop to 0 on the 2-core test VM (20 µs: 0.025
  /// of the period; docs/performance.md), at up to 5 % of a core at 1 kHz.
  double spin_margin_s = 50e-6;
  /// 1..99: the tick thread runs SCHED_FIFO at this priority with memory locked (a warning, not a
  /// failure, where that is not permitted); 0 = the normal policy.
  int fifo_priority = 0;
  /// dynamics.disturbance_torque.angular_acceleration_psd_rad2_s3, q: a random external torque
  /// J·√(q/h)·n_k, n_k ~ N(0, I₃), held over each tick k and drawn from the seed
  /// (dynamics/disturbance_torque.hpp), white angular acceleration of PSD q in body axes: what
  /// the estimator's process_noise_q_w models (q = q_w matches it). 0 (the default): off.
  double disturbance_psd_rad2_s3 = 0.0;
};

struct VectorSensorConfig final {
  std::string name;                        ///< "sun", "mag", ...
  std::uint32_t sensor_id = 0;             ///< unique per run
  physics::Vector3d r_N = physics::Vector3d::UnitX();  ///< reference direction, inertial (unit)
  double sigma = 0.01;                     ///< per-component white noise (units of r)
  physics::Vector3d bias_B = physics::Vector3d::Zero();
  physics::Vector3d misalignment_rad = physics::Vector3d::Zero();  ///< small rotation of the sensor frame
  double period_s = 1.0;
};

struct GyroConfig final {
  double period_s = 0.1;
  double sigma_v_rad_s = 1e-4;    ///< white rate noise per sample (rad/s)
  double sigma_u_rad_s2 = 1e-6;   ///< bias random-walk density (rad/s^1.5)
  physics::Vector3d initial_bias_B = physics::Vector3d::Zero();
};

struct SensorsConfig final {
  std::vector<VectorSensorConfig> vectors;  ///< at least two, for TRIAD
  std::optional<GyroConfig> gyro;
};

struct EstimatorConfig final {
  /// One of estimation/filter_registry.hpp's ids (unused when a gyro is configured: the
  /// estimator is then gyro-driven).
  estimation::FilterId filter = estimation::FilterId::vi_s;
  double process_noise_q_w = 1e-10;       ///< rad²/s³
  double h_max_s = 0.1;                   ///< substep bound
  double max_lag_s = 2.0;                 ///< late measurements within this are replayed
  double sigma_omega0_rad_s = 0.01;       ///< initial rate uncertainty after TRIAD
  double output_period_s = 0.1;           ///< estimate publication period (predict-only between updates)
  double deadline_s = 1.0;                ///< consumers call an estimate older than this stale
  /// true: the dynamics-driven filter propagates with the commands of qvsim/command (the wheels'
  /// momentum and the external torque, issue 15; services/estimator/estimator_service.hpp). Only
  /// without a gyro and with a VI filter (vi-1, vi-s), the loader refuses it otherwise. Default
  /// false: the torque-free filter of the §9C reproduction, and the scenarios that size q_w for it.
  bool known_inputs = false;
};

struct ControllerConfig final {
  double period_s = 0.1;
  bool use_truth = false;                 ///< true: control from the truth state (a debug switch)
  double detumble_gain_N_m_s = 1.0;       ///< τ = −K_d ω while detumbling
  double detumble_exit_rate_rad_s = 0.01; ///< |ω| below this: start pointing
  physics::Quat target_q_RN = physics::Quat::Identity();  ///< reference attitude (R → N)
  double pointing_k_N_m = 0.1;            ///< attitude gain (MRP feedback, Basilisk style)
  double pointing_p_N_m_s = 1.0;          ///< rate gain
  double max_slew_rate_rad_s = 0.05;      ///< |ω_ref| bound while slewing (wheel momentum budget)
  double stale_estimate_timeout_s = 2.0;  ///< older input: safe mode, zero wheel torque (controller_service.hpp says why)
};

/// One fault `qvsim run` injects (launch/fault_supervisor.hpp executes them; docs/services.md,
/// "Faults"). at_s is simulation time.
///   kill, pause          the target's process (SIGKILL / SIGSTOP); durations are wall clock: in
///                        lockstep, simulation time stands still while a service is down;
///   delay, drop, duplicate, reorder
///                        `topic` in the target's publishing path (bus/fault_shim.hpp), sent as a
///                        FaultCommand; duration_s is simulation time (the samples with ticks in
///                        [at_s, at_s + duration_s) are hit, the same ones in every lockstep run);
///   loss, partition      nftables in the hosts' network namespaces of a --deployment run
///                        (without one: skipped, noted in the summary); duration_s is wall clock.
struct FaultSpec final {
  std::string name;        ///< the key in `faults:`
  messages::FaultKind type = messages::FaultKind::kill;  ///< any of messages::kInjectableFaultKinds
  std::string target;      ///< dynamics | sensors | estimator | controller (loss, partition: its host)
  double at_s = 0.0;       ///< simulation time of the injection
  std::optional<double> restart_after_s;  ///< kill: restart after this long (unset: the restart policy decides)
  double duration_s = 0.0;                ///< every type but kill: how long the fault lasts
  std::string topic;       ///< topic faults: a topic the target publishes ("qvsim/measurement/vector", ...)
  std::string peer;        ///< loss: the service at the other end (its host)
  double delay_s = 0.0;    ///< delay: wall-clock seconds each sample is held
  double probability = 0.0;  ///< drop, duplicate, reorder: per sample; loss: per packet (percent / 100)
};

/// What the launcher does when a service process ends before the run is over.
struct SupervisionConfig final {
  bool restart_on_failure = false;  ///< restart: on_failure (true) | never (false, the run is stopped)
  std::uint32_t max_restarts = 3;   ///< per service
  double backoff_s = 0.5;           ///< first restart delay; doubles with every restart of the service ...
  double backoff_max_s = 8.0;       ///< ... up to this
};

/// How the recorder compresses each chunk of the run's MCAP file: the spec's "" (none), "zstd"
/// and "lz4" (services/recorder maps it to mcap::Compression; core stays below libs/mcap).
enum class RecordingCompression : std::uint8_t { none, zstd, lz4 };

/// "none", "zstd", "lz4".
std::string_view recording_compression_name(RecordingCompression c);
/// The inverse of recording_compression_name; nullopt for any other text.
std::optional<RecordingCompression> recording_compression_from_name(std::string_view name);

/// How the recorder writes the run's MCAP file (docs/recording.md, "Compression").
struct RecordingConfig final {
  /// Each chunk's compression: none | zstd | lz4. zstd by default: the smallest files and, in
  /// recorder_bench, the best median throughput on both vendors (docs/recording.md, "Compression").
  RecordingCompression compression = RecordingCompression::zstd;
};

struct SimScenario final {
  std::string source_path;   ///< the file it came from
  std::string text;          ///< its full text (recorded as metadata)
  std::uint64_t seed = 1;    ///< every random stream derives from it
  double duration_s = 100.0;
  SpacecraftConfig spacecraft;
  InitialConfig initial;
  DynamicsConfig dynamics;
  SensorsConfig sensors;
  EstimatorConfig estimator;
  ControllerConfig controller;
  std::vector<FaultSpec> faults;  ///< in injection order (by at_s)
  SupervisionConfig supervision;
  RecordingConfig recording;
};

/// Readers outside the services that the lockstep writers wait for, per topic (DynamicsConfig's
/// monitor_*_readers).
struct ExtraReaders final {
  std::uint32_t state = 0;
  std::uint32_t estimate = 0;
  std::uint32_t measurement = 0;
  std::uint32_t command = 0;

  bool operator==(const ExtraReaders&) const = default;
};

/// What a launcher changes in a scenario for one run, applied while the file is parsed (so that
/// every check sees it) rather than by editing the file's text. `qvsim run` passes the same
/// overrides to each service process as flags (services/common/service_main.hpp), so that every
/// process runs the one scenario.
struct ScenarioOverrides final {
  std::optional<double> duration_s;  ///< replaces duration_s (qvsim run --duration)
  ExtraReaders extra_readers;        ///< added to dynamics.monitor_*_readers (qvsim run's monitor, recorder)
  std::optional<RecordingCompression> recording_compression;  ///< replaces recording.compression (qvsim run --compression)

  bool operator==(const ScenarioOverrides&) const = default;
};

/// "duration_s = 150, extra readers state 2, estimate 2, measurement 1, command 1,
/// recording.compression = zstd"; "none".
std::string describe(const ScenarioOverrides& overrides);

/// Throws ConfigError ("FILE:LINE: key 'a.b': reason") for anything unusable; an override that
/// makes the scenario unusable names itself ("FILE: duration_s = 0.005 (override): reason").
SimScenario load_sim_scenario(const std::string& path, const ScenarioOverrides& overrides = {});
SimScenario parse_sim_scenario(const std::string& yaml_text, const std::string& source_name,
                               const ScenarioOverrides& overrides = {});

/// Lockstep: the tick at which a kill or pause takes effect, with the whole loop standing still
/// there (the dynamics holds before TruthState(K) until the launcher has injected it): at_s
/// rounded up to the next tick on which every sensor samples, so that nothing after tick K-1 can
/// have been computed anywhere (the estimate of K needs the measurements of K, which need the
/// truth of K); the sensors' periods are TickSchedule's. nullopt for other fault types and in
/// real time.
std::optional<std::uint64_t> lockstep_fault_tick(const SimScenario& scenario, const FaultSpec& fault);

}  // namespace qvsim::core
