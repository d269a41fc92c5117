#pragma once
// A small Recording and its Series built in memory, field by field, for the tests of what
// libs/report writes (report/tables.hpp's CSVs, report.json, summary.md): every value is chosen
// here, so a written file can be checked cell by cell against the numbers below. (The figures'
// computation from a real file is tests/report/figures_test.cpp's, on report_recordings.hpp.)
//
//   truth      ticks 0, 1, 2 (kTick_s apart): q_BN a rotation of 0.1·k rad about ẑ, ω = (0, 0, 1),
//              h_wheels = 0.01·k·(1, 2, 3), E = 1.5 + 0.1·k J, H_N = (0.001·k, 0, 3)
//   estimate   ticks 0 and 2 (2 a prediction), NIS 2.5 + k with 3 dof
//   command    ticks 0 (two wheels) and 1 (three wheels)
//   event      one of each Severity (info, warning, error, fatal) from services, the warning's text
//              with a comma, quotes and a line break, the error's with a line break only; from the
//              launcher a kill of the estimator between its estimates of ticks 0 and 2 ("crash"),
//              its restart, and a skipped kill ("late"): every EventKind once or more
//   fault      one FaultCommand of each FaultKind, fault_id 10 + kind
//   channels   qvsim/state, qvsim/estimate and a foreign topic whose name needs quoting in CSV
//   series     drifts (E − E₀)/E₀ and |H − H₀|/|H₀| of the truth above, pointing 0.3, 0.2, 0.1 rad;
//              attitude error at ticks 0 (|δθ| 0.01) and 2 (|δθ| 0.02, one σ unknown: NaN);
//              residuals of sensors 1 (tick 0) and 2 (ticks 0 and 2)
// A run stopped early: only what has a tick ≤ last_tick is there (the faults are all at tick 1).
// Publish time of a sample of tick k: kWall0_ns + k·100 ms + its offset; receipt 1 ms later.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "messages/event_codes.hpp"
#include "messages/fault_command.hpp"
#include "report/data.hpp"
#include "report/figures.hpp"

namespace qvsim::report_test {

inline constexpr double kTick_s = 0.1;
inline constexpr std::int64_t kWall0_ns = 1'700'000'000'000'000'000;
inline constexpr std::int64_t kMs_ns = 1'000'000;

/// The recording and its series; not copyable, since the series points into the recording.
class ByHand final {
 public:
  explicit ByHand(std::uint64_t last_tick = 2) : last_tick_(last_tick) {
    if (last_tick > 2) {
      throw std::invalid_argument("ByHand: ticks 0..2 only");
    }
    fill_recording();
    fill_series();
  }
  ByHand(const ByHand&) = delete;
  ByHand& operator=(const ByHand&) = delete;

  report::Recording recording;
  report::Series series;

