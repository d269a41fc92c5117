#pragma once
// The controller service (docs/services.md): attitude control with the reaction wheels, using
// the estimator's AttitudeEstimate (default) or, with controller.use_truth, the dynamics'
// TruthState. The laws are attitude_control_law.hpp's.
//
// Modes: detumble (rate damping) until |ω̂| + σ_ω < detumble_exit_rate_rad_s (σ_ω = √trace of the
// estimate's rate covariance, 0 for truth: a filter's cold start, ω̂ = 0 with a large σ, does not
// end the detumble), then pointing at target_q_RN (for the rest of the run); safe whenever the
// input is stale, i.e. older than stale_estimate_timeout_s, and back to the mode it left as soon
// as a fresh input arrives. Every
// change publishes an Event (safe: kind mode_change, running ↔ safe; detumble → pointing: kind
// info with code mode_change, as the service stays running).
//
// Safe mode commands zero wheel torque rather than damping with the last fresh rate: a stale
// rate may no longer hold, and rate damping on a wrong rate pumps momentum into the body, while
// zero wheel torque leaves the body's momentum as it is, which is always safe.
//
// Schedule. Lockstep: for each control tick k (multiples of controller.period_s, k < last tick)
// it waits — bounded by dynamics.lockstep_timeout_s of wall clock, passing it is a failure —
// for the input of tick k: TruthState(k), or the estimate of the last estimator output tick ≤ k;
// it then publishes ActuatorCommand{tick k, apply_tick k}, and finally waits for
// Event{run_complete}. The input's age is t_k − its sim time. Real-time mode: it runs every
// period_s / real_time_factor of wall clock on the newest input, whose age is the wall time
// since it arrived × real_time_factor; the command carries the input's tick (apply at once). It
// starts once the dynamics' command reader is matched, without waiting for the input's publisher
// (safe mode, zero torque, until the first input).
//
// Inputs: the bus rejects invalid samples (non-finite, non-unit quaternion, absurd magnitudes,
// bad timestamps) and counts them; this service also drops, and counts, inputs that go back in
// tick order or whose sim time lies after their tick. It ends on Event{run_complete} or stop.
//
// Wheel momentum ρ for the gyroscopic term comes from the controller's own copy of the wheels
// (physics/reaction_wheels.hpp, built by common/scenario_wheels.hpp) driven by the commands it
// sends: in lockstep this is exactly what the dynamics integrates.
#include <cstdint>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <string_view>

#include <spdlog/logger.h>

#include "common/startup_marks.hpp"
#include "bus/bus.hpp"
#include "bus/stats_json.hpp"
#include "core/json_file.hpp"
#include "core/sim_scenario.hpp"

namespace qvsim::services {

enum class ControlMode { detumble, pointing, safe };
std::string_view control_mode_name(ControlMode mode);

struct ControllerSummary final {
  bool ok = true;
  std::string failure;
  bool stopped = false;  ///< ended by the stop token (still ok)
  bool run_complete_seen = false;
  std::uint64_t commands_published = 0;
  std::uint64_t inputs_used = 0;          ///< estimates (or truth states) the law ran on
  std::uint64_t inputs_out_of_order = 0;  ///< dropped: tick before one already used
  std::uint64_t inputs_bad_time = 0;      ///< dropped: sim time after the sample's tick
  std::uint64_t stale_inputs = 0;         ///< control ticks run in safe mode
  std::uint64_t safe_entries = 0;
  std::uint64_t lockstep_timeouts = 0;
  double pointing_start_s = -1.0;      ///< sim time of detumble → pointing (−1: never)
  double last_error_angle_rad = -1.0;  ///< input attitude vs target at the last pointing tick
  ControlMode final_mode = ControlMode::detumble;
  bus::ReaderStats input_stats;  ///< qvsim/estimate or qvsim/state
  bus::WriterStats command_stats;
  StartupMarks startup_s;  ///< the start-up timeline (common/startup_marks.hpp)
};

/// The mode by its name ("detumble", "pointing", "safe"), for the summary.
struct ControlModeCodec final {
  static core::Json to(ControlMode mode) { return std::string(control_mode_name(mode)); }
  static bool from(const core::Json& in, ControlMode& mode);
};

/// controller.json's members ("ok" is the envelope's, run_service_main), for writing and reading
/// back (core/json_fields.hpp).
template <core::FieldsOf<ControllerSummary> S, class Visit>
void fields(S& s, Visit& v) {
  v("failure", s.failure);
  v("stopped", s.stopped);
  v("run_complete_seen", s.run_complete_seen);
  v("commands_published", s.commands_published);
  v("inputs_used", s.inputs_used);
  v("inputs_out_of_order", s.inputs_out_of_order);
  v("inputs_bad_time", s.inputs_bad_time);
  v("stale_inputs", s.stale_inputs);
  v("safe_entries", s.safe_entries);
  v("lockstep_timeouts", s.lockstep_timeouts);
  v("pointing_start_s", s.pointing_start_s);
  v("last_error_angle_rad", s.last_error_angle_rad);
  v("final_mode", s.final_mode, ControlModeCodec{});
  v.object("topics", [&](auto& t) {
    t("input", s.input_stats);
    t("qvsim/command", s.command_stats);
  });
  v("startup_s", s.startup_s);
}

/// The summary as written to controller.json.
core::Json to_json(const ControllerSummary& summary);

struct ControllerOptions final {
  /// A restart in lockstep (--rejoin-tick K): control starts at the first control tick ≥ K;
  /// inputs of earlier ticks are not used.
  std::optional<std::uint64_t> rejoin_tick;
};

class ControllerService final {
 public:
  /// Creates the endpoints at once (see DynamicsService). Throws std::invalid_argument if the
  /// wheels cannot control three axes.
  ControllerService(const core::SimScenario& scenario, const bus::Bus& bus, std::shared_ptr<spdlog::logger> log,
                    ControllerOptions options = {});
  ~ControllerService();
  ControllerService(const ControllerService&) = delete;
  ControllerService& operator=(const ControllerService&) = delete;

  /// Runs until Event{run_complete}, a stop request or a failure. Once.
  ControllerSummary run(std::stop_token stop);

 private:
  class Run;
  struct Endpoints;
  core::SimScenario scenario_;
  std::shared_ptr<spdlog::logger> log_;
  ControllerOptions options_;
  std::unique_ptr<Endpoints> endpoints_;
};

}  // namespace qvsim::services
