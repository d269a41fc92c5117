#pragma once
// `qvsim mcap info FILE [--json]` and `qvsim mcap recover FILE [--out FILE] [--compression C]`
// (docs/recording.md):
//   info     what a recording holds, from one tolerant linear scan: complete or cut (valid bytes,
//            where and why the scan stopped), the Header, schemas, channels with message counts
//            and time ranges, chunks per compression (count, stored and uncompressed bytes), the
//            summary's Statistics, metadata and attachment names, records of unknown opcodes the
//            scan skipped. --json prints the same as one JSON object for scripts;
//   recover  rewrites a recording cut short (a killed recorder, a full disk) as a complete file
//            with a fresh index and summary: every message in a complete chunk is kept byte for
//            byte, with the schemas, channels, metadata and attachments (libs/mcap/mcap_recover.hpp);
//            its chunks are compressed as --compression says (default zstd, what the recorder
//            writes), whatever the input's were. Default output: FILE with ".recovered.mcap".
// Exit codes: 0 done (recover: everything kept), 1 info: the file is damaged beyond its valid
// prefix; recover: the file was written but something was dropped (the cut tail, records of
// unknown opcodes: counted on stderr), 2 bad input (flags, not an MCAP file).
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_mcap_command(Command qvsim);

}  // namespace qvsim::cli