  static Eigen::Quaterniond truth_q(std::uint64_t tick) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * static_cast<double>(tick), Eigen::Vector3d::UnitZ()));
  }
  static double energy_J(std::uint64_t tick) { return 1.5 + 0.1 * static_cast<double>(tick); }
  static Eigen::Vector3d H_N(std::uint64_t tick) { return {0.001 * static_cast<double>(tick), 0.0, 3.0}; }
  static std::int64_t publish_ns(std::uint64_t tick, std::int64_t offset_ms) {
    return kWall0_ns + static_cast<std::int64_t>(tick) * 100 * kMs_ns + offset_ms * kMs_ns;
  }

 private:
  template <class T>
  static report::Received<T> received(T sample, std::uint64_t tick, std::int64_t offset_ms, const char* source) {
    sample.header.seq = tick + 1;
    sample.header.tick = tick;
    sample.header.sim_time_s = static_cast<double>(tick) * kTick_s;
    sample.header.wall_time_ns = publish_ns(tick, offset_ms);
    sample.header.source = source;
    const auto publish = static_cast<std::uint64_t>(sample.header.wall_time_ns);
    return {std::move(sample), publish + static_cast<std::uint64_t>(kMs_ns), publish};
  }

  static messages::Event event(messages::EventKind kind, messages::Severity severity, std::uint32_t code,
                               std::string text) {
    messages::Event e;
    e.kind = kind;
    e.severity = severity;
    e.code = code;
    e.text = std::move(text);
    return e;
  }

  void fill_recording() {
    using messages::EventKind;
    using messages::Severity;
    recording.file = "by_hand.mcap";
    for (std::uint64_t k = 0; k <= last_tick_; ++k) {
      messages::TruthState x;
      x.q_BN = truth_q(k);
      x.omega_BN_B = Eigen::Vector3d(0.0, 0.0, 1.0);
      x.h_wheels_B = 0.01 * static_cast<double>(k) * Eigen::Vector3d(1.0, 2.0, 3.0);
      x.energy_J = energy_J(k);
      x.H_N = H_N(k);
      recording.truth.push_back(received(x, k, 0, "dynamics"));
    }
    for (const std::uint64_t k : kEstimateTicks) {
      if (k > last_tick_) {
        break;
      }
      messages::AttitudeEstimate e;
      e.q_BN = Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX())) * truth_q(k);
      e.omega_BN_B = Eigen::Vector3d(1e-3 * static_cast<double>(k), 0.0, 1.0);
      e.gyro_bias_B = Eigen::Vector3d(1e-5, -2e-5, 3e-5 * static_cast<double>(k));
      e.is_prediction = k == 2;
      e.last_nis = 2.5 + static_cast<double>(k);
      e.nis_dof = 3;
      recording.estimates.push_back(received(e, k, 2, "estimator"));
    }
    for (std::uint64_t k = 0; k <= std::min<std::uint64_t>(last_tick_, 1); ++k) {
      messages::ActuatorCommand c;
      c.apply_tick = k + 1;
      c.torque_B = static_cast<double>(k + 1) * Eigen::Vector3d(0.1, -0.2, 0.3);
      c.wheel_torques = k == 0 ? Eigen::VectorXd(Eigen::Vector2d(0.01, 0.02))
                               : Eigen::VectorXd(Eigen::Vector3d(0.03, 0.04, 0.05));
      recording.commands.push_back(received(c, k, 3, "controller"));
    }

    messages::Event running = event(EventKind::mode_change, Severity::info, 0, "running");
    running.new_mode = messages::ServiceMode::running;
    recording.events.push_back(received(running, 0, 5, "dynamics"));
    recording.events.push_back(received(
        event(EventKind::info, Severity::warning, 7, "NIS high, \"3 sigma\"\nsecond line"), 1, 5, "estimator"));
    recording.events.push_back(
        received(event(EventKind::error, Severity::error, 9, "lost estimate\nsince tick 0"), 1, 6, "controller"));
    const auto code = [](messages::EventCode c) { return messages::code_value(c); };
    recording.events.push_back(received(event(EventKind::fault, Severity::warning, code(messages::EventCode::injected),
                                              "fault 'crash': kill (SIGKILL) estimator at sim 0.10 s"),
                                        1, 50, "launcher"));
    recording.events.push_back(received(event(EventKind::resumed, Severity::info, code(messages::EventCode::restarted),
                                              "estimator restarted (restart 1)"),
                                        1, 70, "launcher"));
    recording.events.push_back(received(event(EventKind::fault, Severity::warning, code(messages::EventCode::injected),
                                              "fault 'late': kill sensors skipped: not running"),
                                        2, 10, "launcher"));
    recording.events.push_back(
        received(event(EventKind::fault, Severity::fatal, 11, "integrator failed"), 2, 20, "dynamics"));

    for (std::uint32_t i = 0; messages::is_known(static_cast<messages::FaultKind>(i)); ++i) {
      recording.faults.push_back(received(fault(static_cast<messages::FaultKind>(i)), 1, 30, "operator"));
    }

    std::erase_if(recording.events, [&](const auto& e) { return e.sample.header.tick > last_tick_; });

    recording.channels[1] = tally("qvsim/state", "qvsim::TruthState", recording.truth);
    recording.channels[1].id = bus::TopicId::state;
    recording.channels[2] = tally("qvsim/estimate", "qvsim::AttitudeEstimate", recording.estimates);
    recording.channels[2].id = bus::TopicId::estimate;
    recording.channels[3] = tally("other,\"telemetry\"", "", recording.truth);  // not a qvsim topic:
    recording.channels[3].messages = 1;                                           // counted, not decoded
    recording.channels[3].kept = 0;
    recording.channels[3].latency_ms = {0.25};
    recording.messages = recording.truth.size() + recording.estimates.size() + recording.commands.size() +
                         recording.events.size() + recording.faults.size() + 1 + 1;  // + foreign + rejected
    recording.rejected_count = 1;
    recording.rejected.push_back({"qvsim/event", 1234, 7, 42, "decodes but is invalid: bad_text (text)"});
    recording.metadata.push_back({"qvsim.versions", {{"qvsim", "by-hand"}}});
    recording.metadata.push_back({"qvsim.recorder", {{"qvsim/state.received", "3"}}});
    recording.chunks = 1;
    recording.status.complete = true;
    recording.status.file_size = 4096;
    recording.status.valid_bytes = 4096;
  }

  /// A fault of `kind` with the fields it reads set (messages/fault_command.hpp), the others 0 or "".
  static messages::FaultCommand fault(messages::FaultKind kind) {
    using messages::FaultKind;
    messages::FaultCommand f;
    f.kind = kind;
    f.fault_id = 10 + static_cast<std::uint64_t>(kind);
    f.target = "sensors";
    f.topic = messages::is_topic_fault(kind) || kind == FaultKind::clear ? "qvsim/measurement/vector" : "";
    f.peer = kind == FaultKind::loss ? "controller" : "";
    const bool probability = kind == FaultKind::drop || kind == FaultKind::duplicate || kind == FaultKind::reorder ||
                             kind == FaultKind::loss;
    f.probability = probability ? 0.25 : 0.0;
    f.delay_s = kind == FaultKind::delay ? 0.2 : 0.0;
    f.restart_after_s = kind == FaultKind::kill ? 3.0 : 0.0;
    f.start_tick = 100 + static_cast<std::uint64_t>(kind);
    f.duration_ticks = 50;
    return f;
  }

  /// A channel that kept every one of `samples` (the receipt times theirs), each 1 ms late.
  template <class T>
  static report::ChannelTally tally(std::string topic, std::string schema,
                                    const std::vector<report::Received<T>>& samples) {
    report::ChannelTally c;
    c.topic = std::move(topic);
    c.schema_name = std::move(schema);
    c.message_encoding = "cdr";
    c.messages = samples.size();
    c.kept = samples.size();
    c.first_log_time_ns = samples.front().log_time_ns;
    c.last_log_time_ns = samples.back().log_time_ns;
    c.latency_ms.assign(samples.size(), 1.0);
    return c;
  }

  void fill_series() {
    const double e0 = energy_J(0);
    const double h0 = H_N(0).norm();
    const double pointing[] = {0.3, 0.2, 0.1};
    for (std::size_t k = 0; k < recording.truth.size(); ++k) {
      series.truth.push_back({&recording.truth[k], (energy_J(k) - e0) / e0, (H_N(k) - H_N(0)).norm() / h0,
                              pointing[k]});
    }
    for (const auto& e : recording.estimates) {
      series.estimates.push_back(&e);
    }
    for (const auto& c : recording.commands) {
      series.commands.push_back(&c);
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    series.attitude_error.push_back({0, 0.0, {0.006, 0.008, 0.0}, {0.03, 0.03, 0.03}, 0.01});
    series.residuals.push_back({0, 0.0, 1, {1e-3, 0.0, 0.0}, 0.002});
    series.residuals.push_back({0, 0.0, 2, {3e-3, -4e-3, 0.0}, 0.01});
    if (last_tick_ >= 2) {
      series.attitude_error.push_back({2, 0.2, {0.0, 0.0, -0.02}, {nan, 0.03, 0.01}, 0.02});
      series.residuals.push_back({2, 0.2, 2, {0.0, 0.0, 5e-3}, 0.01});
    }
    series.measurements_without_estimate = 1;
  }

  static constexpr std::uint64_t kEstimateTicks[] = {0, 2};
  std::uint64_t last_tick_;
};

}  // namespace qvsim::report_test
