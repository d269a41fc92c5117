#include "bus/fastdds/fastdds_discovery.hpp"

#include <memory>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

namespace qvsim::bus::fastdds {
namespace {

namespace rtps = eprosima::fastrtps::rtps;

rtps::Locator_t udpv4(const std::string& address, std::uint32_t port) {
  rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(locator, address);
  locator.port = port;  // 0: the participant's own port, or for an initial peer every index's
  return locator;
}

/// Unicast metatraffic on the bus's interfaces: giving any suppresses the multicast defaults.
void unicast_metatraffic(const BusConfig& config, rtps::BuiltinAttributes& builtin) {
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficMulticastLocatorList.clear();
  for (const std::string& address : config.interfaces) {
    builtin.metatrafficUnicastLocatorList.push_back(udpv4(address, 0));
  }
}

/// The discovery a participant actually uses. A secure Fast DDS 2.9.1 participant that takes SPDP
/// both by multicast and by unicast (two receive threads) loses a peer's authentication handshake
/// now and then: the pair's handshake stalls for good (the requester resends its request every
/// second, the replier never answers or answers to the other participants' ports only; captured
/// in docs/dds.md "Secure start-up"), and that writer-reader pair never matches. Measured on the
/// loaded 2-core machine: 8 of 60 secure lockstep starts failed so, 0 of 120 with discovery by
/// unicast only. On loopback the same participants are all found as peers of the loopback
/// addresses, so a secure loopback bus discovers that way; a multi-host secure deployment names
/// its peers (or a server) itself.
Discovery effective_discovery(const BusConfig& config) {
  if (config.discovery.mode != DiscoveryMode::multicast || !config.security || !loopback_only(config)) {
    return config.discovery;
  }
  Discovery unicast;
  unicast.mode = DiscoveryMode::peers;
  unicast.peers = config.interfaces;
  return unicast;
}

}  // namespace

void apply_discovery(const BusConfig& config, eprosima::fastdds::dds::DomainParticipantQos& qos) {
  rtps::BuiltinAttributes& builtin = qos.wire_protocol().builtin;
  const Discovery discovery = effective_discovery(config);
  switch (discovery.mode) {
    case DiscoveryMode::multicast:
      return;
    case DiscoveryMode::peers:
      unicast_metatraffic(config, builtin);
      builtin.initialPeersList.clear();
      for (const std::string& peer : discovery.peers) {
        builtin.initialPeersList.push_back(udpv4(peer, 0));
      }
      for (const auto& transport : qos.transport().user_transports) {
        if (auto* udp = dynamic_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(transport.get())) {
          udp->maxInitialPeersRange = kMaxPeerParticipantIndex + 1;
        }
      }
      return;
    case DiscoveryMode::server: {
      unicast_metatraffic(config, builtin);
      eprosima::fastdds::rtps::RemoteServerAttributes server;
      eprosima::fastdds::rtps::get_server_client_default_guidPrefix(0, server.guidPrefix);
      server.metatrafficUnicastLocatorList.push_back(
          udpv4(discovery.server_address, discovery.server_port));
      builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
      builtin.discovery_config.m_DiscoveryServers.clear();
      builtin.discovery_config.m_DiscoveryServers.push_back(server);
      return;
    }
  }
}

}  // namespace qvsim::bus::fastdds
