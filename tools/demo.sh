#!/usr/bin/env bash
# The main job: installs what is missing, builds what is stale, then runs the paper's numerical
# examples (seed §9A/§9B) and the filter comparison (seed §9C) and prints their summaries.
# (The distributed DDS demo scenario replaces this once the services exist.)
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh
out=${1:-out/demo}
mkdir -p "$out"
build/bin/qvsim paper --out "$out/paper"
build/bin/qvsim fig9 --out "$out/fig9"
echo
cat "$out/paper/summary.md"
echo
cat "$out/fig9/summary.md"
