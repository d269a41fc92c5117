// The multicast-port check of a DDS Bus (bus/discovery_ports.hpp): a port taken by a socket that
// did not ask for address reuse is refused with its reason, on both vendors; the sockets of DDS
// participants themselves never are. Domains 85–88, whose ports (28650–29401) lie below Linux's
// ephemeral range, so no other test's socket takes them by chance; each test squats its own
// domains (ctest runs tests in parallel).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

#include "bus/bus.hpp"
#include "bus/discovery_ports.hpp"
#include "support/dds_fixture.hpp"

namespace qvsim::bus {
namespace {

/// A plain UDP socket on address:port, bound without reuse, as an outgoing socket is.
class Squatter final {
 public:
  Squatter(const char* address, std::uint32_t port) : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {
    sockaddr_in where{};
    where.sin_family = AF_INET;
    where.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, address, &where.sin_addr);
    bound_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<const sockaddr*>(&where), sizeof(where)) == 0;
  }
  ~Squatter() { ::close(fd_); }
  Squatter(const Squatter&) = delete;
  Squatter& operator=(const Squatter&) = delete;
  bool bound() const { return bound_; }

 private:
  int fd_;
  bool bound_ = false;
};

std::string error_of(const BusConfig& config) {
  try {
    const Bus bus(config);
  } catch (const BusError& e) {
    return e.what();
  }
  return "";
}

TEST(DiscoveryPorts, FollowTheRtpsMapping) {
  EXPECT_EQ(discovery_multicast_port(0), 7400u);
  EXPECT_EQ(discovery_multicast_port(86), 28900u);
  EXPECT_EQ(discovery_multicast_port(232), 65400u);
}

TEST(DiscoveryPorts, AnExclusivelyHeldMulticastPortIsRefusedWithItsReason) {
  // Fast DDS: the discovery port on loopback (without the check its participant is made and
  // hears nothing); Cyclone: its user multicast port (without the check "cannot create domain").
  const std::uint32_t fast_port = discovery_multicast_port(86);
  const std::uint32_t cyclone_port = discovery_multicast_port(87) + 1;
  const Squatter fast_squatter("127.0.0.1", fast_port);
  const Squatter cyclone_squatter("0.0.0.0", cyclone_port);
  ASSERT_TRUE(fast_squatter.bound() && cyclone_squatter.bound()) << "ports in use by something else";
  const std::string fast = error_of(testing::dds_config(BackendKind::fastdds, 86, "squatted"));
  EXPECT_NE(fast.find("fastdds: UDP port " + std::to_string(fast_port) + " of domain 86"), std::string::npos) << fast;
  EXPECT_NE(fast.find("use a domain 0-101 or 215-230"), std::string::npos) << fast;
  const std::string cyclone = error_of(testing::dds_config(BackendKind::cyclone, 87, "squatted"));
  EXPECT_NE(cyclone.find("cyclone: UDP port " + std::to_string(cyclone_port) + " of domain 87"), std::string::npos)
      << cyclone;
}

TEST(DiscoveryPorts, ParticipantsOfBothVendorsShareThePortsAndAFreedPortIsUsable) {
  {
    const Squatter squatter("127.0.0.1", discovery_multicast_port(88));
    ASSERT_TRUE(squatter.bound());
    EXPECT_NE(error_of(testing::dds_config(BackendKind::fastdds, 88, "squatted")), "");
  }
  // Once the socket is gone: participants of both vendors, and more of them, on the same ports.
  const Bus fast(testing::dds_config(BackendKind::fastdds, 88, "a"));
  const Bus cyclone(testing::dds_config(BackendKind::cyclone, 88, "b"));
  EXPECT_EQ(error_of(testing::dds_config(BackendKind::fastdds, 88, "c")), "");
  EXPECT_FALSE(port_held_exclusively("0.0.0.0", discovery_multicast_port(88)));
  EXPECT_FALSE(port_held_exclusively("0.0.0.0", discovery_multicast_port(88) + 1));
}

TEST(DiscoveryPorts, OnlyMulticastDiscoveryIsChecked) {
  const Squatter squatter("127.0.0.1", discovery_multicast_port(85));
  ASSERT_TRUE(squatter.bound());
  BusConfig peers = testing::dds_config(BackendKind::fastdds, 85, "peers");
  peers.discovery.mode = DiscoveryMode::peers;
  peers.discovery.peers = {"127.0.0.1"};
  EXPECT_EQ(error_of(peers), "");
}

}  // namespace
}  // namespace qvsim::bus
