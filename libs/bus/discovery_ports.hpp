#pragma once
// The domain's well-known multicast ports, checked before a participant is made.
//
// RTPS (DDS-RTPS 2.5 §9.6.1.1) puts domain d's discovery multicast at UDP 7400 + 250 d and its
// user multicast at 7400 + 250 d + 1. Every DDS participant binds them with address reuse, so any
// number share them; a socket that did not ask for reuse (some program's outgoing socket, which
// the kernel may give any free port of its ephemeral range — 32768–60999 by default, which
// domains 102–214 fall into) takes the port for itself. Then Cyclone cannot create the domain
// ("failed to bind ... address in use") and a Fast DDS participant is made but hears no
// discovery: its lockstep run fails after 10 s with "not matched". This check names the cause.
#include <cstdint>
#include <string>

#include "bus/bus_config.hpp"

namespace qvsim::bus {

inline constexpr std::uint32_t kRtpsPortBase = 7400;
inline constexpr std::uint32_t kRtpsDomainGain = 250;

/// UDP port of domain `domain`'s SPDP (discovery) multicast.
constexpr std::uint32_t discovery_multicast_port(std::uint32_t domain) {
  return kRtpsPortBase + kRtpsDomainGain * domain;
}

/// Whether a socket bound without address reuse holds `port` on `address` (or on every address):
/// a reusable bind of it is refused with EADDRINUSE.
bool port_held_exclusively(const std::string& address, std::uint32_t port);

/// Throws BusError, naming the port, the domain and what to do, when a multicast port the
/// backend of `config` binds (multicast discovery only) is held exclusively by another socket.
void require_multicast_ports_free(const BusConfig& config);

}  // namespace qvsim::bus
