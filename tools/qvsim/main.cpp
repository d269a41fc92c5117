// qvsim: the user CLI. Thin dispatch to one command per file; the commands compose the libraries.
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "fault_command.hpp"
#include "fig9_command.hpp"
#include "hosts_command.hpp"
#include "keystore_command.hpp"
#include "mcap_command.hpp"
#include "paper_command.hpp"
#include "propagate_command.hpp"
#include "replay_command.hpp"
#include "report_command.hpp"
#include "run_command.hpp"

namespace {

constexpr const char* kUsage =
    "usage: qvsim <command> [flags]\n"
    "\n"
    "commands:\n"
    "  propagate   integrate one attitude trajectory to CSV (qvsim propagate --help)\n"
    "  paper       reproduce the paper's numerical examples 9A/9B: CSVs, plots, summary.md\n"
    "              (qvsim paper --help)\n"
    "  fig9        reproduce the paper's filter comparison 9C: fig9.csv, fig9.png, summary.md\n"
    "              (qvsim fig9 --help)\n"
    "  run         run the four services (processes or in-process) on a scenario, summary.json\n"
    "              (qvsim run --help)\n"
    "  hosts       emulated hosts (network namespaces) for run --deployment: hosts up N | hosts down\n"
    "              (qvsim hosts --help)\n"
    "  keystore    DDS Security keystore for run --secure: keystore init DIR | keystore add DIR NAME\n"
    "              (qvsim keystore --help)\n"
    "  report      plots, index.html and summary.md of a recording (FILE.mcap or a run directory)\n"
    "              (qvsim report --help)\n"
    "  fault       inject a fault into a running qvsim run: fault --run DIR KIND ... (qvsim fault --help)\n"
    "  replay      republish a recording's samples on the bus (qvsim replay --help)\n"
    "  mcap        inspect or recover a recording: mcap info FILE | mcap recover FILE [--out F]\n";

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + (argc > 1 ? 2 : argc), argv + argc);
  const std::string_view command = argc > 1 ? argv[1] : "";
  try {
    if (command == "propagate") {
      return qvsim::cli::run_propagate_command(args);
    }
    if (command == "paper") {
      return qvsim::cli::run_paper_command(args);
    }
    if (command == "run") {
      return qvsim::cli::run_run_command(args);
    }
    if (command == "report") {
      return qvsim::cli::run_report_command(args);
    }
    if (command == "fault") {
      return qvsim::cli::run_fault_command(args);
    }
    if (command == "replay") {
      return qvsim::cli::run_replay_command(args);
    }
    if (command == "mcap") {
      return qvsim::cli::run_mcap_command(args);
    }
    if (command == "hosts") {
      return qvsim::cli::run_hosts_command(args);
    }
    if (command == "keystore") {
      return qvsim::cli::run_keystore_command(args);
    }
    if (command == "fig9") {
      return qvsim::cli::run_fig9_command(argc - 1, argv + 1);
    }
  } catch (const std::exception& e) {
    // The commands report expected failures themselves; this is the last line of defence.
    std::fprintf(stderr, "qvsim %s: unexpected error: %s\n", argv[1], e.what());
    return 1;
  }
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (command.empty()) {
    std::fputs("qvsim: no command given\n", stderr);
  } else {
    std::fprintf(stderr, "qvsim: unknown command '%s'\n", argv[1]);
  }
  std::fputs(kUsage, stderr);
  return 2;
}
