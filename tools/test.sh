#!/usr/bin/env bash
# Runs all tests: installs what is missing, builds what is stale, then ctest.
#   tools/test.sh          every test except the long ones labelled "slow"
#   tools/test.sh --slow   the slow ones too (1e6-step drifts, full Monte Carlo campaigns)
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh
args=(--preset default)
if [ "${1:-}" != "--slow" ]; then
  args+=(-LE slow)
fi
ctest "${args[@]}"
