#include "bus/bus_config.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "messages/checks.hpp"
#include "messages/header.hpp"

namespace qvsim::bus {
namespace {

std::optional<in_addr> parse_ipv4(std::string_view text) {
  const std::string s(text);
  in_addr addr{};
  if (inet_pton(AF_INET, s.c_str(), &addr) != 1) {
    return std::nullopt;
  }
  return addr;
}

/// A unicast address a datagram can be sent to: not 0.0.0.0, not multicast (224/4), not broadcast.
bool is_unicast_ipv4(const in_addr& addr) {
  const std::uint32_t a = ntohl(addr.s_addr);
  return a != 0 && (a >> 28) != 0xE && a != 0xFFFFFFFF;
}

void validate_discovery(const BusConfig& config) {
  const Discovery& d = config.discovery;
  if (d.mode == DiscoveryMode::multicast) {
    return;
  }
  const std::string mode(discovery_name(d.mode));
  if (config.backend == BackendKind::inproc) {
    throw BusError("bus: discovery '" + mode + "' is for the DDS backends (an inproc bus has no network)");
  }
  const auto check = [&](const std::string& what, const std::string& address) {
    const std::optional<in_addr> addr = parse_ipv4(address);
    if (!addr || !is_unicast_ipv4(*addr)) {
      throw BusError("bus: discovery " + what + " '" + address + "' is not an IPv4 unicast address");
    }
    if (loopback_only(config) && !is_loopback_ipv4(address)) {
      throw BusError("bus: discovery " + what + " " + address +
                     " is not on loopback but the bus may use loopback only (name the interfaces: the "
                     "multi-host opt-in)");
    }
  };
  if (d.mode == DiscoveryMode::peers) {
    if (d.peers.empty()) {
      throw BusError("bus: discovery 'peers' needs at least one peer address");
    }
    for (const std::string& peer : d.peers) {
      check("peer", peer);
    }
    return;
  }
  if (config.backend == BackendKind::cyclone) {
    throw BusError(
        "bus: a cyclone bus cannot use a discovery server: it is Fast DDS's own protocol, which Cyclone DDS "
        "does not speak (use discovery peers for mixed vendors)");
  }
  check("server", d.server_address);
  if (d.server_port == 0) {
    throw BusError("bus: discovery server port 0 is not a port (fastdds discovery's default is 11811)");
  }
}

}  // namespace

std::string_view discovery_name(DiscoveryMode mode) {
  switch (mode) {
    case DiscoveryMode::peers:
      return "peers";
    case DiscoveryMode::server:
      return "server";
    case DiscoveryMode::multicast:
      break;
  }
  return "multicast";
}

std::string_view backend_name(BackendKind kind) {
  switch (kind) {
    case BackendKind::fastdds:
      return "fastdds";
    case BackendKind::cyclone:
      return "cyclone";
    case BackendKind::inproc:
      break;
  }
  return "inproc";
}

std::optional<BackendKind> backend_from_name(std::string_view name) {
  for (const BackendKind kind : {BackendKind::fastdds, BackendKind::cyclone, BackendKind::inproc}) {
    if (backend_name(kind) == name) {
      return kind;
    }
  }
  return std::nullopt;
}

bool is_loopback_ipv4(std::string_view address) {
  const std::optional<in_addr> addr = parse_ipv4(address);
  return addr && (ntohl(addr->s_addr) >> 24) == 127;
}

void require_local_interfaces(const BusConfig& config) {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) {
    throw BusError("bus: cannot list the network interfaces");
  }
  std::vector<std::uint32_t> local;
  for (const ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
    if (i->ifa_addr != nullptr && i->ifa_addr->sa_family == AF_INET) {
      local.push_back(reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr.s_addr);
    }
  }
  freeifaddrs(list);
  for (const std::string& address : config.interfaces) {
    const std::optional<in_addr> addr = parse_ipv4(address);
    if (!addr || std::find(local.begin(), local.end(), addr->s_addr) == local.end()) {
      throw BusError("bus: no local network interface has the address " + address);
    }
  }
}

bool loopback_only(const BusConfig& config) {
  return std::all_of(config.interfaces.begin(), config.interfaces.end(),
                     [](const std::string& a) { return is_loopback_ipv4(a); });
}

void validate(const BusConfig& config) {
  if (config.domain_id > kMaxDomainId) {
    throw BusError("bus: domain id " + std::to_string(config.domain_id) + " is above " + std::to_string(kMaxDomainId));
  }
  if (!messages::checks::text(config.service, messages::kMaxSourceChars, true, "service").ok()) {
    throw BusError("bus: service name '" + config.service + "' must be 1.." +
                   std::to_string(messages::kMaxSourceChars) + " printable characters");
  }
  if (config.interfaces.empty()) {
    throw BusError("bus: no network interface given (the default is loopback, {\"127.0.0.1\"})");
  }
  for (const std::string& address : config.interfaces) {
    if (!parse_ipv4(address)) {
      throw BusError("bus: interface '" + address + "' is not an IPv4 address (interfaces are given by address)");
    }
  }
  if (config.fastdds_shared_memory && config.backend != BackendKind::fastdds) {
    throw BusError("bus: fastdds_shared_memory is only for the fastdds backend");
  }
  if (config.security && config.backend == BackendKind::inproc) {
    throw BusError("bus: security is for the DDS backends (the in-process bus has no wire to protect)");
  }
  validate_discovery(config);
}

}  // namespace qvsim::bus
