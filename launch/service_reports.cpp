#include "launch/service_reports.hpp"

#include <string_view>

#include "launch/launch_options.hpp"

namespace qvsim::launch {
namespace {

/// The member at `pointer` converted to T, if the document has one. A member of another type (a
/// service and the launcher disagree on the format) is not read as a silent zero: it stays empty
/// and the reason goes to `unreadable`, which summary.json shows under the service.
template <class T>
std::optional<T> member(const std::optional<core::Json>& doc, std::string_view service, const char* pointer,
                        std::string& unreadable) {
  if (!doc) {
    return std::nullopt;
  }
  const core::Json::json_pointer at(pointer);
  if (!doc->contains(at) || doc->at(at).is_null()) {
    return std::nullopt;
  }
  try {
    return doc->at(at).get<T>();
  } catch (const core::Json::exception& e) {
    unreadable += (unreadable.empty() ? "" : "; ") + std::string(service) + ".json " + pointer + ": " + e.what();
    return std::nullopt;
  }
}

/// Rejections counted anywhere in `node`: "rejected_total" members and the per-reason objects
/// "*_rejected" (bus::reader_json, services/common/rejection_report).
std::uint64_t count_rejections(const core::Json& node) {
  std::uint64_t total = 0;
  if (!node.is_object()) {
    return 0;
  }
  for (const auto& [key, value] : node.items()) {
    if (key == "rejected_total" && value.is_number_unsigned()) {
      total += value.get<std::uint64_t>();
    } else if (key.ends_with("_rejected") && value.is_object()) {
      for (const auto& [reason, count] : value.items()) {
        total += count.is_number_unsigned() ? count.get<std::uint64_t>() : 0;
      }
    } else if (value.is_object()) {
      total += count_rejections(value);
    }
  }
  return total;
}

/// The figures of the services' files by (service, member); a member of the wrong type is noted
/// in that service's report.
class Figures final {
 public:
  Figures(const std::map<std::string, std::optional<core::Json>, std::less<>>& files, ServiceReports& reports)
      : files_(files), reports_(reports) {}

  template <class T>
  std::optional<T> get(std::string_view service, const char* pointer) const {
    const auto file = files_.find(service);
    if (file == files_.end()) {
      return std::nullopt;
    }
    return member<T>(file->second, service, pointer, reports_.services[file->first].unreadable);
  }

 private:
  const std::map<std::string, std::optional<core::Json>, std::less<>>& files_;
  ServiceReports& reports_;
};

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

ServiceReports parse_service_reports(const std::map<std::string, std::optional<core::Json>, std::less<>>& files) {
  ServiceReports r;
  for (const auto& [name, doc] : files) {
    ServiceReport& s = r.services[name];
    s.written = doc.has_value();
    s.ok = member<bool>(doc, name, "/ok", s.unreadable).value_or(false);
    s.failure = member<std::string>(doc, name, "/failure", s.unreadable).value_or("");
    s.rejected_samples = doc ? count_rejections(*doc) : 0;
  }
  const Figures figure(files, r);
  r.last_tick = figure.get<std::uint64_t>("dynamics", "/last_tick");
  r.truth_sha256 = figure.get<std::string>("dynamics", "/truth_sha256").value_or("");
  r.commands_applied = figure.get<std::uint64_t>("dynamics", "/commands_applied").value_or(0);
  r.stale_command_ticks = figure.get<std::uint64_t>("dynamics", "/stale_command_ticks").value_or(0);
  r.tick_jitter_p50_s = figure.get<double>("dynamics", "/tick_jitter_p50_s");
  r.tick_jitter_p99_s = figure.get<double>("dynamics", "/tick_jitter_p99_s");
  r.resumed_from_tick = figure.get<std::int64_t>("dynamics", "/resumed_from_tick");
  r.pointing_start_s = figure.get<double>("controller", "/pointing_start_s");
  r.stale_inputs = figure.get<std::uint64_t>("controller", "/stale_inputs").value_or(0);
  r.estimator_updates = figure.get<std::uint64_t>("estimator", "/counters/updates").value_or(0);
  r.recorder.messages = figure.get<std::uint64_t>("recorder", "/messages").value_or(0);
  r.recorder.bytes = figure.get<std::uint64_t>("recorder", "/bytes").value_or(0);
  r.recorder.lost = figure.get<std::uint64_t>("recorder", "/lost").value_or(0);
  r.recorder.missing_allowed = figure.get<std::uint64_t>("recorder", "/missing_allowed").value_or(0);
  r.recorder.chunks = figure.get<std::uint64_t>("recorder", "/chunks").value_or(0);
  // Input checks the services count outside the "*_rejected" objects.
  if (r.services.contains("controller")) {
    r.services["controller"].rejected_samples +=
        figure.get<std::uint64_t>("controller", "/inputs_out_of_order").value_or(0) +
        figure.get<std::uint64_t>("controller", "/inputs_bad_time").value_or(0);
  }
  if (r.services.contains("dynamics")) {
    r.services["dynamics"].rejected_samples +=
        figure.get<std::uint64_t>("dynamics", "/commands_bad_wheel_count").value_or(0);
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
  read("recorder");
  ServiceReports reports = parse_service_reports(files);
  for (const auto& [name, why] : unreadable) {
    reports.services[name].unreadable = why;
  }
  return reports;
}

}  // namespace qvsim::launch
