#include "bus/cyclone/cyclone_discovery.hpp"

namespace qvsim::bus {

std::string cyclone_discovery_config(const BusConfig& config) {
  if (config.discovery.mode != DiscoveryMode::peers) {
    return "";
  }
  std::string xml =
      "<CycloneDDS><Domain Id=\"any\"><General><AllowMulticast>false</AllowMulticast></General><Discovery>"
      "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>" +
      std::to_string(kMaxPeerParticipantIndex) + "</MaxAutoParticipantIndex><Peers>";
  for (const std::string& peer : config.discovery.peers) {
    xml += "<Peer address=\"" + peer + "\"/>";  // validated: a dotted quad, nothing to escape
  }
  xml += "</Peers></Discovery></Domain></CycloneDDS>";
  return xml;
}

}  // namespace qvsim::bus
