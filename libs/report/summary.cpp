#include "report/summary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "core/json_file.hpp"
#include "report/fault_recovery.hpp"
#include "report/tables.hpp"

namespace qvsim::report {
namespace {

namespace fs = std::filesystem;
using core::Json;
constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr std::size_t kMaxListedEvents = 50;

std::array<double, 3> array_of(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// A number for a person: `spec` digits, "n/a" when it does not exist.
std::string num(double x, const char* spec = "{:.4g}") { return std::isfinite(x) ? fmt::format(fmt::runtime(spec), x) : "n/a"; }
std::string num(const std::optional<double>& x, const char* spec = "{:.4g}") { return x ? num(*x, spec) : "n/a"; }

// Markdown table cells may not hold '|' or line breaks.
std::string cell(std::string_view text) {
  std::string out;
  for (const char c : text) {
    out += c == '|' ? std::string("\\|") : (c == '\n' || c == '\r') ? std::string(" ") : std::string(1, c);
  }
  return out;
}

std::string quat_text(const physics::Quat& q) {
  return fmt::format("[{:.6g}, {:.6g}, {:.6g}, {:.6g}]", q.x(), q.y(), q.z(), q.w());
}

core::Json topic_json(const TopicFigures& t) {
  core::Json j = core::Json::object();
  j["schema"] = t.schema_name;
  j["messages"] = t.messages;
  j["kept"] = t.kept;
  j["decode_failures"] = t.decode_failures;
  j["invalid"] = t.invalid;
  j["rate_sim_hz"] = t.rate_sim_hz;
  j["rate_wall_hz"] = t.rate_wall_hz;
  j["sequence_gaps"] = t.sequence_gaps;
  j["latency_count"] = t.latency.count;
  j["latency_p50_ms"] = t.latency.p50_ms;
  j["latency_p99_ms"] = t.latency.p99_ms;
  j["latency_max_ms"] = t.latency.max_ms;
  j["latency_mean_ms"] = t.latency.mean_ms;
  return j;
}

double or_nan(const std::optional<double>& x) { return x.value_or(std::nan("")); }

core::Json recovery_json(const FaultRecovery& f) {
  core::Json j = core::Json::object();
  j["name"] = f.name;
  j["kind"] = f.kind;
  j["target"] = f.target;
  j["skipped"] = f.skipped;
  j["injected_tick"] = f.injected_tick;
  j["injected_sim_s"] = f.injected_sim_s;
  j["back_after_s"] = or_nan(f.back_after_s);
  j["back_sim_s"] = or_nan(f.back_sim_s);
  j["streams_back_after_s"] = or_nan(f.streams_back_after_s);
  j["recovered_after_s"] = or_nan(f.recovered_after_s);
  j["launcher_recovered_after_s"] = or_nan(f.launcher_recovered_after_s);
  core::Json streams = core::Json::object();
  for (const StreamOutage& o : f.streams) {
    core::Json one = core::Json::object();
    one["last_tick"] = o.last_before.tick;
    one["last_sim_s"] = o.last_before.sim_time_s;
    one["first_tick"] = o.first_after ? core::Json(o.first_after->tick) : core::Json(nullptr);
    one["first_sim_s"] = o.first_after ? o.first_after->sim_time_s : std::nan("");
    one["silent_s"] = or_nan(o.silent_s);
    one["sim_gap_s"] = or_nan(o.sim_gap_s);
    one["resumed_after_s"] = or_nan(o.resumed_after_s);
    one["step_sim_s"] = o.step_sim_s;
    streams[o.topic] = one;
  }
  j["streams"] = streams;
  return j;
}

// One summary.md row of the fault-recovery table.
std::string recovery_row(const FaultRecovery& f) {
  const std::string what = cell(f.kind + " " + f.target);
  if (!f.skipped.empty()) {
    return fmt::format("| {} | {} | sim {:.2f} s | skipped: {} | | | |\n", cell(f.name), what, f.injected_sim_s,
                       cell(f.skipped));
  }
  std::string silence = "no stream";
  const StreamOutage* longest = nullptr;
  for (const StreamOutage& o : f.streams) {
    if (!o.silent_s) {
      longest = &o;  // never back: that is the longest
      break;
    }
    if (!longest || *o.silent_s > *longest->silent_s) {
      longest = &o;
    }
  }
  if (longest) {
    silence = longest->silent_s ? fmt::format("{} s, sim gap {} s ({})", num(longest->silent_s, "{:.3f}"),
                                              num(longest->sim_gap_s, "{:.3g}"), longest->topic)
                                : "never back (" + longest->topic + ")";
  }
  return fmt::format("| {} | {} | sim {:.2f} s (tick {}) | {} | {} | {} | {} (launcher: {}) |\n", cell(f.name),
                     what, f.injected_sim_s, f.injected_tick, num(f.back_after_s, "{:.3f}"), cell(silence),
                     num(f.streams_back_after_s, "{:.3f}"), num(f.recovered_after_s, "{:.3f}"),
                     num(f.launcher_recovered_after_s, "{:.3f}"));
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) {
    throw std::runtime_error("cannot write " + path.string());
  }
}

}  // namespace

std::string incomplete_warning(const Recording& r) {
  if (r.status.complete || !r.status.stop) {
    return "";
  }
  return fmt::format(
      "the recording is INCOMPLETE: read in tolerant mode, this report covers only the valid prefix, bytes 0..{} "
      "of {} ({} unreadable bytes after it); the scan stopped at byte {}: {}",
      r.status.valid_bytes, r.status.file_size, r.status.unreadable_bytes(), r.status.stop->offset(),
      r.status.stop->reason());
}

void write_report_json(const fs::path& dir, const Recording& r, const Series& s, const Figures& f,
                       const ReportContext& context) {
  core::Json j = core::Json::object();
  j["input"] = context.input.string();
  j["file"] = r.file.string();
  j["complete"] = r.status.complete;
  j["tolerant"] = context.tolerant;
  j["incomplete_warning"] = incomplete_warning(r);
  j["file_bytes"] = r.status.file_size;
  j["valid_bytes"] = r.status.valid_bytes;
  j["chunks"] = r.chunks;
  j["has_summary_section"] = r.statistics.has_value();
  j["messages"] = r.messages;
  j["rejected"] = r.rejected_count;
  j["duration_sim_s"] = f.duration_sim_s;
  j["duration_wall_s"] = f.duration_wall_s;
  j["ticks"] = f.ticks;
  j["first_tick"] = f.first_tick;
  j["last_tick"] = f.last_tick;
  j["scenario_source"] = context.scenario_source;
  j["scenario_note"] = context.scenario_note;
  core::Json topics = core::Json::object();
  for (const TopicFigures& t : f.topics) {
    topics[t.topic] = topic_json(t);
  }
  j["topics"] = topics;
  if (f.attitude) {
    const AttitudeFigures& a = *f.attitude;
    core::Json att = core::Json::object();
    att["matched"] = a.matched;
    att["final_tick"] = a.final_tick;
    att["final_deg"] = a.final_rad * kDeg;
    att["rms_deg"] = a.rms_rad * kDeg;
    att["rms_second_half_deg"] = a.rms_second_half_rad * kDeg;
    att["max_deg"] = a.max_rad * kDeg;
    att["rms_axis_deg"] = array_of(a.rms_axis_rad * kDeg);
    att["within_3sigma"] = array_of(a.within_3sigma);
    j["attitude_error"] = att;
  }
  j["estimates_without_truth"] = s.estimates_without_truth;
  j["measurements_without_estimate"] = s.measurements_without_estimate;
  if (context.target_q_RN) {
    core::Json p = core::Json::object();
    const physics::Quat& q = *context.target_q_RN;
    p["target_q_RN"] = std::array{q.x(), q.y(), q.z(), q.w()};
    p["final_deg"] = f.final_pointing_rad ? *f.final_pointing_rad * kDeg : std::nan("");
    j["pointing"] = p;
  }
  core::Json energy = core::Json::object();
  energy["final_energy_drift"] = f.final_energy_drift.value_or(std::nan(""));
  energy["max_abs_energy_drift"] = f.max_abs_energy_drift.value_or(std::nan(""));
  energy["max_momentum_drift"] = f.max_momentum_drift.value_or(std::nan(""));
  j["energy_momentum"] = energy;
  core::Json residuals = core::Json::object();
  for (const ResidualFigures& rf : f.residuals) {
    core::Json one = core::Json::object();
    one["count"] = rf.count;
    one["rms_B"] = array_of(rf.rms_B);
    one["rms_norm"] = rf.rms_norm;
    one["mean_sigma"] = rf.mean_sigma;
    residuals[std::to_string(rf.sensor_id)] = one;
  }
  j["residuals"] = residuals;
  j["events"] = r.events.size();
  j["faults"] = r.faults.size();
  core::Json recoveries = core::Json::array();
  for (const FaultRecovery& fr : fault_recoveries(r)) {
    recoveries.push_back(recovery_json(fr));
  }
  j["fault_recovery"] = recoveries;
  write_text(dir / "report.json", j.dump() + "\n");
}

void write_summary_md(const fs::path& dir, const Recording& r, const Series& s, const Figures& f,
                      const ReportContext& context) {
  std::string md = fmt::format("# qvsim report: {}\n\n", context.input.string());
  if (const std::string warning = incomplete_warning(r); !warning.empty()) {
    md += "> **WARNING: " + warning + ".** Run `qvsim mcap recover` on it for a complete file.\n\n";
  }
  md += "## Recording\n\n";
  std::string parts;
  for (std::size_t i = 1; i < r.parts.size(); ++i) {
    parts += fmt::format("{}`{}`", i == 1 ? " and its split parts " : ", ", r.parts[i].filename().string());
  }
  md += fmt::format("- file: `{}`{}, {} bytes, {} chunks, {}\n", r.file.string(), parts, r.status.file_size, r.chunks,
                    r.statistics ? "summary section present" : "no summary section");
  md += fmt::format("- duration: {} s simulated (ticks {}..{}, {} truth ticks), {} s recorder time\n",
                    num(f.duration_sim_s, "{:.6g}"), f.first_tick, f.last_tick, f.ticks,
                    num(f.duration_wall_s, "{:.4g}"));
  md += fmt::format("- messages: {} ({} left out: did not decode or were invalid)\n", r.messages, r.rejected_count);
  md += "- scenario: " + (context.scenario_source.empty() ? std::string("none found") : context.scenario_source);
  md += context.scenario_note.empty() ? "\n" : " (" + context.scenario_note + ")\n";
  if (const auto versions = r.metadata_named("qvsim.versions")) {
    md += "- versions:";
    for (const auto& [k, v] : *versions) {
      md += fmt::format(" {}={}", k, v);
    }
    md += "\n";
  }
  if (!context.run_files.empty()) {
    md += "- run directory files:";
    for (const std::string& name : context.run_files) {
      md += " `" + name + "`";
    }
    md += "\n";
  }

  md += "\n## Topics\n\n"
        "Rate = (n − 1) / span of the topic's samples; latency = MCAP log time − publish time (recorder receipt − "
        "the sample's wall-clock stamp), percentiles by nearest rank; gaps = header.seq values missing per "
        "writer.\n\n"
        "| topic | type | messages | kept | decode failures | invalid | rate sim [Hz] | rate wall [Hz] | seq gaps | "
        "latency p50 [ms] | p99 [ms] | max [ms] |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const TopicFigures& t : f.topics) {
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", cell(t.topic),
                      cell(t.schema_name), t.messages, t.kept, t.decode_failures, t.invalid, num(t.rate_sim_hz),
                      num(t.rate_wall_hz), t.sequence_gaps, num(t.latency.p50_ms), num(t.latency.p99_ms),
                      num(t.latency.max_ms));
  }

  md += "\n## Attitude error (estimate vs truth, matched by tick)\n\n"
        "δθ_B = log(q̂⁻¹ ⊗ q) in body axes (q = q̂ ⊗ exp(δθ), the estimator's right error; scalar-last Hamilton "
        "quaternions, q_BN body → inertial, physics/quaternion.hpp); bounds ±3√P_ii of the estimate's "
        "covariance.\n\n";
  if (f.attitude) {
    const AttitudeFigures& a = *f.attitude;
    md += fmt::format("- matched estimates: {} ({} without a truth sample of their tick)\n", a.matched,
                      s.estimates_without_truth);
    md += fmt::format("- final |δθ| (tick {}): {} deg\n", a.final_tick, num(a.final_rad * kDeg));
    md += fmt::format("- RMS |δθ|: {} deg over all matched ticks, {} deg over the second half of the run; max {} "
                      "deg\n",
                      num(a.rms_rad * kDeg), num(a.rms_second_half_rad * kDeg), num(a.max_rad * kDeg));
    md += fmt::format("- per-axis RMS: x {} deg, y {} deg, z {} deg\n", num(a.rms_axis_rad.x() * kDeg),
                      num(a.rms_axis_rad.y() * kDeg), num(a.rms_axis_rad.z() * kDeg));
    md += fmt::format("- within ±3σ: x {:.1f} %, y {:.1f} %, z {:.1f} %\n", 100 * a.within_3sigma.x(),
                      100 * a.within_3sigma.y(), 100 * a.within_3sigma.z());
  } else {
    md += fmt::format("No estimate has a truth sample of its tick ({} estimates, {} truth samples).\n",
                      r.estimates.size(), r.truth.size());
  }

  md += "\n## Pointing\n\n";
  if (context.target_q_RN) {
    md += fmt::format("Target q_RN = {} (the scenario's controller.target_q_RN); final pointing error (truth) {} "
                      "deg.\n",
                      quat_text(*context.target_q_RN),
                      num(f.final_pointing_rad ? *f.final_pointing_rad * kDeg : std::nan(""), "{:.4g}"));
  } else {
    md += "No target: " + (context.scenario_note.empty() ? std::string("no scenario") : context.scenario_note) +
          ".\n";
  }

  md += "\n## Energy and momentum (truth, relative to the first sample)\n\n";
  md += fmt::format("- energy drift (E − E₀)/E₀: final {}, largest magnitude {}\n", num(f.final_energy_drift, "{:.3e}"),
                    num(f.max_abs_energy_drift, "{:.3e}"));
  md += fmt::format("- inertial momentum drift |H_N − H_N₀|/|H_N₀|: largest {} (wheel torques are internal: only "
                    "external torque changes H_N)\n",
                    num(f.max_momentum_drift, "{:.3e}"));

  md += "\n## Measurement residuals (b_B − R(q̂)ᵀ r_N, estimate of the same tick)\n\n";
  if (f.residuals.empty()) {
    md += fmt::format("None ({} vector measurements, {} without an estimate of their tick).\n", r.vectors.size(),
                      s.measurements_without_estimate);
  } else {
    md += "| sensor | count | RMS x | RMS y | RMS z | RMS norm | mean σ |\n|---|---|---|---|---|---|---|\n";
    for (const ResidualFigures& rf : f.residuals) {
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", rf.sensor_id, rf.count, num(rf.rms_B.x()),
                        num(rf.rms_B.y()), num(rf.rms_B.z()), num(rf.rms_norm), num(rf.mean_sigma));
    }
    md += fmt::format("\n{} measurements had no estimate of their tick.\n", s.measurements_without_estimate);
  }

  if (const auto recorder = r.metadata_named("qvsim.recorder")) {
    md += "\n## Recorder (qvsim.recorder metadata)\n\n| key | value |\n|---|---|\n";
    for (const auto& [k, v] : *recorder) {
      md += fmt::format("| {} | {} |\n", cell(k), cell(v));
    }
  }

  md += fmt::format("\n## Events ({})\n\n", r.events.size());
  if (!r.events.empty()) {
    md += "In the order the recorder received them.\n\n| t [s] | tick | source | kind | severity | code | text |\n|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < std::min(r.events.size(), kMaxListedEvents); ++i) {
      const messages::Event& e = r.events[i].sample;
      std::string text = e.text;
      if (e.kind == messages::EventKind::mode_change) {
        text = report::mode_name(e.old_mode) + " → " + report::mode_name(e.new_mode) + ": " + text;
      }
      md += fmt::format("| {:.3f} | {} | {} | {} | {} | {} | {} |\n", e.header.sim_time_s, e.header.tick,
                        cell(e.header.source), report::event_kind_name(e.kind), report::severity_name(e.severity), e.code, cell(text));
    }
    if (r.events.size() > kMaxListedEvents) {
      md += fmt::format("\n… and {} more in events.csv.\n", r.events.size() - kMaxListedEvents);
    }
  }
  if (!context.faults.empty()) {
    md += fmt::format("\n## Faults ({}, from summary.json)\n\n"
                      "Times in wall-clock seconds after the injection unless marked sim (docs/services.md, "
                      "\"Faults\").\n\n"
                      "| fault | what | injected | detected | recovered | effect |\n|---|---|---|---|---|---|\n",
                      context.faults.size());
    for (const FaultRow& x : context.faults) {
      md += fmt::format("| {} | {} | {} | {} | {} | {} |\n", cell(x.name), cell(x.what), cell(x.at),
                        cell(x.detection), cell(x.recovery), cell(x.effect));
    }
  }
  if (const std::vector<FaultRecovery> recoveries = fault_recoveries(r); !recoveries.empty()) {
    md += fmt::format("\n## Fault recovery ({}, from the recording)\n\n"
                      "The target's own streams in run.mcap and the loop's, wall-clock seconds after the "
                      "injection (report/fault_recovery.hpp; per stream in fault_recovery.csv). Back: the "
                      "launcher's restart, resume or heal Event. Silence: the longest of the target's streams, "
                      "recorder receipt to receipt. Recovered: truth and estimate flowing after the return (and "
                      "the estimate within 1° for estimator and sensors faults).\n\n"
                      "| fault | what | injected | back [s] | longest silence | streams back [s] | recovered [s] |\n"
                      "|---|---|---|---|---|---|---|\n",
                      recoveries.size());
    for (const FaultRecovery& fr : recoveries) {
      md += recovery_row(fr);
    }
  }
  md += fmt::format("\n## Fault commands ({})\n\n", r.faults.size());
  if (!r.faults.empty()) {
    md += "| t [s] | tick | fault id | target | topic | peer | kind | parameter | start tick | ticks |\n"
          "|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < std::min(r.faults.size(), kMaxListedEvents); ++i) {
      const messages::FaultCommand& x = r.faults[i].sample;
      md += fmt::format("| {:.3f} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", x.header.sim_time_s,
                        x.header.tick, x.fault_id, cell(x.target), cell(x.topic), cell(x.peer),
                        report::fault_kind_name(x.kind), fault_parameter(x), x.start_tick, x.duration_ticks);
    }
  }

  md += fmt::format("\n## Messages left out ({})\n\n", r.rejected_count);
  if (!r.rejected.empty()) {
    md += "| topic | file offset | sequence | log time [ns] | reason |\n|---|---|---|---|---|\n";
    for (const Rejected& x : r.rejected) {
      md += fmt::format("| {} | {} | {} | {} | {} |\n", cell(x.topic), x.file_offset, x.sequence, x.log_time_ns,
                        cell(x.reason));
    }
    if (r.rejected_count > r.rejected.size()) {
      md += fmt::format("\n… and {} more.\n", r.rejected_count - r.rejected.size());
    }
  }
  md += "\n## Plots\n\n" + context.plot_note + "\n";
  write_text(dir / "summary.md", md);
}

}  // namespace qvsim::report
