#!/usr/bin/env bash
# Installs every Debian 12 package qvsim needs to build, test and run; a no-op when all are
# present. Both README commands call it. Needs root only when something is missing.
set -euo pipefail

packages=(
  cmake g++ make ninja-build lld pkg-config  # the presets build with Ninja and link with lld
  libeigen3-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  nlohmann-json3-dev libcli11-dev  # summaries and service reports as JSON; the CLI's flags
  libssl-dev zlib1g-dev  # libcrypto's SHA-256 (truth_sha256), zlib's CRC-32 (MCAP)
  libzstd-dev liblz4-dev  # MCAP chunk compression: what the mcap CLI and Foxglove write
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-matplotlib python3-numpy
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools cyclonedds-dev cyclonedds-tools
  clang-14 libclang-rt-14-dev llvm-14  # the compiler of both presets; asan: sanitizers, libFuzzer, llvm-symbolizer-14
  iproute2  # ip netns: deploy/hosts, qvsim run --deployment
  nftables  # packet loss and partitions between emulated hosts, multicast-free discovery tests
  openssl   # qvsim keystore: the DDS Security CA, identities and signed documents
  tshark    # deploy/capture and the secure-run wire test: RTPS dissected (no setuid dumpcap: root only)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# npm runs the test tooling (tests/mcap/node); any Node.js >= 18 will do, Debian's if none is there.
if ! command -v npm >/dev/null 2>&1; then
  missing+=(nodejs npm)
fi
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing Debian packages: ${missing[*]}" >&2
  echo "install-deps: run as root (or: sudo apt-get install -y ${missing[*]})" >&2
  exit 1
fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
