#include "bus/fastdds/fastdds_peers.hpp"

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>

namespace qvsim::bus::fastdds {

namespace rtps = eprosima::fastrtps::rtps;

double PeerListener::since_start() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

PeerReport& PeerListener::entry(const rtps::GuidPrefix_t& prefix) {
  for (Peer& p : peers_) {
    if (p.prefix == prefix) {
      return p.report;
    }
  }
  Peer p;
  p.prefix = prefix;
  p.report.discovered_s = since_start();
  p.report.authentication = secure_ ? Authentication::pending : Authentication::none;
  peers_.push_back(std::move(p));
  return peers_.back().report;
}

void PeerListener::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* /*participant*/,
                                            rtps::ParticipantDiscoveryInfo&& info) {
  const std::lock_guard lock(mutex_);
  PeerReport& peer = entry(info.info.m_guid.guidPrefix);
  if (peer.name.empty()) {
    peer.name = info.info.m_participantName.to_string();
  }
  if (info.status == rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
      info.status == rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT) {
    peer.removed = true;
  }
}

void PeerListener::onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant* /*participant*/,
                                               rtps::ParticipantAuthenticationInfo&& info) {
  const std::lock_guard lock(mutex_);
  PeerReport& peer = entry(info.guid.guidPrefix);
  peer.authentication = info.status == rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT
                            ? Authentication::authorized
                            : Authentication::refused;
  peer.authenticated_s = since_start();
}

std::vector<PeerReport> PeerListener::peers() const {
  const std::lock_guard lock(mutex_);
  std::vector<PeerReport> out;
  out.reserve(peers_.size());
  for (const Peer& p : peers_) {
    out.push_back(p.report);
  }
  return out;
}

}  // namespace qvsim::bus::fastdds
