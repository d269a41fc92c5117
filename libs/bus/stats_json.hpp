#pragma once
// The counters of a reader or writer (bus/stats.hpp) as JSON objects, for the summaries the
// services write on exit (docs/services.md).
#include "bus/stats.hpp"
#include "core/json_file.hpp"

namespace qvsim::bus {

/// {"accepted", "rejected_total", "rejected": {reason: n, ... non-zero only}, "last_rejection",
///  "queue_overflow", "deadline_missed", "samples_lost"}
core::Json reader_json(const ReaderStats& stats);
/// {"published", "refused_total", "refused": {reason: n, ...}, "transport_failures", "deadline_missed"}
core::Json writer_json(const WriterStats& stats);

}  // namespace qvsim::bus
