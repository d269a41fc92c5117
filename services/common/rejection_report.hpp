#pragma once
// How services report rejected input: rate-limited warnings and per-reason totals (the JSON of
// the per-reason counters: bus::ReasonCountsCodec).
#include <cstdint>

#include "messages/validation.hpp"

namespace qvsim::services {

/// Warn for the first few of a kind, then only every 1000th: a flood of bad input must not become
/// a flood of log lines (the counters keep the full picture).
bool worth_logging(std::uint64_t count);

/// Sum over all reasons.
std::uint64_t total(const messages::ReasonCounts& counts);

}  // namespace qvsim::services
