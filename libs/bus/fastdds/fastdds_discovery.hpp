#pragma once
// How a Fast DDS participant discovers the others (BusConfig.discovery, docs/dds.md "Multi-host (opt-in)").
//
//   multicast: left as it is: SPDP to 239.255.0.1 on the whitelisted interfaces — except for a
//              secure participant on loopback only, which discovers as peers of 127.0.0.1 instead
//              (below, and docs/dds.md "Secure start-up").
//   peers:     metatraffic unicast locators = the bus's interfaces (Fast DDS makes its default
//              multicast locators only when no metatraffic locator is given, so none exist) and
//              initial peers = the peer addresses with port 0, which the UDPv4 transport expands to
//              the discovery ports of participant ids 0..maxInitialPeersRange-1; that range is set
//              to kMaxPeerParticipantIndex + 1, the same as Cyclone's MaxAutoParticipantIndex, so
//              both vendors probe the same ports (7410 + 250·domain + 2·index).
//   server:    a CLIENT of one server: the GUID prefix that `fastdds discovery -i 0` announces
//              (get_server_client_default_guidPrefix(0)) at server_address:server_port, and unicast
//              metatraffic locators on the interfaces as for peers.
// Nothing here reads the environment or a profiles file (network rule).
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "bus/bus_config.hpp"

namespace qvsim::bus::fastdds {

/// Applies config.discovery to a participant QoS whose UDPv4 transport is already in place.
void apply_discovery(const BusConfig& config, eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace qvsim::bus::fastdds
