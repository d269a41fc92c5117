#pragma once
// `qvsim mcap info FILE` and `qvsim mcap recover FILE [--out FILE]` (docs/recording.md):
//   info     what a recording holds — complete or cut (valid bytes, where and why the scan
//            stopped), channels with message counts and time ranges, metadata names;
//   recover  rewrites a recording cut short (a killed recorder, a full disk) as a complete file
//            with a fresh index and summary: every message in a complete chunk is kept byte for
//            byte (libs/mcap/mcap_recover.hpp). Default output: FILE with ".recovered.mcap".
// Exit codes: 0 done, 1 the file is damaged beyond its valid prefix (info on a cut file also says 1),
// 2 bad input (flags, not an MCAP file).
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_mcap_command(Command qvsim);

}  // namespace qvsim::cli
