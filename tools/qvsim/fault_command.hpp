#pragma once
// `qvsim fault --run DIR KIND [flags]`: injects a fault into a running `qvsim run --out DIR` by
// joining its bus (DIR/control.json, run_control.hpp: the launcher's BusConfig, as service
// "operator", in the launcher's network namespace for a deployment) and publishing one
// FaultCommand on qvsim/fault (messages/fault_command.hpp):
//   delay | drop | duplicate | reorder   --target S --topic T (--delay-s X | --probability P)
//                                        [--at-s SIM_S] [--duration-s SIM_S]: the target's shim
//   kill        --target S [--restart-after-s X]     the launcher SIGKILLs it (0/none: the policy)
//   pause       --target S --duration-s WALL_S       SIGSTOP, SIGCONT after the duration
//   loss        --target S --peer S2 --percent P --duration-s WALL_S   nft between their hosts
//   partition   --target S --duration-s WALL_S       nft: the target's host cut off
//   clear       [--target S|*] [--id N]              ends fault N (default every fault) at S
// Times go out as whole ticks of the run (core/tick_grid.hpp): a topic fault's --at-s and
// --duration-s must lie on the tick grid (start_tick, duration_ticks), a wall-clock duration goes
// as the nearest whole ticks; a duration under one tick is refused, none: until cleared. It then prints the run's events for --wait-s seconds (default 2), where the
// services' shims and the launcher acknowledge the fault. Exit codes: 0 published (and
// matched by at least one reader), 1 no run to join or nobody listening, 2 bad input.
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_fault_command(Command qvsim);

}  // namespace qvsim::cli
