#include "launch/service_reports.hpp"

#include <string_view>

#include "common/rejection_report.hpp"
#include "core/json_fields.hpp"
#include "launch/launch_options.hpp"
#include "messages/topology.hpp"

namespace qvsim::launch {
namespace {

/// Rejections a service counted of its inputs: its bus readers' and its own checks'.
std::uint64_t rejected_inputs(const services::DynamicsSummary& s) {
  return s.command_stats.rejected_total() + s.commands_bad_wheel_count;
}
std::uint64_t rejected_inputs(const services::SensorsSummary& s) {
  return s.truth_in.rejected_total() + s.event_in.rejected_total() + services::total(s.truth_rejected);
}
std::uint64_t rejected_inputs(const services::EstimatorSummary& s) {
  return s.vector_in.rejected_total() + s.gyro_in.rejected_total() + s.event_in.rejected_total() +
         services::total(s.vector_rejected) + services::total(s.gyro_rejected);
}
std::uint64_t rejected_inputs(const services::ControllerSummary& s) {
  return s.input_stats.rejected_total() + s.inputs_out_of_order + s.inputs_bad_time;
}
std::uint64_t rejected_inputs(const services::RecorderSummary& /*recorder*/) { return 0; }  // it records all

std::string failure_of(const services::DynamicsSummary& s) { return s.failure; }
std::string failure_of(const services::ControllerSummary& s) { return s.failure; }
template <class Summary>
std::string failure_of(const Summary& /*summary*/) {
  return "";  // the others say why in their log only
}

void note(std::string& unreadable, const std::vector<std::string>& problems) {
  for (const std::string& p : problems) {
    unreadable += (unreadable.empty() ? "" : "; ") + p;
  }
}

/// The envelope of `doc`, and the service's own summary unless its body failed before it had one.
template <class Summary>
void read_report(const std::string& name, const std::optional<core::Json>& doc, ServiceReport& report,
                 std::optional<Summary>& summary) {
  report.written = doc.has_value();
  if (!doc) {
    return;
  }
  const std::string path = name + ".json";
  services::SummaryEnvelope envelope;
  note(report.unreadable, core::read_fields(*doc, envelope, path));
  report.ok = envelope.ok;
  report.fault_shim = envelope.fault_shim;
  if (report.fault_shim) {
    report.rejected_samples += report.fault_shim->fault_in.rejected_total();
  }
  if (envelope.error) {
    report.failure = *envelope.error;
    if (name != messages::kRecorderName) {  // the recorder's own "error" sits beside its figures
      return;
    }
  }
  summary.emplace();
  note(report.unreadable, core::read_fields(*doc, *summary, path));
  report.rejected_samples += rejected_inputs(*summary);
  if (const std::string why = failure_of(*summary); !why.empty()) {
    report.failure = why;
  }
}

}  // namespace

std::uint64_t ServiceReports::rejected_samples() const {
  std::uint64_t total = 0;
  for (const auto& [name, report] : services) {
    total += report.rejected_samples;
  }
  return total;
}

const ServiceReport& ServiceReports::of(std::string_view service) const {
  static const ServiceReport none;
  const auto it = services.find(service);
  return it == services.end() ? none : it->second;
}

std::optional<std::uint64_t> ServiceReports::last_tick() const {
  return dynamics ? std::optional<std::uint64_t>(dynamics->last_tick) : std::nullopt;
}

ServiceReports parse_service_reports(const std::map<std::string, std::optional<core::Json>, std::less<>>& files) {
  ServiceReports r;
  for (const auto& [name, doc] : files) {
    ServiceReport& report = r.services[name];
    if (name == messages::kRecorderName) {
      read_report(name, doc, report, r.recorder);
      continue;
    }
    const std::optional<messages::ServiceId> service = messages::service_from_name(name);
    if (!service) {
      report.written = doc.has_value();
      report.unreadable = name + ".json: not a summary the launcher knows";
      continue;
    }
    switch (*service) {
      case messages::ServiceId::dynamics: read_report(name, doc, report, r.dynamics); break;
      case messages::ServiceId::sensors: read_report(name, doc, report, r.sensors); break;
      case messages::ServiceId::estimator: read_report(name, doc, report, r.estimator); break;
      case messages::ServiceId::controller: read_report(name, doc, report, r.controller); break;
    }
  }
  return r;
}

ServiceReports read_service_reports(const std::filesystem::path& out_dir) {
  std::map<std::string, std::optional<core::Json>, std::less<>> files;
  std::map<std::string, std::string, std::less<>> unreadable;
  const auto read = [&](const std::string& name) {
    try {
      files[name] = core::read_json_file_if_present(out_dir / (name + ".json"));
    } catch (const std::exception& e) {
      files[name] = std::nullopt;
      unreadable[name] = e.what();
    }
  };
  for (const char* s : kServices) {
    read(s);
  }
  read(std::string(messages::kRecorderName));
  ServiceReports reports = parse_service_reports(files);
  for (const auto& [name, why] : unreadable) {
    reports.services[name].unreadable = why;
  }
  return reports;
}

}  // namespace qvsim::launch
