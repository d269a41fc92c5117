#!/usr/bin/env bash
# deploy/hosts/up.sh N [PREFIX]: N emulated hosts on this machine, as network namespaces.
#
#   PREFIX-h1 .. PREFIX-hN   one "host" each: lo up, veth0 = 10.77.0.<i>/24
#   PREFIX-br                the "switch": bridge br0 with the hosts' peer ends (PREFIX-br holds
#                            no address; it only forwards between the hosts)
#
# PREFIX defaults to "qvsim" (tests pass their own so that parallel runs never meet). Everything
# is created inside namespaces made here: the veth pairs are born in the new namespaces
# (`ip link add ... netns`), so the machine's own interfaces, routes and firewall are never
# touched and no packet can leave. Idempotent: a host that is already complete is left as it is,
# a half-made one (an earlier run was interrupted) is deleted and made again. Needs root and
# iproute2. `qvsim hosts up N` runs this script. Undo: deploy/hosts/down.sh [PREFIX].
set -euo pipefail

usage() { echo "usage: $0 N [PREFIX]   (1 <= N <= 250; PREFIX: letters, digits, '-', at most 8)" >&2; exit 2; }
[ $# -ge 1 ] && [ $# -le 2 ] || usage
n=$1
prefix=${2:-qvsim}
[[ $n =~ ^[0-9]+$ ]] && [ "$n" -ge 1 ] && [ "$n" -le 250 ] || usage
# Interface names are at most 15 characters: "<prefix>-h<i>" peers are named "p<i>" inside the bridge namespace.
[[ $prefix =~ ^[A-Za-z0-9-]{1,8}$ ]] || usage

br="$prefix-br"
have_ns() { ip netns list | awk '{print $1}' | grep -qx "$1"; }

if ! have_ns "$br"; then
  ip netns add "$br"
fi
ip -n "$br" link set lo up
if ! ip -n "$br" link show br0 >/dev/null 2>&1; then
  ip -n "$br" link add br0 type bridge
fi
ip -n "$br" link set br0 up

for i in $(seq 1 "$n"); do
  host="$prefix-h$i"
  addr="10.77.0.$i"
  if have_ns "$host" && ip -n "$host" -4 addr show dev veth0 2>/dev/null | grep -q "inet $addr/24" &&
     ip -n "$br" link show "p$i" >/dev/null 2>&1; then
    continue  # complete already
  fi
  if have_ns "$host"; then
    ip netns del "$host"  # its veth end goes with it, and so does the peer in the bridge namespace
  fi
  ip -n "$br" link del "p$i" 2>/dev/null || true
  ip netns add "$host"
  ip -n "$host" link set lo up
  # Ephemeral ports below every DDS port (7400 + 250 * domain + ...): a process's send socket on
  # a random ephemeral port could otherwise take a domain's discovery port first, and Cyclone
  # could not create that domain ("cannot create domain 186", seen in a test). docs/dds.md,
  # "Domain ids and ephemeral ports".
  ip netns exec "$host" sh -c 'echo "1024 7399" >/proc/sys/net/ipv4/ip_local_port_range'
  ip link add veth0 netns "$host" type veth peer name "p$i" netns "$br"
  ip -n "$host" addr add "$addr/24" dev veth0
  ip -n "$host" link set veth0 up
  ip -n "$br" link set "p$i" master br0
  ip -n "$br" link set "p$i" up
done
echo "hosts up: $(for i in $(seq 1 "$n"); do printf '%s-h%d=10.77.0.%d ' "$prefix" "$i" "$i"; done)(bridge $br)"
