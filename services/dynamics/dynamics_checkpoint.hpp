#pragma once
// The dynamics service's checkpoint: everything a restarted dynamics needs to continue the run at
// tick k as if it had never stopped — the attitude state at t_k, the wheel momenta and the command
// held over the step into tick k (zero-order hold) with its staleness bookkeeping, and the truth
// digest of ticks 0..k-1.
//
// File: DIR/dynamics.checkpoint, text, one "key value..." line each, every double in hexadecimal
// floating point (%a), so a round trip is exact. Written atomically: the text goes to
// dynamics.checkpoint.tmp, which is then renamed over the old file (rename(2) replaces it in one
// step), so a reader sees the previous checkpoint or the new one, never a torn file, whenever the
// writer is killed. There is no fsync: a killed process's writes are in the page cache already; a
// power cut is not a case qvsim handles. `scenario_sha256` ties the file to the scenario text it
// was made with; a file from another scenario is refused.
#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "common/sha256.hpp"
#include "physics/spacecraft_model.hpp"
#include "physics/variational_integrator.hpp"

namespace qvsim::services {

struct DynamicsCheckpoint final {
  std::string scenario_sha256;
  std::uint64_t tick = 0;             ///< the state below is at t_tick, before TruthState(tick) went out
  physics::AttitudeState state;       ///< t_s, q_BN, omega_BN_B, omega_DN_B
  Eigen::VectorXd wheel_momenta_N_m_s;
  Eigen::VectorXd held_wheel_torques_N_m;
  Eigen::Vector3d held_torque_B_N_m = Eigen::Vector3d::Zero();
  std::uint64_t last_fresh_tick = 0;  ///< newest tick a command was taken at (real-time staleness)
  bool stale = false;                 ///< torques zeroed for staleness
  /// The integrator's momenta and warm start (VariationalIntegrator::carry()), so that the resumed
  /// steps are bit for bit those of an uninterrupted run (absent in an older file: reset() then).
  std::optional<physics::VariationalIntegrator::Carry> integrator;
  /// truth_sha256's running state over ticks 0..tick-1, so that a resumed run's digest covers the
  /// whole run (absent in a file that predates it: the resumed digest then starts afresh).
  std::optional<Sha256::State> truth_digest;
};

/// DIR/dynamics.checkpoint
std::string checkpoint_path(const std::string& dir);

/// Writes atomically (see above). Throws std::runtime_error when the file cannot be written.
void write_checkpoint(const std::string& dir, const DynamicsCheckpoint& c);

/// The checkpoint in DIR, or nullopt if there is none. Throws std::runtime_error for a file that
/// exists but cannot be read or parsed.
std::optional<DynamicsCheckpoint> read_checkpoint(const std::string& dir);

}  // namespace qvsim::services
