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

}  // namespace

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
}

}  // namespace qvsim::bus
