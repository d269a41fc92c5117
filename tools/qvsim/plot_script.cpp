#include "plot_script.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "process/run_to_end.hpp"

namespace qvsim::cli {
namespace {

std::string last_line(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::string last;
  while (std::getline(in, line)) {
    if (!line.empty()) {
      last = line;
    }
  }
  return last;
}

PlotScriptResult skipped(std::string reason) { return {PlotScriptResult::Outcome::skipped, std::move(reason)}; }

}  // namespace

PlotScriptResult run_plot_script(const std::string& python, const std::string& script,
                                 const std::filesystem::path& out_dir) {
  if (access(python.c_str(), X_OK) != 0) {
    return skipped(python + " is not an executable (" + std::strerror(errno) + ")");
  }
  if (access(script.c_str(), R_OK) != 0) {
    return skipped("cannot read the plot script " + script + " (" + std::strerror(errno) + ")");
  }
  const std::filesystem::path log = out_dir / "plots.log";
  process::Finished run;
  try {
    run = process::run_to_end(process::Tool{.program = python, .args = {script, out_dir.string()}});
  } catch (const std::runtime_error& e) {
    return skipped(e.what());
  }
  std::ofstream(log, std::ios::trunc) << run.out << run.err;
  const int code = run.exit_code;
  if (code == 0) {
    return {PlotScriptResult::Outcome::written, ""};
  }
  if (code == 3) {
    return skipped(last_line(log));
  }
  return {PlotScriptResult::Outcome::failed, "exit status " + std::to_string(code) + ": " + last_line(log)};
}

}  // namespace qvsim::cli
