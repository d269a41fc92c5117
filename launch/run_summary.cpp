#include "launch/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace qvsim::launch {
namespace {

using messages::ServiceId;

double or_nan(const std::optional<double>& v) { return v.value_or(std::nan("")); }

IncompleteReason why_incomplete(const RunSummary& s) {
  const RunFacts& f = s.facts;
  const auto told = std::find_if(f.outcomes.begin(), f.outcomes.end(),
                                 [&](const ServiceOutcome& o) { return !f.reports.of(o.name).failure.empty(); });
  const auto failed =
      std::find_if(f.outcomes.begin(), f.outcomes.end(), [](const ServiceOutcome& o) { return o.exit_code != 0; });
  IncompleteReason r{"the dynamics ended before the last tick", std::string(messages::service_name(ServiceId::dynamics)),
                     f.reports.last_tick(), s.expected_last_tick};
  if (f.stopped) {
    r.reason = "stopped (a signal or --timeout) before the last tick";
    r.service.clear();
  } else if (told != f.outcomes.end()) {
    r.reason = f.reports.of(told->name).failure;
    r.service = told->name;
  } else if (failed != f.outcomes.end()) {
    r.reason = "exited with code " + std::to_string(failed->exit_code);
    r.service = failed->name;
  }
  return r;
}

}  // namespace

RunSummary summarize(RunFacts facts) {
  RunSummary s;
  s.facts = std::move(facts);
  const RunFacts& f = s.facts;
  s.expected_last_tick = core::ticks_per(f.duration_s, f.tick_s);  // as core::TickSchedule::last_tick
  const std::optional<std::uint64_t> last = f.reports.last_tick();
  s.ticks = last ? *last + 1 : f.monitor.truth_samples;
  s.sim_time_s = last ? static_cast<double>(*last) * f.tick_s : f.monitor_sim_time_s;
  const bool all_exited_ok = std::all_of(f.outcomes.begin(), f.outcomes.end(),
                                         [](const ServiceOutcome& o) { return o.exit_code == 0; });
  s.complete = !f.stopped && all_exited_ok && last && *last == s.expected_last_tick;
  if (!s.complete) {
    s.incomplete = why_incomplete(s);
  }
  return s;
}

core::Json to_json(const RunSummary& s) {
  const RunFacts& f = s.facts;
  const ServiceReports& r = f.reports;
  core::Json services = core::Json::object();
  for (const ServiceOutcome& o : f.outcomes) {
    services[o.name] = {{"exit_code", o.exit_code},
                        {"restarts", o.restarts},
                        {"backend", f.inproc ? std::string_view("inproc") : bus::backend_name(o.backend)},
                        {"ok", r.of(o.name).ok}};
    if (const std::string& why = r.of(o.name).unreadable; !why.empty()) {
      services[o.name]["unreadable"] = why;
    }
    if (o.cpu_s) {  // the cost of the run per process (issue 17: nothing traded away)
      services[o.name]["cpu_s"] = *o.cpu_s;
      if (s.sim_time_s > 0.0) {
        services[o.name]["cpu_s_per_sim_s"] = *o.cpu_s / s.sim_time_s;
      }
    }
  }
  core::Json j = core::Json::object();
  j["scenario"] = f.scenario;
  j["seed"] = f.seed;
  j["duration_s"] = f.duration_s;
  j["lockstep"] = f.lockstep;
  j["domain"] = f.domain;
  j["monitor_backend"] = bus::backend_name(f.monitor_backend);
  j["complete"] = s.complete;
  j["stopped"] = f.stopped;
  j["sim_time_s"] = s.sim_time_s;
  j["wall_time_s"] = f.wall_s;
  j["real_time_factor"] = f.wall_s > 0 ? s.sim_time_s / f.wall_s : std::nan("");
  j["launcher_cpu_s"] = f.launcher_cpu_s;
  j["ticks"] = s.ticks;
  j["attitude_error_deg_final"] = or_nan(f.monitor.attitude_error_deg_final);
  j["attitude_error_deg_rms"] = or_nan(f.monitor.attitude_error_deg_rms);
  j["attitude_error_deg_max"] = or_nan(f.monitor.attitude_error_deg_max);
  j["attitude_converged_threshold_deg"] = f.converged_threshold_deg;
  j["attitude_converged_s"] = or_nan(f.monitor.attitude_converged_s);
  j["estimates_matched"] = f.monitor.estimates_matched;
  j["pointing_error_deg_final"] = or_nan(f.monitor.pointing_error_deg_final);
  j["pointing_error_deg_rms"] = or_nan(f.monitor.pointing_error_deg_rms);
  const auto& dynamics = r.dynamics;
  j["pointing_start_s"] = r.controller ? r.controller->pointing_start_s : std::nan("");
  j["estimator_updates"] = r.estimator ? r.estimator->counters.updates : 0;
  j["commands_applied"] = dynamics ? dynamics->commands_applied : 0;
  j["stale_commands"] = dynamics ? dynamics->stale_command_ticks : 0;
  j["tick_jitter_p50_s"] = dynamics ? dynamics->jitter_p50_s : std::nan("");
  j["tick_jitter_p99_s"] = dynamics ? dynamics->jitter_p99_s : std::nan("");
  j["stale_estimates"] = r.controller ? r.controller->stale_inputs : 0;
  j["rejected_samples"] = r.rejected_samples();
  j["truth_sha256"] = dynamics ? dynamics->truth_sha256 : "";
  j["services"] = services;
  if (s.incomplete) {
    const IncompleteReason& i = *s.incomplete;
    j["incomplete"] = {{"reason", i.reason},
                       {"service", i.service},
                       {"last_tick", i.last_tick ? static_cast<std::int64_t>(*i.last_tick) : std::int64_t{-1}},
                       {"expected_last_tick", i.expected_last_tick}};
  }
  if (!f.resources.empty()) {
    j["resources"] = f.resources;
  }
  if (f.had_faults) {
    j["faults"] = f.faults;
    j["truth_continuity"] = {{"replayed_ticks", f.continuity.replayed_ticks},
                             {"replay_max_angle_rad", f.continuity.replay_max_angle_rad},
                             {"max_forward_gap_ticks", f.continuity.max_forward_gap_ticks},
                             {"resumed_from_tick", dynamics && dynamics->resumed_from_tick
                                                       ? static_cast<std::int64_t>(*dynamics->resumed_from_tick)
                                                       : std::int64_t{-1}}};
  }
  if (f.recording_file) {
    const services::RecorderSummary recorder = r.recorder.value_or(services::RecorderSummary{});
    j["recording"] = {{"file", *f.recording_file},
                      {"messages", recorder.messages},
                      {"bytes", recorder.bytes},
                      {"lost", recorder.lost},
                      {"missing_allowed", recorder.missing_allowed},
                      {"chunks", recorder.chunks}};
  }
  j["startup_s"] = f.startup_s;
  if (f.deployment) {
    j["deployment"] = *f.deployment;
    j["namespaces"] = f.namespaces;
  }
  return j;
}

}  // namespace qvsim::launch
