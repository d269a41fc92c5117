// qvsim: the user CLI. One subcommand per verb, each declared in its own file; the verbs
// compose the libraries.
#include <array>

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

int main(int argc, char** argv) {
  namespace cli = qvsim::cli;
  const std::array<cli::VerbFactory, 10> verbs = {
      cli::add_propagate_command, cli::add_paper_command,  cli::add_fig9_command,   cli::add_run_command,
      cli::add_hosts_command,     cli::add_keystore_command, cli::add_report_command, cli::add_fault_command,
      cli::add_replay_command,    cli::add_mcap_command,
  };
  return cli::run_command_line("qvsim", "qvsim: spacecraft attitude simulation, its services and their recordings",
                               "Each command has its own --help. Exit codes: 0 ok, 1 the command failed, 2 bad input.",
                               verbs, argc, argv);
}
