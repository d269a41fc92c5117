#include "hosts_command.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/cli_args.hpp"
#include "launch/deployment.hpp"
#include "process/run_to_end.hpp"

namespace qvsim::cli {
namespace {

constexpr const char* kFooter =
    "Runs deploy/hosts/up.sh / down.sh (root needed). Nothing touches the machine's own interfaces.\n"
    "Exit codes: the script's (0 ok), 2 bad input.";

struct Flags final {
  std::optional<std::string> prefix;
  std::optional<long> hosts;  // up N
};

/// bash SCRIPT ARGS..., waited for, its output the user's; its exit code.
int run_script(const std::filesystem::path& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv{script.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  try {
    return process::run_to_end(process::Tool{.program = "/bin/bash", .args = argv, .output = process::Output::inherit})
        .exit_code;
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "qvsim hosts: %s\n", e.what());
    return kExitFailed;
  }
}

int run(const Flags& flags, bool up) {
  const std::string prefix = flags.prefix.value_or("qvsim");
  if (!launch::is_plain_name(prefix, 8)) {
    throw UsageError("--prefix", "1..8 letters, digits or '-', got '" + prefix + "'");
  }
  std::vector<std::string> script_args;
  if (up) {
    script_args.push_back(std::to_string(*flags.hosts));
  }
  script_args.push_back(prefix);
  return run_script(std::filesystem::path(QVSIM_DEPLOY_DIR) / "hosts" / (up ? "up.sh" : "down.sh"), script_args);
}

}  // namespace

Verb add_hosts_command(Command qvsim) {
  Command app = add_command(qvsim, "hosts", "emulated hosts (network namespaces) for run --deployment");
  app.footer(kFooter);
  app.require_subcommand();
  const auto flags = std::make_shared<Flags>();
  add_text(app, "--prefix", flags->prefix, "PREFIX",
           "namespace prefix (default qvsim): hosts PREFIX-h1.., bridge PREFIX-br");
  // --prefix may also follow the subcommand ("hosts up 3 --prefix P"), so they pass it up.
  Command up = add_command(app, "up", "make N host namespaces P-h1..P-hN (10.77.0.1..N) on a bridge");
  up.fallthrough();
  add_integer(up, "N", flags->hosts, 1, 250, "", "the number of hosts, at most 250 (10.77.0.1..250)").required();
  add_command(app, "down", "remove them").fallthrough();
  return {app, [flags, up] { return run(*flags, up.parsed()); }};
}

}  // namespace qvsim::cli
