#pragma once
// A deployment file (`qvsim run SCENARIO --deployment FILE`, example deploy/examples/three-hosts.yaml):
// which host each service runs on, with which DDS vendor and on which interfaces.
//
//   namespace_prefix: qvsim          # host h runs in network namespace "<prefix>-h" (deploy/hosts/up.sh)
//   hosts:
//     h1: {address: 10.77.0.1}       # the host's address: the default interface of its services
//   launcher: {host: h1}             # where `qvsim run`'s own participant (the monitor) lives
//   discovery: multicast             # how participants find each other, one of:
//     multicast                      #   SPDP multicast on the named interfaces (default)
//     {peers: auto}                  #   static unicast peers = every host's address (its own too:
//                                    #   participants on one host find each other by it); both vendors
//     {peers: [10.77.0.1, ...]}      #   the same with the list given (list every host)
//     {server: {host: h1, port: 11811}}  # a Fast DDS discovery server that `qvsim run` starts on h1
//                                    #   (fast-discovery-server -i 0 -l <h1 address> -p PORT, port
//                                    #   default 11811); Fast DDS only: a cyclone service is refused
//   services:
//     dynamics: {host: h1, dds: fastdds}                       # interfaces default [host address]
//     sensors:  {host: h2, dds: cyclone, interfaces: [10.77.0.2]}
//     ...                                                      # all four services, each once
//
// Every key is checked (unknown keys are errors; "FILE:LINE: key 'a.b': reason"). Host names are
// 1..12 letters, digits or '-', so "<prefix>-<host>" is a valid namespace name. The addresses are
// checked again by each service's bus, inside its namespace (an address the host lacks is an error
// there). Every participant of the run (services, recorder, the launcher's monitor) gets the same
// discovery setting (`--peers A,B,...` / `--discovery-server ADDR:PORT` on the service binaries).
// On real machines the same layout is run by systemd units, one per service (docs/real-hosts.md).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bus/bus_config.hpp"

namespace qvsim::launch {

struct DeploymentHost final {
  std::string name;     ///< "h1"
  std::string address;  ///< IPv4, the default interface of the services on it
};

struct DeploymentService final {
  std::string host;
  bus::BackendKind dds = bus::BackendKind::fastdds;
  std::vector<std::string> interfaces;  ///< IPv4 addresses (default: the host's address)
};

/// The `discovery:` key. peers_auto: every host's address. server: a Fast DDS discovery server
/// that `qvsim run` starts on server_host.
struct DeploymentDiscovery final {
  bus::DiscoveryMode mode = bus::DiscoveryMode::multicast;
  bool peers_auto = false;
  std::vector<std::string> peers;  ///< the listed addresses (mode peers, not auto)
  std::string server_host;
  std::uint16_t server_port = 11811;
};

struct Deployment final {
  std::string source;
  std::string namespace_prefix = "qvsim";
  std::vector<DeploymentHost> hosts;
  std::string launcher_host;
  DeploymentDiscovery discovery;
  std::map<std::string, DeploymentService> services;  ///< dynamics, sensors, estimator, controller

  const DeploymentHost& host(const std::string& name) const;
  /// The network namespace of a host: "<namespace_prefix>-<host>".
  std::string netns_of(const std::string& host_name) const;
  /// The BusConfig.discovery of every participant of the run (the same on every host).
  bus::Discovery bus_discovery() const;
};

/// Throws core::ConfigError. `prefix_override` (qvsim run --hosts-prefix) replaces namespace_prefix.
Deployment load_deployment(const std::string& path, const std::optional<std::string>& prefix_override = {});
Deployment parse_deployment(const std::string& text, const std::string& source,
                            const std::optional<std::string>& prefix_override = {});

/// True for 1..max_chars of [A-Za-z0-9-].
bool is_plain_name(const std::string& name, std::size_t max_chars);

}  // namespace qvsim::launch
