// describe_peers (bus/peer_report.hpp): the line a service logs about the participants it found.
#include "bus/peer_report.hpp"

#include <gtest/gtest.h>

namespace qvsim::bus {
namespace {

TEST(PeerReport, NamesEachPeerWithItsDiscoveryAndHandshake) {
  std::vector<PeerReport> peers(4);
  peers[0] = {"monitor", 0.41, Authentication::pending, -1, false};
  peers[1] = {"controller", 0.38, Authentication::authorized, 0.523, false};
  peers[2] = {"intruder", 0.5, Authentication::refused, 0.7, true};
  peers[3] = {"", 1.0, Authentication::none, -1, false};
  EXPECT_EQ(describe_peers(peers),
            "monitor: discovered at 0.41 s, authentication pending; controller: discovered at 0.38 s, authorized at "
            "0.52 s; intruder: discovered at 0.50 s, refused at 0.70 s, since removed; (unnamed): discovered at 1.00 s");
}

TEST(PeerReport, SaysSoWhenNoPeerWasFound) { EXPECT_EQ(describe_peers({}), "no remote participant discovered"); }

}  // namespace
}  // namespace qvsim::bus
