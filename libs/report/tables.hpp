#pragma once
// The CSV files of `qvsim report` (what tools/plots/report_plots.py draws), one row per sample,
// ordered by tick, the first line the column names, "nan" for a value that does not exist.
// Angles in the plots' units (deg), everything else SI as on the wire.
//
//   truth.csv           tick,t_s,qx,qy,qz,qw,wx,wy,wz,hx,hy,hz,energy_J,HNx,HNy,HNz,H_norm,
//                       energy_drift,momentum_drift,pointing_deg
//   estimate.csv        tick,t_s,qx,qy,qz,qw,wx,wy,wz,bx,by,bz,is_prediction,last_nis,nis_dof
//   attitude_error.csv  tick,t_s,ex_deg,ey_deg,ez_deg,s3x_deg,s3y_deg,s3z_deg,angle_deg
//   commands.csv        tick,apply_tick,t_s,tau_x,tau_y,tau_z,wheel_1..wheel_N (N: most wheels of any command)
//   residuals.csv       tick,t_s,sensor_id,rx,ry,rz,norm,sigma
//   latency.csv         topic,latency_ms (every message of every channel, file order)
//   events.csv          t_s,tick,source,kind,severity,code,old_mode,new_mode,text
//   faults.csv          t_s,tick,source,fault_id,target,topic,peer,kind,probability,delay_s,restart_after_s,
//                       start_tick,duration_ticks
//   fault_recovery.csv  fault,kind,target,skipped,injected_tick,injected_sim_s,back_after_s,back_sim_s,
//                       streams_back_after_s,recovered_after_s,launcher_recovered_after_s,topic,last_tick,
//                       last_sim_s,first_tick,first_sim_s,silent_s,sim_gap_s,resumed_after_s,step_sim_s
//                       (report/fault_recovery.hpp: one row per stream of a fault's target, one with an
//                       empty topic for a fault without streams; empty cells where a sample is missing)
//
// Text fields are quoted as RFC 4180 says (Python's csv module reads them back).
#include <filesystem>
#include <string>
#include <string_view>

#include "report/data.hpp"
#include "report/figures.hpp"

namespace qvsim::report {

/// Writes every file above into `dir`; throws std::runtime_error naming a file it cannot write.
void write_tables(const std::filesystem::path& dir, const Recording& recording, const Series& series);

/// The enumerators' names ("mode_change", "warning", "running", "drop"), or the number when the
/// value is not one of them.
std::string event_kind_name(messages::EventKind kind);
std::string severity_name(messages::Severity severity);
std::string mode_name(messages::ServiceMode mode);
std::string fault_kind_name(messages::FaultKind kind);
/// The number a fault command's kind reads, as text: "p = 0.25", "0.2 s", "restart after 3 s"
/// (kill with restart_after_s 0: "restart by policy"), or "" for a kind that reads none.
std::string fault_parameter(const messages::FaultCommand& command);

}  // namespace qvsim::report
