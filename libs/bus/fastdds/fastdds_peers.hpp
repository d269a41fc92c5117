#pragma once
// The participant listener that records the remote participants a Fast DDS participant
// discovers and, on a secure bus, how each one's authentication handshake ended
// (bus/peer_report.hpp). Called on Fast DDS's discovery threads; read from any thread.
#include <chrono>
#include <mutex>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "bus/peer_report.hpp"

namespace qvsim::bus::fastdds {

class PeerListener final : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  /// On a secure participant a discovered peer's authentication starts as pending.
  explicit PeerListener(bool secure) : secure_(secure) {}

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant* participant,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;

  std::vector<PeerReport> peers() const;

 private:
  struct Peer final {
    eprosima::fastrtps::rtps::GuidPrefix_t prefix;
    PeerReport report;
  };
  /// The entry of `prefix`, made (discovered now) if it is new. Caller holds mutex_.
  PeerReport& entry(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix);
  double since_start() const;

  const bool secure_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  mutable std::mutex mutex_;
  std::vector<Peer> peers_;
};

}  // namespace qvsim::bus::fastdds
