# Three hosts without multicast: static unicast peers, Fast DDS and Cyclone DDS mixed.
#   qvsim hosts up 3
#   deploy/hosts/block-multicast.sh qvsim       # optional: prove that nothing needs multicast
#   qvsim run scenarios/demo.yaml --deployment deploy/examples/three-hosts-peers.yaml
#   qvsim hosts down
# `peers: auto` gives every participant the list of all host addresses (its own host's too);
# each vendor sends its SPDP announcements by unicast to the discovery ports of participant
# indices 0..19 on each of them (7410 + 250·domain + 2·index) and never uses multicast.
# Equivalent explicit form: discovery: {peers: [10.77.0.1, 10.77.0.2, 10.77.0.3]}.
# Schema: launch/deployment.hpp; real machines: docs/real-hosts.md.
namespace_prefix: qvsim
hosts:
  h1: {address: 10.77.0.1}
  h2: {address: 10.77.0.2}
  h3: {address: 10.77.0.3}
launcher: {host: h1}
discovery: {peers: auto}
services:
  dynamics:   {host: h1, dds: fastdds}
  sensors:    {host: h2, dds: cyclone}
  estimator:  {host: h2, dds: fastdds}
  controller: {host: h3, dds: cyclone}
