#include "controller/controller_service.hpp"

#include "bus/stats_json.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <thread>
#include <utility>

#include <spdlog/fmt/fmt.h>

#include "common/run_events.hpp"
#include "common/scenario_wheels.hpp"
#include "core/tick_schedule.hpp"
#include "controller/attitude_control_law.hpp"
#include "physics/reaction_wheels.hpp"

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

/// What the law needs from an estimate or a truth state.
struct Input final {
  std::uint64_t tick = 0;
  double sim_time_s = 0.0;
  physics::Quat q_BN = physics::Quat::Identity();
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();
  double rate_sigma_rad_s = 0.0;  ///< RMS of the rate error the estimate admits (0 for truth)
  Clock::time_point received;
};

Input input_of(const messages::TruthState& s) {
  return Input{s.header.tick, s.header.sim_time_s, s.q_BN, s.omega_BN_B, 0.0, Clock::now()};
}

/// The covariance's second block is δω, or δβ with a gyro (ω̂ = ω_m − β̂ inherits its uncertainty).
Input input_of(const messages::AttitudeEstimate& e) {
  const double rate_sigma = std::sqrt(e.covariance.block(3, 3, 3, 3).trace());
  return Input{e.header.tick, e.header.sim_time_s, e.q_BN, e.omega_BN_B, rate_sigma, Clock::now()};
}

template <class T>
bus::ReaderOptions<T> warn_on_reject(const std::shared_ptr<spdlog::logger>& log, std::string_view topic) {
  return bus::ReaderOptions<T>{.on_sample = {}, .on_reject = [log, topic](const messages::Verdict& v) {
                                 log->warn("rejected a sample of {}: {} ({})", topic, messages::reason_name(v.reason),
                                           v.field);
                               }};
}

}  // namespace

std::string_view control_mode_name(ControlMode mode) {
  switch (mode) {
    case ControlMode::detumble:
      return "detumble";
    case ControlMode::pointing:
      return "pointing";
    case ControlMode::safe:
      break;
  }
  return "safe";
}

struct ControllerService::Endpoints final {
  bus::Writer<ActuatorCommand> command_out;
  bus::Writer<messages::ServiceStatus> status_out;
  bus::Writer<messages::Event> event_out;
  bus::Reader<messages::Event> event_in;
  std::optional<bus::Reader<messages::AttitudeEstimate>> estimate_in;
  std::optional<bus::Reader<messages::TruthState>> state_in;

  bus::ReaderStats input_stats() const { return estimate_in ? estimate_in->stats() : state_in->stats(); }
  bool wait_input(Clock::duration timeout) {
    return estimate_in ? estimate_in->wait(timeout) : state_in->wait(timeout);
  }
  void take_inputs(std::vector<Input>& out) {
    if (estimate_in) {
      for (const auto& e : estimate_in->take()) {
        out.push_back(input_of(e));
      }
    } else {
      for (const auto& s : state_in->take()) {
        out.push_back(input_of(s));
      }
    }
  }
};

/// One run: the mode machine, the wheel copy and the counters.
class ControllerService::Run final {
 public:
  Run(const core::SimScenario& s, spdlog::logger& log, Endpoints& io, const ControllerOptions& options)
      : s_(s),
        log_(log),
        io_(io),
        schedule_(s),
        control_every_(schedule_.control_every()),
        estimate_every_(schedule_.estimate_every()),
        status_every_(std::max<std::uint64_t>(1, schedule_.status_every() / control_every_)),
        law_(s.controller, s.spacecraft.inertia_B, wheel_models(s)),
        wheels_(scenario_wheels(s)),
        rejoin_tick_(options.rejoin_tick),
        heard_input_(options.rejoin_tick.has_value()) {}

