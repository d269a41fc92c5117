#include "bus/stats_json.hpp"

#include <string>

namespace qvsim::bus {

using core::Json;

namespace {

Json reason_counts_json(const messages::ReasonCounts& counts) {
  Json out = Json::object();
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] != 0) {
      out[messages::reason_name(static_cast<messages::Reason>(i))] = counts[i];
    }
  }
  return out;
}

}  // namespace

Json reader_json(const ReaderStats& stats) {
  Json out = Json::object();
  out["accepted"] = stats.accepted;
  out["rejected_total"] = stats.rejected_total();
  out["rejected"] = reason_counts_json(stats.rejected);
  if (!stats.last_rejection.ok()) {
    out["last_rejection"] = std::string(messages::reason_name(stats.last_rejection.reason)) + " (" +
                            std::string(stats.last_rejection.field) + ")";
  }
  out["queue_overflow"] = stats.queue_overflow;
  out["history_skipped"] = stats.history_skipped;
  out["deadline_missed"] = stats.deadline_missed;
  out["samples_lost"] = stats.samples_lost;
  return out;
}

Json writer_json(const WriterStats& stats) {
  return Json{{"published", stats.published},
              {"refused_total", stats.refused_total()},
              {"refused", reason_counts_json(stats.refused)},
              {"transport_failures", stats.transport_failures},
              {"deadline_missed", stats.deadline_missed}};
}

}  // namespace qvsim::bus
