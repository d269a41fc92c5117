# Three hosts without multicast: a Fast DDS discovery server, every service on Fast DDS.
#   qvsim hosts up 3
#   deploy/hosts/block-multicast.sh qvsim       # optional: prove that nothing needs multicast
#   qvsim run scenarios/demo.yaml --deployment deploy/examples/three-hosts-discovery-server.yaml
#   qvsim hosts down
# qvsim run starts `fast-discovery-server -i 0 -l 10.77.0.1 -p 11811` (what `fastdds discovery`
# runs) in h1's namespace before any participant and stops it at the end; every participant is
# its client (--discovery-server 10.77.0.1:11811). Cyclone DDS cannot be a client of it: a
# deployment with a cyclone service and a server is refused (use three-hosts-peers.yaml).
# Schema: launch/deployment.hpp; real machines: docs/real-hosts.md.
namespace_prefix: qvsim
hosts:
  h1: {address: 10.77.0.1}
  h2: {address: 10.77.0.2}
  h3: {address: 10.77.0.3}
launcher: {host: h1}
discovery: {server: {host: h1, port: 11811}}
services:
  dynamics:   {host: h1, dds: fastdds}
  sensors:    {host: h2, dds: fastdds}
  estimator:  {host: h2, dds: fastdds}
  controller: {host: h3, dds: fastdds}