  ControllerSummary run(const std::stop_token& stop) {
    mark_once(summary_.startup_s, "run");
    if (wait_for_peers(stop)) {
      mark_once(summary_.startup_s, "matched");
      log_.info("control every {} s on {}, {} mode", s_.controller.period_s,
                s_.controller.use_truth ? "truth (use_truth)" : "the estimate",
                s_.dynamics.lockstep ? "lockstep" : "real-time");
      if (s_.dynamics.lockstep) {
        run_lockstep(stop);
      } else {
        run_real_time(stop);
      }
    }
    publish_status(ServiceMode::stopping);
    summary_.final_mode = mode_;
    summary_.input_stats = io_.input_stats();
    summary_.command_stats = io_.command_out.stats();
    return summary_;
  }

 private:
  void fail(const std::string& reason) {
    log_.error("{}", reason);
    summary_.ok = false;
    summary_.failure = reason;
    io_.event_out.write(make_event(EventKind::error, Severity::error, EventCode::lockstep_timeout, reason, last_tick_,
                                   schedule_.time_of(last_tick_)));
  }

  /// Lockstep: until the dynamics' command reader and the input's publisher are matched. Real
  /// time: the command reader only. Waiting there for the input's publisher as well held the
  /// first command back by as long as that match took (about 1 s in some mixed-vendor runs, where
  /// a Fast DDS estimator's writer matched the Cyclone controller late), and the dynamics, which
  /// does not wait for the estimator, zeroed the torque as stale meanwhile; commanding at once,
  /// in safe mode until the first input comes ("no input yet"), puts the lateness where it is.
  bool wait_for_peers(const std::stop_token& stop) {
    const Clock::time_point deadline = Clock::now() + seconds(s_.dynamics.lockstep_timeout_s);
    const auto input_pending = [this] { return s_.dynamics.lockstep && io_.input_stats().matched_writers < 1; };
    // The dynamics, the estimator when it propagates with the commands (estimator.known_inputs),
    // and in lockstep the readers outside the services that the launcher counts (the recorder;
    // dynamics.monitor_command_readers): a writer sends nothing to a reader it has not discovered yet.
    const std::uint32_t wanted = 1 + (s_.estimator.known_inputs ? 1 : 0) +
                                 (s_.dynamics.lockstep ? s_.dynamics.monitor_command_readers : 0);
    const auto matched = [&] {
      const std::uint32_t readers = io_.command_out.stats().matched_readers;
      mark_matched(summary_.startup_s, "command readers", readers, wanted);
      if (s_.dynamics.lockstep) {
        mark_matched(summary_.startup_s, "input writers", io_.input_stats().matched_writers, 1);
      }
      return readers >= wanted && !input_pending();
    };
    while (!matched()) {
      if (stop.stop_requested()) {
        summary_.stopped = true;
        return false;
      }
      if (Clock::now() >= deadline) {
        if (s_.dynamics.lockstep) {
          ++summary_.lockstep_timeouts;
          fail(
              fmt::format("the dynamics (and {} other command readers) and the input's publisher were not matched "
                          "within {} s: cannot run in lockstep",
                          wanted - 1, s_.dynamics.lockstep_timeout_s));
          return false;
        }
        log_.warn("peers not matched yet; starting anyway (real-time mode)");
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }

  /// Takes new inputs into pending_, dropping those that cannot be right.
  void take_inputs() {
    std::vector<Input> fresh;
    io_.take_inputs(fresh);
    for (Input& in : fresh) {
      if (received_any_ && in.tick < last_received_tick_) {
        ++summary_.inputs_out_of_order;
        log_.warn("input of tick {} after tick {}: dropped", in.tick, last_received_tick_);
        continue;
      }
      if (in.sim_time_s > schedule_.time_of(in.tick) + 1e-9 * std::max(1.0, in.sim_time_s)) {
        ++summary_.inputs_bad_time;
        log_.warn("input of tick {} stamped {} s, after its tick's time: dropped", in.tick, in.sim_time_s);
        continue;
      }
      received_any_ = true;
      last_received_tick_ = in.tick;
      pending_.push_back(in);
    }
  }

  bool take_run_complete() {
    for (const messages::Event& e : io_.event_in.take()) {
      if (is_run_complete(e)) {
        summary_.run_complete_seen = true;
      }
    }
    return summary_.run_complete_seen;
  }

  /// The input control tick k waits for: TruthState(k), or the estimate of the last estimator
  /// output tick ≤ k (docs/services.md, lockstep step 4), which may be the one the previous
  /// control tick used when the estimator publishes less often than the controller acts.
  std::optional<Input> input_for(std::uint64_t k) {
    const std::uint64_t first = s_.controller.use_truth ? k : core::TickSchedule::last_due(k, estimate_every_);
    for (const Input& in : pending_) {
      if (in.tick >= first && in.tick <= k) {
        last_used_ = in;  // pending_ is in tick order: the last match is the newest
      }
    }
    std::erase_if(pending_, [k](const Input& in) { return in.tick <= k; });
    if (last_used_ && last_used_->tick >= first && last_used_->tick <= k) {
      return last_used_;
    }
    return std::nullopt;
  }

  /// The first input a controller hears comes first (one writer, reliable, in order). A restarted
  /// controller whose estimator was restarted too gets that estimator's durable history from its
  /// restart on, so control ticks before it will never have an input: the control tick the first
  /// input serves, when that lies after k.
  std::optional<std::uint64_t> joined_at(std::uint64_t k) {
    if (heard_input_ || pending_.empty()) {
      return std::nullopt;
    }
    heard_input_ = true;
    const std::uint64_t first = pending_.front().tick;
    const std::uint64_t c = (first + control_every_ - 1) / control_every_ * control_every_;
    return c > k ? std::optional<std::uint64_t>(c) : std::nullopt;
  }

  void run_lockstep(const std::stop_token& stop) {
    const auto limit = seconds(s_.dynamics.lockstep_timeout_s);
    const std::uint64_t first = rejoin_tick_ ? (*rejoin_tick_ + control_every_ - 1) / control_every_ * control_every_ : 0;
    for (std::uint64_t k = first; k < schedule_.last_tick(); k += control_every_) {
      last_tick_ = k;
      if (take_run_complete()) {  // also keeps the keep-all event queue drained
        log_.info("run complete before tick {}", k);
        return;
      }
      const Clock::time_point deadline = Clock::now() + limit;
      std::optional<Input> in;
      for (take_inputs(); !(in = input_for(k)); take_inputs()) {
        if (const std::optional<std::uint64_t> joined = joined_at(k); joined && *joined < schedule_.last_tick()) {
          log_.info("inputs begin at tick {}: control starts at tick {}", pending_.front().tick, *joined);
          k = *joined;
          last_tick_ = k;
          continue;
        }
        if (stop.stop_requested()) {
          summary_.stopped = true;
          return;
        }
        if (take_run_complete()) {
          log_.info("run complete before tick {}", k);
          return;
        }
        const Clock::time_point now = Clock::now();
        if (now >= deadline) {
          ++summary_.lockstep_timeouts;
          fail(fmt::format("lockstep: no input for tick {} within {} s; stopping", k, s_.dynamics.lockstep_timeout_s));
          return;
        }
        io_.wait_input(std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(20)));
      }
      const double age_s = schedule_.time_of(k) - in->sim_time_s;
      control(k, *in, age_s <= s_.controller.stale_estimate_timeout_s, age_s);
    }
    // The last command is out; the dynamics finishes its final ticks and says so.
    const Clock::time_point deadline = Clock::now() + limit;
    while (!take_run_complete() && !stop.stop_requested() && Clock::now() < deadline) {
      io_.event_in.wait(std::chrono::milliseconds(20));
    }
    if (!summary_.run_complete_seen && !stop.stop_requested()) {
      log_.warn("no run_complete event within {} s of the last command", s_.dynamics.lockstep_timeout_s);
    }
    summary_.stopped = !summary_.run_complete_seen && stop.stop_requested();
  }

  void run_real_time(const std::stop_token& stop) {
    const double period_wall_s = s_.controller.period_s / s_.dynamics.real_time_factor;
    const Clock::time_point t0 = Clock::now();
    std::optional<Input> latest;
    for (std::uint64_t i = 0;; ++i) {
      std::this_thread::sleep_until(t0 + seconds(static_cast<double>(i) * period_wall_s));
      if (stop.stop_requested()) {
        summary_.stopped = true;
        return;
      }
      if (take_run_complete()) {
        return;
      }
      take_inputs();
      if (!pending_.empty()) {
        latest = pending_.back();
        pending_.clear();
      }
      const double age_s =
          latest ? std::chrono::duration<double>(Clock::now() - latest->received).count() * s_.dynamics.real_time_factor
                 : std::numeric_limits<double>::infinity();
      const std::uint64_t tick = latest ? latest->tick : 0;
      last_tick_ = tick;
      control(tick, latest.value_or(Input{}), age_s <= s_.controller.stale_estimate_timeout_s, age_s);
    }
  }

  void set_mode(ControlMode next, std::uint64_t k, const std::string& why) {
    if (next == mode_) {
      return;
    }
    const std::string text = std::string("control mode ") + std::string(control_mode_name(mode_)) + " -> " +
                             std::string(control_mode_name(next)) + ": " + why;
    const double t = schedule_.time_of(k);
    if (next == ControlMode::safe || mode_ == ControlMode::safe) {
      log_.warn("tick {}: {}", k, text);
      io_.event_out.write(make_mode_change(next == ControlMode::safe ? ServiceMode::running : ServiceMode::safe,
                                           next == ControlMode::safe ? ServiceMode::safe : ServiceMode::running, text,
                                           k, t));
    } else {
      log_.info("tick {}: {}", k, text);
      io_.event_out.write(make_event(EventKind::info, Severity::info, EventCode::mode_change, text, k, t));
    }
    if (next == ControlMode::safe) {
      ++summary_.safe_entries;
      resume_mode_ = mode_;
    }
    mode_ = next;
  }

  /// One control tick: the mode, the law, the command, the wheel copy.
  void control(std::uint64_t k, const Input& in, bool fresh, double age_s) {
    if (!fresh) {
      ++summary_.stale_inputs;
      set_mode(ControlMode::safe, k, std::isfinite(age_s) ? fmt::format("input {:.3f} s old", age_s) : "no input yet");
    } else {
      ++summary_.inputs_used;
      if (mode_ == ControlMode::safe) {
        set_mode(resume_mode_, k, "fresh input");
      }
      // The rate must be below the exit rate with its uncertainty: a filter's cold start (ω̂ = 0
      // with a large σ) does not end the detumble.
      const double rate_bound = in.omega_BN_B.norm() + in.rate_sigma_rad_s;
      if (mode_ == ControlMode::detumble && rate_bound < s_.controller.detumble_exit_rate_rad_s) {
        set_mode(ControlMode::pointing, k,
                 fmt::format("|omega| {:.5f} + sigma {:.5f} rad/s", in.omega_BN_B.norm(), in.rate_sigma_rad_s));
        summary_.pointing_start_s = schedule_.time_of(k);
      }
    }
    Eigen::VectorXd wheel_torques = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(wheels_.size()));
    if (mode_ != ControlMode::safe) {
      const Eigen::Vector3d u = mode_ == ControlMode::detumble
                                    ? law_.detumble_torque(in.omega_BN_B)
                                    : law_.pointing_torque(in.q_BN, in.omega_BN_B, wheels_.h_wheels_B());
      wheel_torques = law_.allocate(u).wheel_torques_N_m;
      if (mode_ == ControlMode::pointing) {
        summary_.last_error_angle_rad = physics::angle_between(s_.controller.target_q_RN, in.q_BN);
      }
    }
    ActuatorCommand c;
    c.header.tick = k;
    c.header.sim_time_s = schedule_.time_of(k);
    c.apply_tick = k;
    c.wheel_torques = wheel_torques;
    if (io_.command_out.write(c)) {
      ++summary_.commands_published;
    } else {
      log_.error("tick {}: the command failed validation or could not be sent", k);
    }
    // The dynamics holds this command for one control period, tick by tick.
    for (std::uint64_t i = 0; i < control_every_; ++i) {
      wheels_.advance(wheels_.feasible(wheel_torques, schedule_.tick_s()).torques_N_m, schedule_.tick_s());
    }
    if (++control_count_ % status_every_ == 0) {
      publish_status(mode_ == ControlMode::safe ? ServiceMode::safe : ServiceMode::running);
    }
    log_.debug("tick {}: mode {}, input tick {}, |omega| {:.5f}", k, control_mode_name(mode_), in.tick,
               in.omega_BN_B.norm());
  }

