// qvsim: the user CLI. One CLI11 subcommand per verb, each declared in its own file; the verbs
// compose the libraries.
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

int main(int argc, char** argv) {
  namespace cli = qvsim::cli;
  CLI::App qvsim("qvsim: spacecraft attitude simulation, its services and their recordings", "qvsim");
  cli::configure_app(qvsim);
  const std::vector<cli::Verb> verbs = {
      cli::add_propagate_command(qvsim), cli::add_paper_command(qvsim),  cli::add_fig9_command(qvsim),
      cli::add_run_command(qvsim),       cli::add_hosts_command(qvsim),  cli::add_keystore_command(qvsim),
      cli::add_report_command(qvsim),    cli::add_fault_command(qvsim),  cli::add_replay_command(qvsim),
      cli::add_mcap_command(qvsim),
  };
  qvsim.footer("Each command has its own --help. Exit codes: 0 ok, 1 the command failed, 2 bad input.");
  return cli::run_command_line(qvsim, verbs, argc, argv);
}
