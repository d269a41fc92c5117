#pragma once
// summary.json, the one file a person or a script reads after `qvsim run` (docs/services.md):
// typed here, built from what the launcher saw (its monitor, the processes' exit codes) and what
// the services wrote (service_reports.hpp), and written once at the end of the run.
//
// A run is complete when no one stopped it, every service exited 0 and the dynamics completed
// the scenario's last tick. A run that is not says why ("incomplete"): the first cause found, in
// this order — the run was stopped (a signal or --timeout); a service failed and said why (its
// "failure", which names the barrier and the tick in lockstep); a service exited with an error
// code without saying why; the dynamics ended short of the last tick. Its sim_time_s is the last
// completed tick's time and its truth_sha256 covers the ticks that ran.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bus/bus.hpp"
#include "core/json_file.hpp"
#include "launch/run_monitor.hpp"
#include "launch/service_reports.hpp"

namespace qvsim::launch {

/// One service as the launcher saw it.
struct ServiceOutcome final {
  std::string name;
  bus::BackendKind backend = bus::BackendKind::fastdds;
  int exit_code = -1;  ///< of its last process (or thread); -1: it never exited on its own
  std::uint32_t restarts = 0;
  std::optional<double> cpu_s;  ///< user + system CPU of its processes (none: a thread of the launcher)
};

struct IncompleteReason final {
  std::string reason;
  std::string service;  ///< empty when the run was stopped from outside
  std::optional<std::uint64_t> last_tick;  ///< the last tick the dynamics completed
  std::uint64_t expected_last_tick = 0;
};

/// Everything the summary is made from, gathered by the launcher at the end of a run.
struct RunFacts final {
  std::string scenario;  ///< the file, or the embedded demo's name
  std::uint64_t seed = 0;
  double duration_s = 0.0;
  double tick_s = 0.0;
  bool lockstep = false;
  std::uint32_t domain = 0;
  bool inproc = false;
  bus::BackendKind monitor_backend = bus::BackendKind::fastdds;
  std::vector<ServiceOutcome> outcomes;
  double wall_s = 0.0;
  double launcher_cpu_s = 0.0;  ///< the launcher's own CPU (in process: every service's too)
  bool stopped = false;
  MonitorFigures monitor;
  double monitor_sim_time_s = 0.0;  ///< the monitor's newest truth: sim time when dynamics wrote no last tick
  double converged_threshold_deg = 1.0;
  ServiceReports reports;
  /// Faults: the scenario had some or `qvsim fault` sent some; then their measurements and the
  /// truth's continuity across restarts.
  bool had_faults = false;
  core::Json faults = core::Json::object();
  TruthContinuity continuity;
  /// ResourceMonitor::to_json(); empty when nothing was sampled (in-process).
  core::Json resources = core::Json::object();
  std::optional<std::string> recording_file;  ///< set when the run was recorded
  /// A deployment: its file, and the namespace of each service.
  std::optional<std::string> deployment;
  std::map<std::string, std::string> namespaces;
  /// The launcher's start-up and shut-down marks (common/startup_marks.hpp), "startup_s".
  std::map<std::string, double> startup_s;
};

struct RunSummary final {
  RunFacts facts;
  bool complete = false;
  std::uint64_t expected_last_tick = 0;
  std::uint64_t ticks = 0;
  double sim_time_s = 0.0;
  std::optional<IncompleteReason> incomplete;
};

/// Judges the run: complete or not, and why not.
RunSummary summarize(RunFacts facts);

/// summary.json's members, in the order docs/services.md lists them.
core::Json to_json(const RunSummary& summary);

}  // namespace qvsim::launch
