#include "plot_script.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

extern char** environ;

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
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::string python_arg = python;
  std::string script_arg = script;
  std::string dir_arg = out_dir.string();
  std::vector<char*> argv = {python_arg.data(), script_arg.data(), dir_arg.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    return skipped("cannot start " + python + " (" + std::strerror(rc) + ")");
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 0) {
    return {PlotScriptResult::Outcome::written, ""};
  }
  if (code == 3) {
    return skipped(last_line(log));
  }
  return {PlotScriptResult::Outcome::failed, "exit status " + std::to_string(code) + ": " + last_line(log)};
}

}  // namespace qvsim::cli