  void publish_status(ServiceMode mode) {
    const bus::ReaderStats in = io_.input_stats();
    messages::ServiceStatus status;
    status.header.tick = last_tick_;
    status.header.sim_time_s = schedule_.time_of(last_tick_);
    status.mode = mode;
    status.heartbeat = ++heartbeat_;
    status.ticks = control_count_;
    status.samples_published = io_.command_out.stats().published;
    status.samples_received = in.accepted;
    status.samples_rejected = in.rejected_total() + summary_.inputs_out_of_order + summary_.inputs_bad_time;
    status.deadlines_missed = summary_.stale_inputs + summary_.lockstep_timeouts;
    io_.status_out.write(status);
  }

  const core::SimScenario& s_;
  spdlog::logger& log_;
  Endpoints& io_;
  const core::TickSchedule schedule_;
  const std::uint64_t control_every_;
  const std::uint64_t estimate_every_;
  const std::uint64_t status_every_;  // in control ticks
  const AttitudeControlLaw law_;
  physics::ReactionWheels wheels_;
  ControlMode mode_ = ControlMode::detumble;
  ControlMode resume_mode_ = ControlMode::detumble;
  std::deque<Input> pending_;       // received, not yet due
  std::optional<Input> last_used_;  // the input of the last control tick
  std::optional<std::uint64_t> rejoin_tick_;  // ControllerOptions::rejoin_tick
  bool heard_input_ = false;        // the first input has come (joined_at), or a rejoin tick says where to start
  bool received_any_ = false;
  std::uint64_t last_received_tick_ = 0;
  std::uint64_t last_tick_ = 0;
  std::uint64_t control_count_ = 0;
  std::uint64_t heartbeat_ = 0;
  ControllerSummary summary_;
};

