#pragma once
// `qvsim propagate`: one attitude trajectory to CSV (flags: `qvsim propagate --help`). Composes
// core (scenario file, integrator factory) and physics; holds no physics itself.
//
// Exit codes: 0 done; 1 the integration failed mid-run or produced a result that is not usable
// (experiments::RunPlan::check_results: the rows computed so far are written, never inf or NaN) or
// the output could not be written; 2 bad input (flags or scenario file, an initial state whose
// energy or momentum is not finite, more than experiments::kMaxTrajectorySteps steps), with a
// message naming the flag or FILE:LINE and the reason.
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_propagate_command(Command qvsim);

}  // namespace qvsim::cli
