#include "bus/discovery_ports.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace qvsim::bus {
namespace {

constexpr const char* kFastddsDiscoveryGroup = "239.255.0.1";  // the RTPS default, both vendors

/// "32768-60999" from /proc, or "?" when it cannot be read.
std::string ephemeral_range() {
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  std::uint32_t low = 0;
  std::uint32_t high = 0;
  return in >> low >> high ? std::to_string(low) + "-" + std::to_string(high) : std::string("?");
}

}  // namespace

bool port_held_exclusively(const std::string& address, std::uint32_t port) {
  sockaddr_in where{};
  where.sin_family = AF_INET;
  where.sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, address.c_str(), &where.sin_addr) != 1) {
    throw std::invalid_argument("not an IPv4 address: " + address);
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return false;  // cannot tell: let the vendor try
  }
  const int on = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof(on));
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEPORT, &on, sizeof(on));
  const bool held = ::bind(fd, reinterpret_cast<const sockaddr*>(&where), sizeof(where)) != 0 && errno == EADDRINUSE;
  ::close(fd);
  return held;
}

void require_multicast_ports_free(const BusConfig& config) {
  if (config.discovery.mode != DiscoveryMode::multicast || config.backend == BackendKind::inproc) {
    return;
  }
  const std::uint32_t port = discovery_multicast_port(config.domain_id);
  // What each vendor binds (seen with ss): Cyclone the discovery and user multicast ports on
  // every address; Fast DDS the discovery port on the group and on each of its interfaces.
  std::vector<std::pair<std::string, std::uint32_t>> binds;
  if (config.backend == BackendKind::cyclone) {
    binds = {{"0.0.0.0", port}, {"0.0.0.0", port + 1}};
  } else {
    binds.emplace_back(kFastddsDiscoveryGroup, port);
    for (const std::string& address : config.interfaces) {
      binds.emplace_back(address, port);
    }
  }
  for (const auto& [address, p] : binds) {
    if (port_held_exclusively(address, p)) {
      throw BusError(std::string(backend_name(config.backend)) + ": UDP port " + std::to_string(p) + " of domain " +
                     std::to_string(config.domain_id) +
                     " (RTPS multicast) is held by a socket that is not a DDS participant's, so this participant "
                     "would hear no discovery. The ports of domains 102-214 lie in Linux's ephemeral range (here " +
                     ephemeral_range() +
                     "), where any program's outgoing socket may take them: use a domain 0-101 or 215-230, or "
                     "reserve the ports (sysctl net.ipv4.ip_local_reserved_ports; docs/dds.md, \"Domain ids and "
                     "ephemeral ports\")");
    }
  }
}

}  // namespace qvsim::bus
