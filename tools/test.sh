#!/usr/bin/env bash
# Runs all tests: installs what is missing, builds what is stale, then ctest.
#   tools/test.sh          every test except the long ones labelled "slow"
#   tools/test.sh --slow   the slow ones too (1e6-step drifts, full Monte Carlo campaigns)
#   tools/test.sh --asan   then the same tests again under AddressSanitizer + UBSan (preset asan:
#                          clang-14, build-asan/; suppressions: tools/sanitizers/lsan.supp), but
#                          for the repetition matrices (label "repeats", tests/CMakeLists.txt)
#   tools/test.sh --fuzz   then every libFuzzer target for QVSIM_FUZZ_SECONDS (default 15, in CI 10) each
#                          (built in build-asan/ too; seeds fuzz/corpus/<target>/)
#   --skip-default         leaves the default build and tests out (to rerun one stage alone)
#   CI=true (environment)  adds --asan and --fuzz: CI runs all three stages (.ci/run)
# The default build stays a plain Release build in build/. One instrumented tree, build-asan/,
# serves the sanitizer suite and the fuzzers (the libraries they fuzz carry libFuzzer's coverage
# hooks too: fuzz/CMakeLists.txt), so CI compiles the sources twice, not three times. The default
# tests leave more than half of the machine idle (they wait on lockstep barriers and sockets), so
# the instrumented build runs beside them at the lowest CPU priority (nice 19: it takes only what
# the tests leave); the fuzzers run one per core. Each stage prints its time; measured on this
# 2-core machine in docs/performance.md ("CI stages").
set -euo pipefail
cd "$(dirname "$0")/.."

slow=false
asan=false
fuzz=false
default=true
for arg in "$@"; do
  case "$arg" in
    --slow) slow=true ;;
    --asan) asan=true ;;
    --fuzz) fuzz=true ;;
    --skip-default) default=false ;;
    *) echo "usage: tools/test.sh [--slow] [--asan] [--fuzz] [--skip-default]" >&2; exit 2 ;;
  esac
done
if [ "${CI:-}" = true ]; then
  asan=true
  fuzz=true
fi
label_filter=()
if ! $slow; then
  label_filter=(-LE slow)
fi
# Each stage's time, and at the end the total, with a loud warning past CI's budget of 30 min (a
# warning, not a failure: CI's own limit is 90 min). docs/performance.md, "CI stages".
stage_start=$SECONDS
stage_times=()
stage_done() {
  stage_times+=("$1: $((SECONDS - stage_start)) s")
  echo "test.sh: $1 took $((SECONDS - stage_start)) s" >&2
  stage_start=$SECONDS
}
report_times() {
  local status=$?
  echo "test.sh: stage times: ${stage_times[*]:-none}; total $SECONDS s ($((SECONDS / 60)) min $((SECONDS % 60)) s)" >&2
  if [ "$SECONDS" -gt 1800 ]; then
    echo "test.sh: ########################################################################" >&2
    echo "test.sh: WARNING: the tests took $((SECONDS / 60)) min, over the 30 min budget of CI" >&2
    echo "test.sh: ########################################################################" >&2
  fi
  return $status
}
# The instrumented build that runs beside the default tests, if any: stopped when the script ends
# early, so a failed default stage leaves no compiler running.
background_build=
built_beside_tests=false
stop_background_build() {
  if [ -n "$background_build" ]; then
    kill -- "-$background_build" 2>/dev/null || kill "$background_build" 2>/dev/null || true
  fi
}
trap 'stop_background_build; report_times' EXIT

# The suite's DDS ports: domain d uses UDP 7400 + 250 d (+ offsets), so every domain above 101 lies
# in Linux's ephemeral range (32768-60999). With many participants coming and going in parallel
# tests, another participant's send socket, bound to a random ephemeral port, can take a domain's
# discovery multicast port first: Cyclone then cannot create the domain and a Fast DDS participant
# hears no discovery (a lockstep run fails at start-up, "not matched within 10 s"; docs/dds.md,
# "Domain ids and ephemeral ports"). As root, the tests therefore run in a network namespace of their
# own (only lo, up) whose ephemeral range, 1024-7399, lies below every DDS port. Without root they
# run as they are. QVSIM_TEST_NETNS=0 turns it off.
in_test_netns() {
  if [ "$(id -u)" != 0 ] || [ "${QVSIM_TEST_NETNS:-1}" = 0 ]; then
    "$@"
  elif ! unshare --net true 2>/dev/null; then
    echo "test.sh: cannot make a network namespace here (unshare --net failed): the tests run in this one" >&2
    "$@"
  else
    unshare --net sh -c 'ip link set lo up && echo "1024 7399" >/proc/sys/net/ipv4/ip_local_port_range && exec "$@"' \
      sh "$@"
  fi
}

tools/install-deps.sh
# Test tooling from npm (pinned in package-lock.json): Foxglove's MCAP reader, an independent check
# of our recordings. Reinstalled only when the lock file changed.
node_dir=tests/mcap/node
if [ ! -f "$node_dir/node_modules/.package-lock.json" ] || [ "$node_dir/package-lock.json" -nt "$node_dir/node_modules/.package-lock.json" ]; then
  npm ci --prefix "$node_dir" --no-audit --no-fund --loglevel=error