bool ControlModeCodec::from(const core::Json& in, ControlMode& mode) {
  for (const ControlMode m : {ControlMode::detumble, ControlMode::pointing, ControlMode::safe}) {
    if (in.is_string() && in.get<std::string>() == control_mode_name(m)) {
      mode = m;
      return true;
    }
  }
  return false;
}

core::Json to_json(const ControllerSummary& s) { return core::write_fields(s); }

ControllerService::ControllerService(const core::SimScenario& scenario, const bus::Bus& bus,
                                     std::shared_ptr<spdlog::logger> log, ControllerOptions options)
    : scenario_(scenario), log_(std::move(log)), options_(options) {
  // Fails early (std::invalid_argument) if the wheels cannot control three axes.
  const AttitudeControlLaw probe(scenario_.controller, scenario_.spacecraft.inertia_B, wheel_models(scenario_));
  endpoints_ = std::make_unique<Endpoints>(Endpoints{
      bus.writer<ActuatorCommand>(), bus.writer<messages::ServiceStatus>(), bus.writer<messages::Event>(),
      bus.reader<messages::Event>(warn_on_reject<messages::Event>(log_, "qvsim/event")), std::nullopt, std::nullopt});
  if (scenario_.controller.use_truth) {
    endpoints_->state_in.emplace(
        bus.reader<messages::TruthState>(warn_on_reject<messages::TruthState>(log_, "qvsim/state")));
  } else {
    endpoints_->estimate_in.emplace(
        bus.reader<messages::AttitudeEstimate>(warn_on_reject<messages::AttitudeEstimate>(log_, "qvsim/estimate")));
  }
}

ControllerService::~ControllerService() = default;

ControllerSummary ControllerService::run(std::stop_token stop) {
  Run run(scenario_, *log_, *endpoints_, options_);
  return run.run(stop);
}

}  // namespace qvsim::services
