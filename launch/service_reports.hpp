#pragma once
// What the launcher reads back from the services' own summaries, OUT/<service>.json (written by
// service_main and each service's to_json, docs/services.md), parsed once into typed values. A
// service that never ran, or was killed before it wrote, leaves no file: its figures stay empty
// and summary.json says so (no file: not ok). A file that is not JSON (a service killed while
// writing) counts as none, and its reason is kept.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "core/json_file.hpp"

namespace qvsim::launch {

struct ServiceReport final {
  bool written = false;  ///< the file exists and is JSON
  std::string unreadable;  ///< why an existing file, or a member of it, could not be read; empty otherwise
  bool ok = false;
  /// Why the service gave up, in its own words: names the barrier and the tick in lockstep
  /// ("lockstep: no command for tick 1234 within 10 s"). Empty when it did not.
  std::string failure;
  /// Every rejection it counted: each bus reader's "rejected_total" and its own input checks (the
  /// per-reason objects "*_rejected", the controller's out-of-order and bad-time inputs, the
  /// dynamics' commands with the wrong wheel count).
  std::uint64_t rejected_samples = 0;
};

struct RecorderFigures final {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::uint64_t lost = 0;
  std::uint64_t missing_allowed = 0;
  std::uint64_t chunks = 0;
};

struct ServiceReports final {
  /// By service name: the four services and the recorder.
  std::map<std::string, ServiceReport, std::less<>> services;

  // dynamics.json
  std::optional<std::uint64_t> last_tick;  ///< the last tick it completed
  std::string truth_sha256;                ///< empty when it wrote none
  std::uint64_t commands_applied = 0;
  std::uint64_t stale_command_ticks = 0;
  std::optional<double> tick_jitter_p50_s;
  std::optional<double> tick_jitter_p99_s;
  std::optional<std::int64_t> resumed_from_tick;  ///< the checkpoint tick of its last resume

  // controller.json
  std::optional<double> pointing_start_s;
  std::uint64_t stale_inputs = 0;

  // estimator.json
  std::uint64_t estimator_updates = 0;

  // recorder.json
  RecorderFigures recorder;

  /// Every rejection of every service.
  std::uint64_t rejected_samples() const;
  /// The service's report; an empty one (not written) for a name that has none.
  const ServiceReport& of(std::string_view service) const;
};

/// The reports from the summary files' contents, by service name (none: the file is absent). A
/// member of the wrong type leaves its figure empty and says so in the service's `unreadable`
/// ("dynamics.json /last_tick: ..."), so that the run's summary is still written.
ServiceReports parse_service_reports(const std::map<std::string, std::optional<core::Json>, std::less<>>& files);

/// Reads OUT/<name>.json of the four services and the recorder, then parse_service_reports.
ServiceReports read_service_reports(const std::filesystem::path& out_dir);

}  // namespace qvsim::launch
