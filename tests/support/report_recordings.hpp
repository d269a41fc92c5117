#pragma once
// A synthetic recording for the `qvsim report` tests, written with McapWriter and
// bus::encode_cdr the way docs/recording.md describes (with the real IDL as every channel's schema),
// whose every figure is known analytically:
//
//   truth      every tick 0..last_tick (tick_s apart): q_BN(t) = exp(spin·t ẑ) from identity, ω = spin ẑ
//              (a pure spin about a principal axis), E_k = E₀(1 + energy_slope·k),
//              H_N,k = (momentum_slope·k, 0, I_z·spin); latency of the k-th state message
//              ((37 k) mod n + 1) µs, a permutation of 1..n µs (n = last_tick + 1, not a multiple of 37);
//              log time wall_start + k·wall_step exactly.
//   estimate   every estimate_every ticks: q̂ = exp(error_N) ⊗ q, so δθ_B = log(q̂⁻¹ ⊗ q) = −R(q)ᵀ error_N;
//              covariance diag(σ_x², σ_y², σ_z², 1e-6, 1e-6, 1e-6); latency 2 ms, the last one 50 ms.
//              At duplicate_tick a wrong estimate (0.5 rad off) is received first and the right one
//              after it, so "the last received counts" matters.
//   command    on estimate ticks; header.seq skips one value (one sequence gap).
//   vector     every measurement_every ticks, sensors 1 and 2: b_B = R(q̂)ᵀ r_N + β, so the residual
//              against the estimate is exactly β; one more of sensor 1 at tick orphan_tick, where there is
//              no estimate.
//   event      three valid (two from "dynamics", one from "estimator") and one with an empty text
//              (invalid: bad_text).
//   fault      one FaultCommand.
//   gyro       one valid sample and one 5-byte message that does not decode.
//   other      two messages on a topic that is not a qvsim topic.
//   metadata   "qvsim.scenario" {yaml} when scenario_yaml is set, "qvsim.versions", and at close
//              "qvsim.recorder".
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <Eigen/Geometry>

#include "bus/cdr_codec.hpp"
#include "bus/idl_schema.hpp"
#include "bus/topics.hpp"
#include "mcap/mcap_writer.hpp"
#include "temp_dir.hpp"

namespace qvsim::report_test {

using TempDir = test_support::TempDir;

/// Copies the first `bytes` bytes of `from` to `to`: a recording cut short.
inline void copy_prefix(const std::filesystem::path& from, const std::filesystem::path& to, std::uintmax_t bytes) {
  std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(to, bytes);
}

struct Sensor final {
  std::uint32_t id = 0;
  Eigen::Vector3d r_N;
  Eigen::Vector3d bias_B;
  double sigma = 0.0;
};

struct Synthetic final {
  double tick_s = 0.01;
  std::uint64_t last_tick = 1000;
  std::uint64_t estimate_every = 10;
  std::uint64_t measurement_every = 100;
  std::uint64_t duplicate_tick = 500;
  std::uint64_t orphan_tick = 55;
  std::uint64_t skipped_command_seq = 50;
  double spin_rad_s = 2.0 * 2.0 * std::numbers::pi / 10.0;  // two turns in 10 s
  Eigen::Vector3d inertia_B = Eigen::Vector3d(10.0, 12.0, 8.0);
  Eigen::Vector3d error_N = Eigen::Vector3d(0.006 * std::cos(0.3), 0.006 * std::sin(0.3), 0.008);  // |·| = 0.01 rad
  Eigen::Vector3d sigma_B = Eigen::Vector3d(0.001, 0.01, 0.002);  // 3σ: 0.003 < 0.006 amplitude, all, none
  double energy_slope = 1e-7;
  double momentum_slope = 1e-6;
  std::int64_t wall_start_ns = 1'700'000'000'000'000'000;
  std::int64_t wall_step_ns = 5'000'000;
  std::vector<Sensor> sensors = {{1, {1.0, 0.0, 0.0}, {0.001, 0.0, 0.0}, 0.001},
                                 {2, {0.0, 1.0, 0.0}, {0.0, 0.0, -0.002}, 0.003}};
  std::string scenario_yaml;  ///< "" = no qvsim.scenario metadata
  std::uint64_t split_size_bytes = 0;  ///< > 0: written as a split recording (FILE, FILE_001, ...)

