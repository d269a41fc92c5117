#pragma once
// The bench's loopback monitor participant: it listens to qvsim/state, qvsim/measurement/vector,
// qvsim/estimate and qvsim/command, never publishes, and turns the writers' wall-clock stamps
// (Header.wall_time_ns, set by Writer::write just before the vendor sends) into the lockstep
// pipeline's latencies.
//
// Which command belongs to which state (docs/services.md, "Lockstep"): the controller publishes
// ActuatorCommand{tick k, apply_tick k} from the estimate of tick k (the last estimator output
// tick ≤ k; in the demo every control tick is an output tick), and the estimator publishes
// AttitudeEstimate(k) once it holds every measurement scheduled at ticks ≤ k. On a tick that
// carries no measurement the estimate is a prediction that needs nothing new, so the estimator and
// the controller run ahead of the dynamics and command(k) is often written before state(k): such
// ticks have no causal chain. A tick k > 0 on which every vector sensor is due has one:
//   state(k) → [sensors] vector(k) × n → [estimator] estimate(k) → [controller] command(k)
//            → [dynamics, which waited for it] state(k+1).
// The chain's figures are the differences of the stamps: state→vector (the later of the n),
// vector→estimate, estimate→command, state→command (end to end) and state(k)→state(k+1) (the
// whole tick barrier round trip, including the command's delivery to the dynamics and one step).
// Tick 0 is left out: its chain includes the start-up (matching, TRIAD).
//
// Stamps come from the hosts' CLOCK_REALTIME, the same clock for every process on this machine.
// qvsim/state is read with the realtime QoS set (best effort) so the monitor can never hold up
// the dynamics' reliable keep-all writer; the other topics with the lockstep set (reliable, keep
// all), since their bursts would overflow a keep-last-1 history. A sample the monitor missed only
// drops that tick's chain (counted). Callbacks only append under a mutex.
#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

#include "bus/bus.hpp"
#include "core/sim_scenario.hpp"

namespace qvsim::bench {

/// Nearest-rank quantile (0 < q ≤ 1) of the samples; NaN for none.
double quantile(std::vector<double> samples, double q);

struct Percentiles final {
  std::size_t count = 0;
  double p50 = 0.0, p90 = 0.0, p99 = 0.0, max = 0.0;
  static Percentiles of(const std::vector<double>& samples);
};

struct LatencyReport final {
  std::size_t chains_expected = 0;  ///< ticks 1..last−1 on which every vector sensor is due
  std::size_t chains_complete = 0;  ///< of those, with every stamp heard
  /// One sample per complete chain, in tick order (s).
  std::vector<double> state_to_vector_s;
  std::vector<double> vector_to_estimate_s;
  std::vector<double> estimate_to_command_s;
  std::vector<double> state_to_command_s;  ///< end to end
  std::vector<double> round_trip_s;        ///< state(k) → the next state published (k + state_publish_every_ticks)
  /// Steady-state speed from the stamps, sim s per wall s from the first state heard at or after
  /// a tenth of the run to the last one: (k_last − k_first)·h / (wall_last − wall_first); no
  /// process start-up, discovery, tick-0 matching transient or shut-down in it. Empty when fewer
  /// than half the ticks lie between them.
  std::optional<double> steady_speed;
  std::size_t heard_state = 0, heard_vector = 0, heard_estimate = 0, heard_command = 0;  ///< samples received
};

/// Tick lateness seen from the state stamps of a paced (real-time) run: lateness_k = o_k − min o,
/// o_k = wall(state k) − k·h, over the ticks heard (the earliest-published tick counts as on time,
/// so this is a lower bound of the dynamics' own figure, plus the publish time). A stall is a run
/// of consecutive heard ticks (state_every apart: the state's publishing period) more than one
/// period late; its size is its largest lateness.
struct StateLateness final {
  std::size_t ticks = 0;       ///< heard
  std::size_t late_ticks = 0;  ///< more than one period late
  std::size_t stalls = 0;
  double longest_stall_s = 0.0;
  std::vector<double> stall_sizes_s;       ///< every stall, in tick order
  std::vector<std::uint64_t> stall_ticks;  ///< the first late tick of each
};

class LatencyMonitor final {
 public:
  /// Subscribes at once on `base`'s backend and domain (loopback, as BusConfig defaults). Make it
  /// before the services start. `others`: the QoS set of the topics other than qvsim/state, which
  /// must be the run's (lockstep runs: lockstep; a real-time run's writers do not match a
  /// lockstep reader).
  explicit LatencyMonitor(const bus::BusConfig& base, bus::QosSet others = bus::QosSet::lockstep);

  LatencyReport report(const core::SimScenario& scenario) const;
  StateLateness state_lateness(double tick_s, std::uint64_t state_every) const;

 private:
  struct Stamp final {
    std::uint64_t tick;
    std::int64_t wall_ns;
  };
  struct Stamps final {
    std::vector<Stamp> state, vector, estimate, command;
  };

  static bus::BusConfig with(bus::BusConfig config, const char* service, bus::QosSet set);
  template <class T>
  bus::Reader<T> record(const bus::Bus& bus, std::vector<Stamp> Stamps::*series);

  mutable std::mutex mutex_;
  Stamps stamps_;
  bus::Bus state_bus_;
  bus::Bus bus_;
  bus::Reader<messages::TruthState> state_in_;
  bus::Reader<messages::VectorMeasurement> vector_in_;
  bus::Reader<messages::AttitudeEstimate> estimate_in_;
  bus::Reader<messages::ActuatorCommand> command_in_;
};

}  // namespace qvsim::bench
