#!/usr/bin/env bash
# Runs all tests: installs what is missing, builds what is stale, then ctest.
#   tools/test.sh          every test except the long ones labelled "slow"
#   tools/test.sh --slow   the slow ones too (1e6-step drifts, full Monte Carlo campaigns)
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh
# Test tooling from npm (pinned in package-lock.json): Foxglove's MCAP reader, an independent check
# of our recordings. Reinstalled only when the lock file changed.
node_dir=tests/mcap/node
if [ ! -f "$node_dir/node_modules/.package-lock.json" ] || [ "$node_dir/package-lock.json" -nt "$node_dir/node_modules/.package-lock.json" ]; then
  npm ci --prefix "$node_dir" --no-audit --no-fund --loglevel=error
fi
args=(--preset default)
if [ "${1:-}" != "--slow" ]; then
  args+=(-LE slow)
fi
ctest "${args[@]}"
