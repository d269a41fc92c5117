#pragma once
// Runs one of the Python plot scripts (tools/plots/) for `qvsim paper`, `fig9` and `report`. The
// scripts' contract: `PYTHON SCRIPT OUT_DIR`, exit 0 when the plots are written, 3 when a plotting
// library (matplotlib, numpy) cannot be imported (a skip, not a failure), anything else a failure.
// Their stdout, then their stderr, go to OUT_DIR/plots.log (libs/process runs them).
#include <filesystem>
#include <string>

namespace qvsim::cli {

struct PlotScriptResult final {
  enum class Outcome { written, skipped, failed };
  Outcome outcome = Outcome::failed;
  /// skipped: why, in words (the log's last line where the script said it); failed: "exit status
  /// N: " and the log's last line; written: empty
  std::string reason;
};

PlotScriptResult run_plot_script(const std::string& python, const std::string& script,
                                 const std::filesystem::path& out_dir);

}  // namespace qvsim::cli
