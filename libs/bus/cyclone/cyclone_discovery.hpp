#pragma once
// How a Cyclone DDS domain discovers the others (BusConfig.discovery, docs/dds.md "Multi-host (opt-in)"):
// a second configuration fragment that cyclone_domain_config() appends to its own (Cyclone reads
// consecutive <CycloneDDS> documents in one configuration string, later ones adding to earlier).
//
//   multicast: nothing appended: SPDP multicast on the configured interfaces.
//   peers:     <AllowMulticast>false</AllowMulticast>, <ParticipantIndex>auto</ParticipantIndex> (the
//              domain takes the first free discovery port 7410 + 250·domain + 2·index, so the others
//              can find it by probing), <MaxAutoParticipantIndex> = kMaxPeerParticipantIndex (a peer
//              without a port is sent SPDP on every index up to it, the same range Fast DDS probes),
//              and one <Peer address=.../> per peer.
//   server:    refused before this is reached (validate(): Cyclone cannot be a discovery-server client).
#include <string>

#include "bus/bus_config.hpp"

namespace qvsim::bus {

/// The fragment for config.discovery ("" for multicast).
std::string cyclone_discovery_config(const BusConfig& config);

}  // namespace qvsim::bus
