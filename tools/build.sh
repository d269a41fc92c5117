#!/usr/bin/env bash
# Configures (once) and builds qvsim in build/ with the default preset (Release, warnings as
# errors); a no-op when nothing is stale.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
if [ ! -f build/CMakeCache.txt ]; then
  cmake --preset default >/dev/null
fi
cmake --build --preset default
