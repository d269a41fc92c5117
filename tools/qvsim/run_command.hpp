#pragma once
// `qvsim run [SCENARIO] [flags]`: one simulation run of the four services (docs/services.md),
// each as its own process (`--dds fastdds|cyclone|SERVICE=VENDOR,...`) or all in this process on
// the in-process bus (`--dds inproc`, one thread per service).
//
// The launcher writes DIR/scenario.yaml (the scenario as run: --duration applied, since the
// service binaries take no duration flag) and points every service at it; streams the services'
// logs with a "[name] " prefix; prints progress about once a second of wall clock (sim time,
// real-time factor = sim time / wall time, pointing and estimate errors from its own bus reader,
// run_monitor.hpp); on Ctrl-C/SIGTERM stops every service (SIGINT, then SIGKILL after a grace
// period); and at the end combines the services' DIR/<name>.json with its own figures into
// DIR/summary.json. No scenario: the embedded scenarios/demo.yaml.
//
// Exit codes: 0 every service exited 0 and the run reached its last tick; 1 otherwise (a service
// failed, was killed, or the run was stopped or timed out); 2 bad input (flags or scenario).
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_run_command(Command qvsim);

}  // namespace qvsim::cli
