#!/usr/bin/env bash
# deploy/hosts/block-multicast.sh PREFIX [--undo]: emulates a network without multicast for the
# hosts deploy/hosts/up.sh made with PREFIX. In every host namespace PREFIX-h<i> an nftables table
# "qvsim_multicast" drops IPv4 multicast (ip daddr 224.0.0.0/4) going out and coming in, with a
# counter on each rule (`ip netns exec PREFIX-h1 nft list table inet qvsim_multicast` shows what
# was dropped). Loopback is not exempt: a participant then finds the others on its own host only
# through unicast too. Only the host namespaces are touched, never the machine's own firewall.
# Idempotent: the table is made anew each time; --undo deletes it. Needs root and nft (nftables).
# Used by tests/system/discovery_test.cpp; dds_notes.md §4 has the measurement behind it
# (`ip link set veth0 multicast off` does not stop multicast discovery; this does).
set -euo pipefail

usage() { echo "usage: $0 PREFIX [--undo]   (PREFIX as given to up.sh)" >&2; exit 2; }
[ $# -ge 1 ] && [ $# -le 2 ] || usage
prefix=$1
undo=0
if [ $# -eq 2 ]; then
  [ "$2" = "--undo" ] || usage
  undo=1
fi
[[ $prefix =~ ^[A-Za-z0-9-]{1,8}$ ]] || usage
command -v nft >/dev/null || { echo "$0: nft not found (apt-get install nftables; tools/install-deps.sh)" >&2; exit 1; }

table=qvsim_multicast
hosts=$(ip netns list | awk '{print $1}' | grep -E "^${prefix}-h[0-9]+\$" | sort -V || true)
[ -n "$hosts" ] || { echo "$0: no hosts of '$prefix' (deploy/hosts/up.sh N $prefix first)" >&2; exit 1; }

for ns in $hosts; do
  ip netns exec "$ns" nft delete table inet "$table" 2>/dev/null || true
  if [ "$undo" -eq 1 ]; then
    continue
  fi
  ip netns exec "$ns" nft -f - <<NFT
table inet $table {
  chain out {
    type filter hook output priority 0; policy accept;
    ip daddr 224.0.0.0/4 counter drop
  }
  chain in {
    type filter hook input priority 0; policy accept;
    ip daddr 224.0.0.0/4 counter drop
  }
}
NFT
done
if [ "$undo" -eq 1 ]; then
  echo "multicast unblocked: $(echo $hosts)"
else
  echo "multicast blocked: $(echo $hosts)"
fi
