#include "report/fault_rows.hpp"

#include <utility>

#include <fmt/format.h>

namespace qvsim::report {
namespace {

/// "1.234" for a number member, "" if absent or null.
std::string seconds(const core::Json& n, const char* key, const char* unit = " s") {
  if (!n.contains(key) || !n.at(key).is_number()) {
    return "";
  }
  return fmt::format("{:.3g}{}", n.at(key).get<double>(), unit);
}

/// The member as text: a string as it is, anything else as JSON ("12"); `fallback` if absent.
std::string text(const core::Json& n, const char* key, const std::string& fallback = "") {
  if (!n.contains(key)) {
    return fallback;
  }
  return n.at(key).is_string() ? n.at(key).get<std::string>() : n.at(key).dump();
}

/// "key n, key n" for the members of a counters object that exist.
std::string counters(const core::Json& n) {
  std::string out;
  if (!n.is_object()) {
    return out;
  }
  for (const auto& [key, value] : n.items()) {
    if (value.is_primitive()) {
      out += (out.empty() ? "" : ", ") + key + " " + (value.is_string() ? value.get<std::string>() : value.dump());
    }
  }
  return out;
}

}  // namespace

std::vector<FaultRow> fault_rows(const core::Json& summary) {
  std::vector<FaultRow> rows;
  if (!summary.is_object() || !summary.contains("faults") || !summary.at("faults").is_object()) {
    return rows;
  }
  for (const auto& [name, f] : summary.at("faults").items()) {
    FaultRow row;
    row.name = name;
    const std::string type = text(f, "type", "?");
    row.what = type + " " + text(f, "target", "?");
    if (f.contains("topic")) {
      row.what += " " + text(f, "topic");
    }
    if (f.contains("peer")) {
      row.what += " ↔ " + text(f, "peer") + " " + seconds(f, "percent", "%");
    }
    row.what += f.contains("delay_s")       ? ", " + seconds(f, "delay_s")
                : f.contains("probability") ? ", p " + seconds(f, "probability", "")
                                            : "";
    const std::string during = f.contains("restart_after_s") ? seconds(f, "restart_after_s") : seconds(f, "duration_s");
    if (!during.empty()) {
      row.what += (type == "kill" ? ", restart after " : " for ") + during + (f.contains("topic") ? " sim" : "");
    }
    if (f.contains("skipped")) {
      row.at = "skipped: " + text(f, "skipped");
    } else if (!f.value("injected", false)) {
      row.at = "not injected";
    } else {
      row.at = "sim " + seconds(f, "time_s");
    }
    if (const std::string d = seconds(f, "detection_latency_s"); !d.empty()) {
      row.detection = d + " (" + text(f, "detected_by") + ")";
    }
    if (const std::string l = seconds(f, "unmatched_after_s"); !l.empty()) {
      row.detection += "; DDS unmatched after " + l;
    }
    std::string recovery;
    for (const auto& [key, label] : {std::pair{"back_after_s", "back "}, std::pair{"recovery_s", "recovered "},
                                     std::pair{"rematched_after_heal_s", "rematched after heal "}}) {
      if (const std::string v = seconds(f, key); !v.empty()) {
        recovery += (recovery.empty() ? "" : ", ") + std::string(label) + v;
      }
    }
    if (const std::string v = seconds(f, "reconverged_sim_s", " s sim"); !v.empty()) {
      recovery += (recovery.empty() ? "" : ", ") + std::string("estimate < 1° after ") + v;
    }
    row.recovery = recovery;
    if (f.contains("shim")) {
      row.effect = "shim: " + counters(f.at("shim"));
      if (f.contains("receivers") && f.at("receivers").is_object()) {
        for (const auto& [receiver, figures] : f.at("receivers").items()) {
          row.effect += "; " + receiver + ": " + counters(figures);
        }
      }
    } else if (f.contains("dropped_packets")) {
      row.effect = "nft dropped " + text(f, "dropped_packets") + " packets";
      if (f.contains("commands_published")) {
        row.effect += fmt::format("; commands published {}, accepted {}; recorder qvsim/command: {}",
                                  text(f, "commands_published"), text(f, "commands_accepted"),
                                  counters(f.value("recorder_command", core::Json::object())));
      }
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace qvsim::report
