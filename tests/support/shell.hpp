#pragma once
// Shell and file helpers of the tests that drive the CLI, openssl, the host scripts
// (deploy/hosts) and `ip netns`.
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace qvsim::testing {

/// Whether the test tooling is promised: CI=true (CI and `.ci/run`), where tools/install-deps.sh
/// and tools/test.sh have installed every package and npm module. A test whose tool is missing
/// then fails instead of skipping.
inline bool tooling_promised() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

/// Runs a shell command; its exit code (-1 if it did not exit normally).
inline int sh(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// The stdout of a shell command.
inline std::string output_of(const std::string& cmd) {
  std::string out;
  const std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
  std::array<char, 4096> buffer{};
  while (pipe && std::fgets(buffer.data(), buffer.size(), pipe.get()) != nullptr) {
    out += buffer.data();
  }
  return out;
}

/// The whole text of a file ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The sim time of the newest progress line ("[qvsim run] sim 12.34/300.00 s ...") in a
/// `qvsim run` log; 0 before the first.
inline double launcher_sim_time(const std::filesystem::path& log) {
  const std::string text = read_text(log);
  const std::string mark = "[qvsim run] sim ";
  const std::size_t at = text.rfind(mark);
  return at == std::string::npos ? 0.0 : std::atof(text.c_str() + at + mark.size());
}

/// Until `done()` holds (true) or `bound` has passed (false), looking every 50 ms.
template <class Done>
bool wait_until(Done done, std::chrono::milliseconds bound) {
  const auto give_up = std::chrono::steady_clock::now() + bound;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= give_up) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

/// For a failure message: where a run's log is, and what in it tells why — its error, warning
/// and exit lines (at most 30) and its last 20 lines. CI keeps no temporary files, so the
/// message must carry the reason itself.
inline std::string see(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::vector<std::string> lines;
  std::vector<std::string> telling;
  for (std::string line; std::getline(in, line);) {
    for (const char* mark : {"[error]", "[warning]", "[critical]", "warning:", "exited with code", "ERROR", "stopping"}) {
      if (line.find(mark) != std::string::npos) {
        if (telling.size() < 30) {
          telling.push_back(line);
        }
        break;
      }
    }
    lines.push_back(std::move(line));
  }
  std::string out = "see " + log.string();
  if (lines.empty()) {
    return out + " (empty or missing)";
  }
  out += "\n--- its error, warning and exit lines:\n";
  for (const std::string& line : telling) {
    out += line + "\n";
  }
  out += "--- its last lines:\n";
  for (std::size_t i = lines.size() > 20 ? lines.size() - 20 : 0; i < lines.size(); ++i) {
    out += lines[i] + "\n";
  }
  return out;
}

/// What a command printed and how it ended.
struct ProcessResult final {
  int exit_code = -1;  ///< -1 if it did not exit normally
  std::string out;
  std::string err;
};

/// Runs `binary args` (args as shell words) with stdout and stderr captured through files in
/// `dir`, as a user's shell would run it.
inline ProcessResult run_captured(const std::string& binary, const std::string& args, const std::filesystem::path& dir) {
  const std::string cmd = "'" + binary + "' " + args + " >'" + (dir / "stdout").string() + "' 2>'" +
                          (dir / "stderr").string() + "'";
  ProcessResult run;
  run.exit_code = sh(cmd);
  run.out = read_text(dir / "stdout");
  run.err = read_text(dir / "stderr");
  return run;
}

}  // namespace qvsim::testing