  double t(std::uint64_t tick) const { return static_cast<double>(tick) * tick_s; }
  Eigen::Quaterniond truth_q(std::uint64_t tick) const {
    return Eigen::Quaterniond(Eigen::AngleAxisd(spin_rad_s * t(tick), Eigen::Vector3d::UnitZ()));
  }
  Eigen::Quaterniond estimate_q(std::uint64_t tick) const {
    return Eigen::Quaterniond(Eigen::AngleAxisd(error_N.norm(), error_N.normalized())) * truth_q(tick);
  }
  /// The attitude error the report must find at `tick`.
  Eigen::Vector3d expected_dtheta_B(std::uint64_t tick) const {
    return -(truth_q(tick).toRotationMatrix().transpose() * error_N);
  }
  double energy0_J() const { return 0.5 * inertia_B.z() * spin_rad_s * spin_rad_s; }
  std::uint64_t truth_count() const { return last_tick + 1; }
  std::uint64_t estimate_ticks() const { return last_tick / estimate_every + 1; }
  std::uint64_t measurement_ticks() const { return last_tick / measurement_every + 1; }
};

namespace detail {

inline messages::Header header(std::uint64_t seq, std::uint64_t tick, double t, std::int64_t wall_ns,
                               const char* source) {
  messages::Header h;
  h.seq = seq;
  h.tick = tick;
  h.sim_time_s = t;
  h.wall_time_ns = wall_ns;
  h.source = source;
  return h;
}

class Out final {
 public:
  explicit Out(const std::filesystem::path& path, std::uint64_t split_size_bytes = 0)
      : writer_(path, options(split_size_bytes)) {}

  template <class T>
  void put(const T& sample, std::uint64_t log_ns) {
    const bus::TopicId id = bus::TopicOf<T>::id;
    raw(channel(id), static_cast<std::uint32_t>(sample.header.seq), log_ns,
        static_cast<std::uint64_t>(sample.header.wall_time_ns), bus::encode_cdr(sample));
  }
  void raw(mcap::ChannelId channel, std::uint32_t seq, std::uint64_t log_ns, std::uint64_t publish_ns,
           const std::vector<std::uint8_t>& data) {
    writer_.write_message(channel, seq, log_ns, publish_ns, data);
  }
  mcap::ChannelId channel(bus::TopicId id) {
    // The real IDL, so that Foxglove's libraries decode the file too (tests/deploy).
    const mcap::SchemaId schema = writer_.add_omgidl_schema(std::string(bus::type_name(id)), bus::idl_schema_text());
    return writer_.add_channel(std::string(bus::topic_name(id)), schema, "cdr");
  }
  mcap::ChannelId foreign_channel() { return writer_.add_channel("other/telemetry", 0, "json"); }
  mcap::McapWriter& writer() { return writer_; }

