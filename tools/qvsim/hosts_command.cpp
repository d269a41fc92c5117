#include "hosts_command.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <vector>

#include "cli_args.hpp"
#include "launch/deployment.hpp"

namespace qvsim::cli {
namespace {

constexpr FlagSpec kFlags[] = {
    {"--prefix", "PREFIX", "namespace prefix (default qvsim): hosts PREFIX-h1.., bridge PREFIX-br"},
    {"--help", "", "this text"},
};

constexpr const char* kUsageHead =
    "usage: qvsim hosts up N [--prefix P]   make N host namespaces P-h1..P-hN (10.77.0.1..N) on a bridge\n"
    "       qvsim hosts down [--prefix P]   remove them\n"
    "Runs deploy/hosts/up.sh / down.sh (root needed). Nothing touches the machine's own interfaces.\n\nflags:\n";

/// bash SCRIPT ARGS..., waited for; its exit code (127 when it could not be run).
int run_script(const std::filesystem::path& script, const std::vector<std::string>& args) {
  std::vector<std::string> text{"/bin/bash", script.string()};
  text.insert(text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : text) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    std::perror("qvsim hosts: fork");
    return 1;
  }
  if (pid == 0) {
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace

int run_hosts_command(std::span<const std::string> args) {
  try {
    if (args.empty() || (args.front() != "up" && args.front() != "down")) {
      if (!args.empty() && args.front() == "--help") {
        std::fputs(kUsageHead, stdout);
        std::fputs(flags_help(kFlags).c_str(), stdout);
        return 0;
      }
      throw UsageError("expected 'up N' or 'down'");
    }
    const bool up = args.front() == "up";
    std::span<const std::string> rest = args.subspan(1);
    std::vector<std::string> script_args;
    if (up) {
      if (rest.empty() || rest.front().starts_with("-")) {
        throw UsageError("up: the number of hosts N is missing");
      }
      const long n = parse_integer("N", rest.front(), 1);
      if (n > 250) {
        throw UsageError("N: at most 250 hosts (10.77.0.1..250), got " + rest.front());
      }
      script_args.push_back(std::to_string(n));
      rest = rest.subspan(1);
    }
    const ParsedFlags flags = ParsedFlags::parse(rest, kFlags);
    if (flags.has("--help")) {
      std::fputs(kUsageHead, stdout);
      std::fputs(flags_help(kFlags).c_str(), stdout);
      return 0;
    }
    const std::string prefix = flags.value("--prefix").value_or("qvsim");
    if (!launch::is_plain_name(prefix, 8)) {
      throw UsageError("--prefix: 1..8 letters, digits or '-', got '" + prefix + "'");
    }
    script_args.push_back(prefix);
    return run_script(std::filesystem::path(QVSIM_DEPLOY_DIR) / "hosts" / (up ? "up.sh" : "down.sh"), script_args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "qvsim hosts: %s\n%s%s", e.what(), kUsageHead, flags_help(kFlags).c_str());
    return 2;
  }
}

}  // namespace qvsim::cli