fi
stage_done "packages and npm modules"
if $default; then
  tools/build.sh
  stage_done "default build"
fi
if ($asan || $fuzz) && [ ! -f build-asan/CMakeCache.txt ]; then
  cmake --preset asan >/dev/null
fi
if $default; then
  if $asan || $fuzz; then
    # Its own process group (set -m), so that stop_background_build ends the compilers too.
    set -m
    nice -n 19 cmake --build --preset asan >build-asan/background-build.log 2>&1 &
    background_build=$!
    built_beside_tests=true
    set +m
  fi
  in_test_netns ctest --preset default "${label_filter[@]}"
  stage_done "default tests$($built_beside_tests && echo ' (ASan + UBSan build beside them)')"
fi

if $asan || $fuzz; then
  if [ -n "$background_build" ]; then
    build_status=0
    wait "$background_build" || build_status=$?
    background_build=
    if [ "$build_status" != 0 ]; then
      tail -n 80 build-asan/background-build.log >&2
      echo "test.sh: the ASan + UBSan build failed (log: build-asan/background-build.log)" >&2
      exit 1
    fi
  fi
  # The sanitizer build (a no-op when it finished beside the default tests).
  cmake --build --preset asan
  stage_done "ASan + UBSan build$($built_beside_tests && echo ' (what was left after the default tests)')"
fi
if $asan; then
  # The whole suite again, instrumented (clang, -O1, assertions on). The sanitizers' options are
  # in the asan test preset; the vendor DDS libraries are not instrumented, so only their leaks at
  # exit are suppressed, each entry justified in the suppressions file.
  # Not the repetition matrices (label "repeats": the 16 vendor assignments, secure starts in a
  # row, the lockstep campaign on every vendor): the default stage ran them, and each of their code
  # paths runs here once already.
  in_test_netns ctest --preset asan -LE "$($slow && echo repeats || echo 'slow|repeats')"
  stage_done "ASan + UBSan tests"
fi

if $fuzz; then
  # Every fuzzer for a fixed time from its committed seeds (plus the shipped scenarios for the
  # loaders). A crash, sanitizer report, leak, timeout (10 s per input), an allocation above
  # 64 MB (inputs are a few KB: nothing may allocate by a length it read) or RSS above 1 GB fails
  # the stage and leaves the input in build-asan/fuzz-artifacts/. Reproduce one with
  #   build-asan/fuzz/<target>_fuzzer build-asan/fuzz-artifacts/<file>
  cmake --build --preset fuzz  # the fuzzers only; a no-op after the asan stage
  seconds="${QVSIM_FUZZ_SECONDS:-15}"
  if [ "${CI:-}" = true ] && [ -z "${QVSIM_FUZZ_SECONDS:-}" ]; then
    seconds=10  # CI's budget (30 min for all stages): 13 targets × 10 s, one per core
  fi
  export ASAN_SYMBOLIZER_PATH=/usr/bin/llvm-symbolizer-14  # readable stacks in a finding's report
  mkdir -p build-asan/fuzz-artifacts build-asan/fuzz-logs
  # One libFuzzer process is one thread: as many at a time as there are cores, each with the whole
  # of its time on a core of its own.
  fuzz_one() {
    local exe=$1 target corpus log
    target=$(basename "$exe" _fuzzer)
    corpus=build-asan/fuzz-corpus/$target  # grows across local runs; CI starts from the seeds
    mkdir -p "$corpus"
    local inputs=("$corpus" "fuzz/corpus/$target") extra=()
    case "$target" in
      *_scenario) inputs+=(scenarios); extra+=(-dict=fuzz/scenario.dict) ;;
    esac
    log=build-asan/fuzz-logs/$target.log
    if ! "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=1024 -malloc_limit_mb=64 \
        -print_final_stats=1 -artifact_prefix="build-asan/fuzz-artifacts/$target-" "${extra[@]}" "${inputs[@]}" \
        >"$log" 2>&1; then
      tail -n 60 "$log" >&2
      echo "test.sh: fuzzer $target found a problem (log: $log, input: build-asan/fuzz-artifacts/)" >&2
      return 1
    fi
    local runs
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    echo "fuzz $target: ${runs:-?} inputs in ${seconds} s, no finding" >&2
  }
  cores=$(nproc)
  running=0
  fuzz_failed=false
  for exe in build-asan/fuzz/*_fuzzer; do
    if [ "$running" -ge "$cores" ]; then
      wait -n || fuzz_failed=true
      running=$((running - 1))
    fi
    fuzz_one "$exe" &
    running=$((running + 1))
  done
  while [ "$running" -gt 0 ]; do
    wait -n || fuzz_failed=true
    running=$((running - 1))
  done
  if $fuzz_failed; then
    echo "test.sh: the fuzz stage failed (logs: build-asan/fuzz-logs/)" >&2
    exit 1
  fi
  stage_done "fuzz build and runs"
fi
