#pragma once
// `qvsim replay FILE.mcap [--rate X] [--topics LIST] [--dds fastdds|cyclone] [--domain N]
//  [--interfaces ADDR,...] [--wait-readers N]` (docs/recording.md): republishes a recording's
// samples on the bus, unchanged, with the recorded timing divided by --rate (0: as fast as
// possible), e.g. the measurements of a run into a freshly started estimator:
//   build/bin/qvsim-estimator --scenario run/scenario.yaml --domain 7 --out again &
//   build/bin/qvsim replay run/run.mcap --topics measurements --rate 0 --domain 7 --wait-readers 1
// The bus uses the recording's QoS set, so the writers match the original run's readers.
// Exit codes: 0 done, 1 stopped or a sample was refused, 2 bad input (flags, damaged file).
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_replay_command(Command qvsim);

}  // namespace qvsim::cli
