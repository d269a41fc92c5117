# Three emulated hosts (deploy/hosts/up.sh 3, or qvsim hosts up 3), a mixed-vendor deployment:
#   qvsim hosts up 3
#   qvsim run scenarios/demo.yaml --deployment deploy/examples/three-hosts.yaml
#   qvsim hosts down
# Each service runs in its host's network namespace (ip netns exec qvsim-<host> ...) and binds
# only to that host's address; discovery is SPDP multicast across the namespaces' bridge.
# Schema: launch/deployment.hpp.
namespace_prefix: qvsim
hosts:
  h1: {address: 10.77.0.1}
  h2: {address: 10.77.0.2}
  h3: {address: 10.77.0.3}
launcher: {host: h1}
discovery: multicast
services:
  dynamics:   {host: h1, dds: fastdds}
  sensors:    {host: h2, dds: cyclone}
  estimator:  {host: h2, dds: fastdds}
  controller: {host: h3, dds: cyclone}
