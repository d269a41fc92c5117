#include "bus/stats_json.hpp"

#include <string>

namespace qvsim::bus {

using core::JsonObject;

namespace {

JsonObject reason_counts_json(const messages::ReasonCounts& counts) {
  JsonObject out;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] != 0) {
      out.set(messages::reason_name(static_cast<messages::Reason>(i)), counts[i]);
    }
  }
  return out;
}

}  // namespace

JsonObject reader_json(const ReaderStats& stats) {
  JsonObject out;
  out.set("accepted", stats.accepted)
      .set("rejected_total", stats.rejected_total())
      .set("rejected", reason_counts_json(stats.rejected));
  if (!stats.last_rejection.ok()) {
    out.set("last_rejection", std::string(messages::reason_name(stats.last_rejection.reason)) + " (" +
                                  std::string(stats.last_rejection.field) + ")");
  }
  return out.set("queue_overflow", stats.queue_overflow)
      .set("deadline_missed", stats.deadline_missed)
      .set("samples_lost", stats.samples_lost);
}

JsonObject writer_json(const WriterStats& stats) {
  JsonObject out;
  return out.set("published", stats.published)
      .set("refused_total", stats.refused_total())
      .set("refused", reason_counts_json(stats.refused))
      .set("transport_failures", stats.transport_failures)
      .set("deadline_missed", stats.deadline_missed);
}

}  // namespace qvsim::bus
