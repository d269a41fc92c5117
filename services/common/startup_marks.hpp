#pragma once
// A service's start-up timeline (issue 17; bench/pipeline_startup.cpp reads it): named instants
// in seconds of CLOCK_MONOTONIC, which is one clock for every process of a host (since boot), so
// that the launcher's marks and every service's line up without a common epoch. Not comparable
// between hosts. A mark keeps its first instant: a wait loop may mark on every pass.
//
// Names: "run" (the service's endpoints exist, its run() began), "<what> k/n" (the k-th of the n
// peers a start-up wait counts has matched; the count's own side of the match, writer or reader),
// "matched" (the wait is over), and what a service adds ("first_tick", "last_tick").
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace qvsim::services {

using StartupMarks = std::map<std::string, double>;

/// CLOCK_MONOTONIC now, seconds.
double monotonic_s();

/// Sets marks[name] to now unless it is set already.
void mark_once(StartupMarks& marks, std::string_view name);

/// Marks "<what> k/wanted" for every k ≤ min(matched, wanted) not marked yet (a count that jumps
/// by two marks both at once).
void mark_matched(StartupMarks& marks, std::string_view what, std::uint32_t matched, std::uint32_t wanted);

}  // namespace qvsim::services
