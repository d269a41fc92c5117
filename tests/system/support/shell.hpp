#pragma once
// Shell helpers of the system tests that drive the host scripts (deploy/hosts) and `ip netns`.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

namespace qvsim::testing {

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

}  // namespace qvsim::testing
