#pragma once
// The counters of a reader or writer (bus/stats.hpp) as JSON objects, for the summaries the
// services write on exit (docs/services.md) and the launcher reads back (core/json_fields.hpp):
//
//   reader {"accepted", "rejected_total", "rejected": {reason: n, ... non-zero only},
//           "last_rejection" (only after one), "queue_overflow", "history_skipped",
//           "deadline_missed", "samples_lost"}
//   writer {"published", "refused_total", "refused": {reason: n, ...}, "transport_failures",
//           "deadline_missed"}
//
// The totals and the last rejection's text are derived: written, not read back. The vendor's
// liveliness and match counts are not part of a summary (they are live figures).
#include <optional>
#include <string>

#include "bus/stats.hpp"
#include "core/json_fields.hpp"

namespace qvsim::bus {

/// messages::ReasonCounts as {"reason": count, ...} with the non-zero counts only; reading back
/// refuses an unknown reason name or a count that is not a non-negative integer.
struct ReasonCountsCodec final {
  static core::Json to(const messages::ReasonCounts& counts);
  static bool from(const core::Json& in, messages::ReasonCounts& counts);
};

/// "non_finite (torque_B)" for the last rejection; none before the first.
std::optional<std::string> last_rejection_text(const ReaderStats& stats);

template <core::FieldsOf<ReaderStats> S, class Visit>
void fields(S& s, Visit& v) {
  v("accepted", s.accepted);
  v.derived("rejected_total", s.rejected_total());
  v("rejected", s.rejected, ReasonCountsCodec{});
  v.derived("last_rejection", last_rejection_text(s));
  v("queue_overflow", s.queue_overflow);
  v("history_skipped", s.history_skipped);
  v("deadline_missed", s.deadline_missed);
  v("samples_lost", s.samples_lost);
}

template <core::FieldsOf<WriterStats> S, class Visit>
void fields(S& s, Visit& v) {
  v("published", s.published);
  v.derived("refused_total", s.refused_total());
  v("refused", s.refused, ReasonCountsCodec{});
  v("transport_failures", s.transport_failures);
  v("deadline_missed", s.deadline_missed);
}

inline core::Json reader_json(const ReaderStats& stats) { return core::write_fields(stats); }
inline core::Json writer_json(const WriterStats& stats) { return core::write_fields(stats); }

}  // namespace qvsim::bus
