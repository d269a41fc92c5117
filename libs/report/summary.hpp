#pragma once
// The key figures of `qvsim report` as DIR/report.json (read by tools/plots/report_plots.py for
// index.html) and as DIR/summary.md (for a person). Both say loudly when the recording was read
// in tolerant mode and is incomplete.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "physics/quaternion.hpp"
#include "report/data.hpp"
#include "report/figures.hpp"

namespace qvsim::report {

/// One fault of the run as `qvsim run` summed it up (RUNDIR/summary.json "faults"), as table cells.
struct FaultRow final {
  std::string name;
  std::string what;       ///< "pause sensors", "delay sensors qvsim/measurement/vector 0.2 s", ...
  std::string at;         ///< sim time of the injection, or why it did not apply
  std::string detection;  ///< latency and the sign, or "-"
  std::string recovery;   ///< back / recovered / reconverged, or "-"
  std::string effect;     ///< what the receivers counted (topic faults, loss, partition)
};

/// What the report says besides the figures.
struct ReportContext final {
  std::filesystem::path input;      ///< FILE.mcap or RUNDIR, as given
  bool tolerant = false;            ///< --tolerant was given
  std::string scenario_source;      ///< where the scenario came from ("" = nowhere)
  std::string scenario_note;        ///< why there is no target, if so
  std::optional<physics::Quat> target_q_RN;
  std::vector<std::string> run_files;  ///< the RUNDIR's other files (summary.json, <service>.json, ...)
  std::vector<FaultRow> faults;        ///< from RUNDIR/summary.json (none for a bare FILE.mcap)
  std::string plot_note;            ///< what became of the plots
};

/// DIR/report.json; throws std::runtime_error when it cannot be written.
void write_report_json(const std::filesystem::path& dir, const Recording& recording, const Series& series,
                       const Figures& figures, const ReportContext& context);

/// DIR/summary.md; throws std::runtime_error when it cannot be written.
void write_summary_md(const std::filesystem::path& dir, const Recording& recording, const Series& series,
                      const Figures& figures, const ReportContext& context);

/// "the recording is incomplete: ..." in tolerant mode after a scan that stopped early; "" else.
std::string incomplete_warning(const Recording& recording);

}  // namespace qvsim::report
