#include "report/tables.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "report/fault_recovery.hpp"

namespace qvsim::report {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 180.0 / std::numbers::pi;

/// messages' name of a value (one vocabulary); the number for one it does not know (a newer
/// writer, a corrupted sample), so that the report still shows it.
template <class E>
std::string name_or_number(E value, const char* name) {
  return name != nullptr ? std::string(name) : std::to_string(static_cast<std::uint32_t>(value));
}

// A CSV file being written: cells separated by commas, rows by newlines.
class Csv final {
 public:
  Csv(const fs::path& path, std::string_view header) : path_(path), out_(path) {
    out_ << header << '\n';
  }
  Csv& operator<<(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", x);
    return cell(std::isfinite(x) ? buf : (std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf")));
  }
  Csv& operator<<(std::uint64_t n) { return cell(std::to_string(n)); }
  Csv& operator<<(std::uint32_t n) { return cell(std::to_string(n)); }
  Csv& operator<<(const Eigen::Vector3d& v) { return *this << v.x() << v.y() << v.z(); }
  /// A text cell, quoted when it holds a comma, quote or line break.
  Csv& text(std::string_view s) {
    if (s.find_first_of(",\"\r\n") == std::string_view::npos) {
      return cell(s);
    }
    std::string q = "\"";
    for (const char c : s) {
      q += c == '"' ? "\"\"" : std::string(1, c);
    }
    return cell(q + "\"");
  }
  void end_row() {
    out_ << '\n';
    first_ = true;
  }
  void close() {
    out_.close();
    if (!out_) {
      throw std::runtime_error("cannot write " + path_.string());
    }
  }

 private:
  Csv& cell(std::string_view s) {
    out_ << (first_ ? "" : ",") << s;
    first_ = false;
    return *this;
  }
  fs::path path_;
  std::ofstream out_;
  bool first_ = true;
};

Eigen::Vector3d xyz(const physics::Quat& q) { return q.vec(); }

void write_truth(const fs::path& dir, const Series& s) {
  Csv csv(dir / "truth.csv",
          "tick,t_s,qx,qy,qz,qw,wx,wy,wz,hx,hy,hz,energy_J,HNx,HNy,HNz,H_norm,energy_drift,momentum_drift,pointing_deg");
  for (const TruthRow& row : s.truth) {
    const messages::TruthState& x = row.state->sample;
    csv << x.header.tick << x.header.sim_time_s << xyz(x.q_BN) << x.q_BN.w() << x.omega_BN_B << x.h_wheels_B
        << x.energy_J << x.H_N << x.H_N.norm() << row.energy_drift << row.momentum_drift
        << row.pointing_error_rad * kDeg;
    csv.end_row();
  }
  csv.close();
}

void write_estimates(const fs::path& dir, const Series& s) {
  Csv csv(dir / "estimate.csv", "tick,t_s,qx,qy,qz,qw,wx,wy,wz,bx,by,bz,is_prediction,last_nis,nis_dof");
  for (const auto* e : s.estimates) {
    const messages::AttitudeEstimate& x = e->sample;
    csv << x.header.tick << x.header.sim_time_s << xyz(x.q_BN) << x.q_BN.w() << x.omega_BN_B << x.gyro_bias_B
        << std::uint32_t{x.is_prediction} << x.last_nis << x.nis_dof;
    csv.end_row();
  }
  csv.close();
}

void write_attitude_error(const fs::path& dir, const Series& s) {
  Csv csv(dir / "attitude_error.csv", "tick,t_s,ex_deg,ey_deg,ez_deg,s3x_deg,s3y_deg,s3z_deg,angle_deg");
  for (const AttitudeErrorRow& row : s.attitude_error) {
    csv << row.tick << row.t_s << Eigen::Vector3d(row.dtheta_B * kDeg) << Eigen::Vector3d(row.sigma3_B * kDeg)
        << row.angle_rad * kDeg;
    csv.end_row();
  }
  csv.close();
}

void write_commands(const fs::path& dir, const Series& s) {
  Eigen::Index wheels = 0;
  for (const auto* c : s.commands) {
    wheels = std::max(wheels, c->sample.wheel_torques.size());
  }
  std::string header = "tick,apply_tick,t_s,tau_x,tau_y,tau_z";
  for (Eigen::Index i = 1; i <= wheels; ++i) {
    header += ",wheel_" + std::to_string(i);
  }
  Csv csv(dir / "commands.csv", header);
  for (const auto* c : s.commands) {
    const messages::ActuatorCommand& x = c->sample;
    csv << x.header.tick << x.apply_tick << x.header.sim_time_s << x.torque_B;
    for (Eigen::Index i = 0; i < wheels; ++i) {
      csv << (i < x.wheel_torques.size() ? x.wheel_torques[i] : std::nan(""));
    }
    csv.end_row();
  }
  csv.close();
}

void write_residuals(const fs::path& dir, const Series& s) {
  Csv csv(dir / "residuals.csv", "tick,t_s,sensor_id,rx,ry,rz,norm,sigma");
  for (const ResidualRow& row : s.residuals) {
    csv << row.tick << row.t_s << row.sensor_id << row.r_B << row.r_B.norm() << row.sigma;
    csv.end_row();
  }
  csv.close();
}

void write_latency(const fs::path& dir, const Recording& r) {
  Csv csv(dir / "latency.csv", "topic,latency_ms");
  for (const auto& [id, c] : r.channels) {
    for (const double ms : c.latency_ms) {
      csv.text(c.topic) << ms;
      csv.end_row();
    }
  }
  csv.close();
}

void write_events(const fs::path& dir, const Recording& r) {
  Csv csv(dir / "events.csv", "t_s,tick,source,kind,severity,code,old_mode,new_mode,text");
  for (const auto& e : r.events) {
    const messages::Event& x = e.sample;
    const bool mode_change = x.kind == messages::EventKind::mode_change;
    csv << x.header.sim_time_s << x.header.tick;
    csv.text(x.header.source).text(report::event_kind_name(x.kind)).text(report::severity_name(x.severity)) << x.code;
    csv.text(mode_change ? report::mode_name(x.old_mode) : "")
        .text(mode_change ? report::mode_name(x.new_mode) : "")
        .text(x.text);
    csv.end_row();
  }
  csv.close();
}

void write_faults(const fs::path& dir, const Recording& r) {
  Csv csv(dir / "faults.csv",
          "t_s,tick,source,fault_id,target,topic,peer,kind,probability,delay_s,restart_after_s,start_tick,"
          "duration_ticks");
  for (const auto& f : r.faults) {
    const messages::FaultCommand& x = f.sample;
    csv << x.header.sim_time_s << x.header.tick;
    csv.text(x.header.source) << x.fault_id;
    csv.text(x.target).text(x.topic).text(x.peer).text(report::fault_kind_name(x.kind));
    csv << x.probability << x.delay_s << x.restart_after_s << x.start_tick << x.duration_ticks;
    csv.end_row();
  }
  csv.close();
}

void write_fault_recovery(const fs::path& dir, const Recording& r) {
  Csv csv(dir / "fault_recovery.csv",
          "fault,kind,target,skipped,injected_tick,injected_sim_s,back_after_s,back_sim_s,streams_back_after_s,"
          "recovered_after_s,launcher_recovered_after_s,topic,last_tick,last_sim_s,first_tick,first_sim_s,silent_s,"
          "sim_gap_s,resumed_after_s,step_sim_s");
  const double nan = std::nan("");
  for (const FaultRecovery& f : fault_recoveries(r)) {
    const auto row = [&](const StreamOutage* o) {
      csv.text(f.name).text(f.kind).text(f.target).text(f.skipped) << f.injected_tick << f.injected_sim_s;
      csv << f.back_after_s.value_or(nan) << f.back_sim_s.value_or(nan) << f.streams_back_after_s.value_or(nan)
          << f.recovered_after_s.value_or(nan) << f.launcher_recovered_after_s.value_or(nan);
      if (o) {
        csv.text(o->topic) << o->last_before.tick << o->last_before.sim_time_s;
        if (o->first_after) {
          csv << o->first_after->tick << o->first_after->sim_time_s;
        } else {
          csv.text("").text("");
        }
        csv << o->silent_s.value_or(nan) << o->sim_gap_s.value_or(nan) << o->resumed_after_s.value_or(nan)
            << o->step_sim_s;
      } else {
        csv.text("").text("").text("").text("").text("") << nan << nan << nan << nan;
      }
      csv.end_row();
    };
    if (f.streams.empty()) {
      row(nullptr);
    }
    for (const StreamOutage& o : f.streams) {
      row(&o);
    }
  }
  csv.close();
}

}  // namespace

std::string event_kind_name(messages::EventKind kind) { return name_or_number(kind, messages::event_kind_name(kind)); }
std::string severity_name(messages::Severity severity) {
  return name_or_number(severity, messages::severity_name(severity));
}
std::string mode_name(messages::ServiceMode mode) { return name_or_number(mode, messages::mode_name(mode)); }
std::string fault_kind_name(messages::FaultKind kind) {
  return name_or_number(kind, messages::is_known(kind) ? messages::fault_kind_name(kind) : nullptr);
}

std::string fault_parameter(const messages::FaultCommand& c) {
  switch (c.kind) {
    case messages::FaultKind::drop:
    case messages::FaultKind::duplicate:
    case messages::FaultKind::reorder:
    case messages::FaultKind::loss: return fmt::format("p = {:g}", c.probability);
    case messages::FaultKind::delay: return fmt::format("{:g} s", c.delay_s);
    case messages::FaultKind::kill:
      return c.restart_after_s > 0.0 ? fmt::format("restart after {:g} s", c.restart_after_s) : "restart by policy";
    default: return "";
  }
}

void write_tables(const fs::path& dir, const Recording& recording, const Series& series) {
  write_truth(dir, series);
  write_estimates(dir, series);
  write_attitude_error(dir, series);
  write_commands(dir, series);
  write_residuals(dir, series);
  write_latency(dir, recording);
  write_events(dir, recording);
  write_faults(dir, recording);
  write_fault_recovery(dir, recording);
}

}  // namespace qvsim::report
