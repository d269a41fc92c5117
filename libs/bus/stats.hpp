#pragma once
// Counters a Reader/Writer reports (docs/design/architecture.md, "Errors and bad input": invalid
// samples are counted per topic and reason and reported in ServiceStatus and the run summary).
#include <cstdint>
#include <numeric>

#include "messages/validation.hpp"

namespace qvsim::bus {

struct ReaderStats final {
  std::uint64_t accepted = 0;         ///< valid samples handed to the service
  messages::ReasonCounts rejected{};  ///< invalid samples, by reason; never handed out
  messages::Verdict last_rejection;   ///< the most recent rejection (ok if none)
  std::uint64_t queue_overflow = 0;   ///< valid samples the take() queue had no room for
  std::uint64_t history_skipped = 0;  ///< valid samples before ReaderOptions::from_tick, dropped
  // From the vendor, where it offers them (always 0 on the in-process backend):
  std::uint64_t deadline_missed = 0;     ///< requested-deadline-missed, total
  std::uint64_t liveliness_changes = 0;  ///< liveliness-changed notifications
  std::int32_t writers_alive = 0;
  std::int32_t writers_not_alive = 0;
  std::uint64_t samples_lost = 0;  ///< the vendor's sample-lost total (best effort gaps)
  std::uint32_t matched_writers = 0;

  std::uint64_t rejected_total() const { return std::accumulate(rejected.begin(), rejected.end(), std::uint64_t{0}); }
};

struct WriterStats final {
  std::uint64_t published = 0;
  messages::ReasonCounts refused{};      ///< write() calls whose sample failed validation (not sent)
  std::uint64_t transport_failures = 0;  ///< the vendor refused the sample (e.g. blocked too long)
  // From the vendor, where it offers them (always 0 on the in-process backend):
  std::uint64_t deadline_missed = 0;  ///< offered-deadline-missed, total
  std::uint64_t liveliness_lost = 0;
  std::uint32_t matched_readers = 0;

  std::uint64_t refused_total() const { return std::accumulate(refused.begin(), refused.end(), std::uint64_t{0}); }
};

}  // namespace qvsim::bus