 private:
  static mcap::WriterOptions options(std::uint64_t split_size_bytes) {
    mcap::WriterOptions o;
    o.split_size_bytes = split_size_bytes;
    o.fsync = false;
    o.chunk_size_bytes = 64 * 1024;  // several chunks, so a cut file keeps a valid prefix
    o.flush_period = std::chrono::hours(1);
    return o;
  }
  mcap::McapWriter writer_;
};

}  // namespace detail

inline void write_synthetic(const std::filesystem::path& path, const Synthetic& s) {
  using detail::header;
  detail::Out out(path, s.split_size_bytes);
  if (!s.scenario_yaml.empty()) {
    out.writer().write_metadata("qvsim.scenario", {{"yaml", s.scenario_yaml}});
  }
  out.writer().write_metadata("qvsim.versions", {{"qvsim", "synthetic"}});
  const mcap::ChannelId foreign = out.foreign_channel();
  const std::uint64_t n = s.truth_count();
  std::uint64_t estimate_seq = 0;
  std::uint64_t command_seq = 0;
  std::uint64_t vector_seq = 0;
  std::uint64_t estimates_written = 0;
  for (std::uint64_t k = 0; k <= s.last_tick; ++k) {
    const std::uint64_t log = static_cast<std::uint64_t>(s.wall_start_ns + static_cast<std::int64_t>(k) * s.wall_step_ns);
    const double t = s.t(k);
    messages::TruthState x;
    const std::uint64_t latency_ns = ((37 * k) % n + 1) * 1000;
    x.header = header(k + 1, k, t, static_cast<std::int64_t>(log - latency_ns), "dynamics");
    x.q_BN = s.truth_q(k);
    x.omega_BN_B = Eigen::Vector3d(0.0, 0.0, s.spin_rad_s);
    x.h_wheels_B = Eigen::Vector3d(1e-4 * static_cast<double>(k), -0.02, 0.03);
    x.energy_J = s.energy0_J() * (1.0 + s.energy_slope * static_cast<double>(k));
    x.H_N = Eigen::Vector3d(s.momentum_slope * static_cast<double>(k), 0.0, s.inertia_B.z() * s.spin_rad_s);
    out.put(x, log);

    const auto measure = [&](const Sensor& sensor, const Eigen::Quaterniond& q_hat) {
      messages::VectorMeasurement m;
      m.header = header(++vector_seq, k, t, static_cast<std::int64_t>(log + 500'000), "sensors");
      m.sensor_id = sensor.id;
      m.r_N = sensor.r_N;
      m.sigma = sensor.sigma;
      m.b_B = q_hat.toRotationMatrix().transpose() * sensor.r_N + sensor.bias_B;
      out.put(m, log + 700'000);
    };
    if (k % s.measurement_every == 0) {
      for (const Sensor& sensor : s.sensors) {
        measure(sensor, s.estimate_q(k));
      }
    }
    if (k == s.orphan_tick) {
      measure(s.sensors.front(), s.estimate_q(k));
    }
    if (k % s.estimate_every == 0) {
      const auto estimate = [&](const Eigen::Quaterniond& q_hat, std::uint64_t log_ns) {
        messages::AttitudeEstimate e;
        ++estimates_written;
        const bool last = k == s.last_tick;
        e.header = header(++estimate_seq, k, t, static_cast<std::int64_t>(log_ns - (last ? 50'000'000 : 2'000'000)),
                          "estimator");
        e.q_BN = q_hat;
        e.omega_BN_B = Eigen::Vector3d(1e-4, 0.0, s.spin_rad_s);
        Eigen::VectorXd variances(6);
        variances << s.sigma_B.cwiseAbs2(), 1e-6, 1e-6, 1e-6;
        e.covariance = variances.asDiagonal();
        out.put(e, log_ns);
      };
      if (k == s.duplicate_tick) {
        estimate(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX())) * s.truth_q(k), log + 1'000'000);
      }
      estimate(s.estimate_q(k), log + 1'500'000);

      messages::ActuatorCommand c;
      ++command_seq;
      if (command_seq == s.skipped_command_seq) {
        ++command_seq;
      }
      c.header = header(command_seq, k, t, static_cast<std::int64_t>(log + 1'800'000), "controller");
      c.apply_tick = k + 1;
      c.torque_B = Eigen::Vector3d::Zero();
      c.wheel_torques = Eigen::Vector3d(0.01, -0.02, 0.03);
      out.put(c, log + 2'000'000);
    }
    if (k == 100 || k == 400 || k == 900) {
      messages::Event e;
      e.header = header(k == 900 ? 2 : 1, k, t, static_cast<std::int64_t>(log), k == 400 ? "estimator" : "dynamics");
      e.kind = k == 100 ? messages::EventKind::mode_change : messages::EventKind::info;
      e.old_mode = messages::ServiceMode::starting;
      e.new_mode = k == 100 ? messages::ServiceMode::running : messages::ServiceMode::starting;
      e.text = k == 900 ? "run complete, \"quoted\", with commas" : "event at tick " + std::to_string(k);
      out.put(e, log + 100'000);
    }
    if (k == 600) {
      messages::Event bad;
      bad.header = header(7, k, t, static_cast<std::int64_t>(log), "controller");
      bad.text = "";  // invalid: an event must say something
      out.put(bad, log + 100'000);
      messages::FaultCommand f;
      f.header = header(1, k, t, static_cast<std::int64_t>(log), "operator");
      f.fault_id = 42;
      f.target = "sensors";
      f.topic = "qvsim/measurement/vector";
      f.kind = messages::FaultKind::drop;
      f.probability = 0.5;
      f.start_tick = 600;
      f.duration_ticks = 100;
      out.put(f, log + 200'000);
      messages::GyroMeasurement g;
      g.header = header(1, k, t, static_cast<std::int64_t>(log), "sensors");
      g.omega_m_B = x.omega_BN_B;
      out.put(g, log + 300'000);
      out.raw(out.channel(bus::TopicId::gyro_measurement), 2, log + 400'000, log, {0x00, 0x01, 0x00, 0x00, 0x07});
      out.raw(foreign, 1, log + 500'000, log, {'{', '}'});
      out.raw(foreign, 2, log + 600'000, log, {'{', '}'});
    }
  }
  out.writer().write_metadata("qvsim.recorder", {{"qvsim/state.received", std::to_string(n)}, {"qvsim/state.lost", "0"}});
  out.writer().close();
}

}  // namespace qvsim::report_test
