#pragma once
// `qvsim hosts up N [--prefix P]` / `qvsim hosts down [--prefix P]`: the emulated hosts of
// deploy/hosts (network namespaces P-h1..P-hN on a bridge in P-br, addresses 10.77.0.<i>). Runs
// deploy/hosts/up.sh and down.sh, the one implementation, so the scripts and the CLI cannot
// drift apart. Needs root. Exit codes: the script's (0 ok), 2 bad input.
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_hosts_command(Command qvsim);

}  // namespace qvsim::cli
