#pragma once
// `qvsim report FILE.mcap|RUNDIR --out DIR [--tolerant] [--no-plots]`: the analysis of one
// recording (docs/recording.md). RUNDIR is a `qvsim run` directory: its run.mcap is read, and its
// scenario.yaml stands in when the recording carries no "qvsim.scenario" metadata. A split
// recording (FILE, then FILE's stem + _001, _002, ...: mcap/split_parts.hpp) is read part after
// part as one run, with the same figures as the same run recorded unsplit.
//
// Reads the file with libs/mcap's validating reader. Strict by default: a bad or truncated file
// (also one a killed recorder left without its Footer) is an error naming the file, the byte
// offset and the reason, exit 2, and nothing is written. --tolerant reports the valid prefix of
// such a file instead, saying so on stderr, at the top of summary.md and in index.html.
//
// Writes into DIR (created if missing; an earlier report's files there are removed first, so none
// of them passes for this one's): the CSVs of report_tables.hpp, report.json and summary.md with
// the figures of report_figures.hpp, and the PNG plots and index.html that
// tools/plots/report_plots.py draws with Debian's /usr/bin/python3 + matplotlib (skipped, with
// the reason on stderr and in summary.md, if either is missing).
//
// Exit 0 on success (also when the plots were skipped), 1 if an output could not be written or
// the plot script failed, 2 for bad flags or an unreadable recording.
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_report_command(Command qvsim);

}  // namespace qvsim::cli
