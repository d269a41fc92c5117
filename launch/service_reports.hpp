#pragma once
// What the launcher reads back from the services' own summaries, OUT/<service>.json (written by
// run_service_main around each service's summary, docs/services.md), parsed once into the
// services' own summary types through the same field lists that wrote them (core/json_fields.hpp:
// no key is spelled here). A service that never ran, or was killed before it wrote, leaves no
// file: its summary stays empty and summary.json says so (no file: not ok). A file that is not
// JSON (a service killed while writing) counts as none, and its reason is kept; a member that
// could not be read is named, and the rest is still read.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "common/service_main.hpp"
#include "controller/controller_service.hpp"
#include "core/json_file.hpp"
#include "dynamics/dynamics_service.hpp"
#include "estimator/estimator_service.hpp"
#include "recorder/recorder_service.hpp"
#include "sensors/sensors_service.hpp"

namespace qvsim::launch {

struct ServiceReport final {
  bool written = false;    ///< the file exists and is JSON
  std::string unreadable;  ///< why an existing file, or a member of it, could not be read; empty otherwise
  bool ok = false;
  /// Why the service gave up, in its own words: names the barrier and the tick in lockstep
  /// ("lockstep: no command for tick 1234 within 10 s"), or what it threw. Empty when it did not.
  std::string failure;
  /// Every rejection it counted: its bus readers' and its own input checks (each service's
  /// rejected_inputs) and its fault listener's reader.
  std::uint64_t rejected_samples = 0;
  /// Its fault listener's counters (services that publish).
  std::optional<services::FaultShimSummary> fault_shim;
};

struct ServiceReports final {
  /// By service name: the four services and the recorder.
  std::map<std::string, ServiceReport, std::less<>> services;
  /// Each service's own summary; none when it wrote no file or its body failed before it had one.
  std::optional<services::DynamicsSummary> dynamics;
  std::optional<services::SensorsSummary> sensors;
  std::optional<services::EstimatorSummary> estimator;
  std::optional<services::ControllerSummary> controller;
  std::optional<services::RecorderSummary> recorder;

  /// Every rejection of every service.
  std::uint64_t rejected_samples() const;
  /// The service's report; an empty one (not written) for a name that has none.
  const ServiceReport& of(std::string_view service) const;
  /// The last tick the dynamics completed; none without its summary.
  std::optional<std::uint64_t> last_tick() const;
};

/// The reports from the summary files' contents, by service name (none: the file is absent).
ServiceReports parse_service_reports(const std::map<std::string, std::optional<core::Json>, std::less<>>& files);

/// Reads OUT/<name>.json of the four services and the recorder, then parse_service_reports.
ServiceReports read_service_reports(const std::filesystem::path& out_dir);

}  // namespace qvsim::launch
