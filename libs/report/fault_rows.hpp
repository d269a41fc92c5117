#pragma once
// The fault table of `qvsim report RUNDIR`: one row per fault of the run's summary.json (qvsim
// run's "faults" member, launch/fault_metrics.hpp says what it holds), in words: what was
// injected, when, how it was detected, how the run recovered and what the receivers counted.
#include <vector>

#include "core/json_file.hpp"
#include "report/summary.hpp"

namespace qvsim::report {

/// The rows of summary.json's "faults", in its order; none if it has no such object.
std::vector<FaultRow> fault_rows(const core::Json& summary);

}  // namespace qvsim::report
