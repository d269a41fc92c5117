#pragma once
// A tool run to its end, with its output: how qvsim runs openssl (the keystore), nft (network
// faults), python (the plots) and bash (the emulated hosts' scripts). The services of a run,
// which run beside the launcher, are ChildProcess (child_process.hpp). Both start the child with
// spawn.hpp: stdin /dev/null, no inherited descriptor above 2.
#include <string>
#include <vector>

namespace qvsim::process {

enum class Output {
  capture,  ///< into Finished::out and Finished::err
  inherit,  ///< the caller's own stdout and stderr (a script whose progress a person reads)
};

struct Finished final {
  int exit_code = 0;  ///< the program's; 128 + N when signal N ended it
  std::string out;    ///< its standard output (Output::capture)
  std::string err;    ///< its standard error (Output::capture)
};

struct Tool final {
  std::string program;            ///< a path; or, with search_path, a name looked up on PATH
  std::vector<std::string> args;  ///< after argv[0]
  bool search_path = false;
  Output output = Output::capture;
};

/// Runs the tool and waits for its end (no bound: the tools above end by themselves). Throws
/// std::runtime_error "cannot run PROGRAM: reason" when it cannot be started.
Finished run_to_end(const Tool& tool);

}  // namespace qvsim::process
