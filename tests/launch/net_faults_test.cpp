// Network faults (launch/net_faults.hpp) between two emulated hosts that the test makes itself
// (deploy/hosts/up.sh with a prefix of its own; removed at the end however the test ends). Each
// test sends a few UDP datagrams between the hosts (bash's /dev/udp: no listener needed, the
// rules count the packets whether or not a socket takes them) and reads what the fault's rules
// dropped. Nothing leaves the namespaces. Needs root (network namespaces) and nft.
#include "launch/net_faults.hpp"

#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "../support/shell.hpp"

namespace qvsim::launch {
namespace {

using qvsim::testing::output_of;
using qvsim::testing::sh;
using qvsim::testing::wait_until;

std::string hosts_script(const char* name) { return std::string(QVSIM_SOURCE_DIR) + "/deploy/hosts/" + name; }

class NetFaultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) {
      GTEST_SKIP() << "needs root (network namespaces)";
    }
    prefix_ = "qn" + std::to_string(::getpid() % 100000);
    ASSERT_EQ(sh("bash '" + hosts_script("up.sh") + "' 2 " + prefix_ + " >/dev/null"), 0);
    deployment_.namespace_prefix = prefix_;
    deployment_.hosts = {{"h1", "10.77.0.1"}, {"h2", "10.77.0.2"}};
    // One datagram each way before any rule, so that ARP has resolved and no later datagram waits
    // in (or is dropped from) the kernel's queue of unresolved neighbours.
    send("h1", "10.77.0.2", 1);
    send("h2", "10.77.0.1", 1);
  }

  void TearDown() override {
    if (!prefix_.empty()) {
      sh("bash '" + hosts_script("down.sh") + "' " + prefix_ + " >/dev/null 2>&1");
    }
  }

  /// `count` UDP datagrams from `host` to `address`, port 9 (discard).
  void send(const std::string& host, const std::string& address, int count) const {
    const std::string cmd = "ip netns exec " + deployment_.netns_of(host) + " bash -c 'for i in $(seq " +
                            std::to_string(count) + "); do echo x > /dev/udp/" + address + "/9; done' 2>/dev/null";
    sh(cmd);
  }

  /// The names of the qvsim fault tables in a host's namespace.
  std::string fault_tables(const std::string& host) const {
    return output_of("ip netns exec " + deployment_.netns_of(host) + " nft list tables 2>&1");
  }

  /// True once fault `id`'s rules have counted `packets` drops (2 s bound: delivery is
  /// asynchronous through the bridge namespace).
  bool dropped(const NetFaults& faults, std::uint64_t id, std::int64_t packets) const {
    return wait_until([&] { return faults.dropped_packets(id) >= packets; }, std::chrono::milliseconds(2000)) &&
           faults.dropped_packets(id) == packets;
  }

  std::string prefix_;
  Deployment deployment_;
};

TEST_F(NetFaultsTest, FullLossDropsEveryPacketBothWaysUntilRemoved) {
  NetFaults faults(deployment_);
  faults.add_loss(1, "h1", "h2", 1.0);
  EXPECT_NE(fault_tables("h1").find("qvsim_fault_1"), std::string::npos);
  EXPECT_NE(fault_tables("h2").find("qvsim_fault_1"), std::string::npos);
  send("h1", "10.77.0.2", 5);
  send("h2", "10.77.0.1", 3);
  EXPECT_TRUE(dropped(faults, 1, 8)) << "dropped " << faults.dropped_packets(1);

  EXPECT_TRUE(faults.remove(1));
  EXPECT_EQ(fault_tables("h1").find("qvsim_fault_1"), std::string::npos);
  EXPECT_EQ(fault_tables("h2").find("qvsim_fault_1"), std::string::npos);
  EXPECT_EQ(faults.dropped_packets(1), -1) << "a removed fault has no counters";
  EXPECT_FALSE(faults.remove(1));
}

TEST_F(NetFaultsTest, NoLossMatchesNothing) {
  NetFaults faults(deployment_);
  faults.add_loss(2, "h1", "h2", 0.0);
  faults.add_loss(3, "h1", "h2", 1.0);  // beside it, proof that the datagrams did arrive
  send("h1", "10.77.0.2", 6);
  EXPECT_TRUE(dropped(faults, 3, 6)) << "dropped " << faults.dropped_packets(3);
  EXPECT_EQ(faults.dropped_packets(2), 0);
}

TEST_F(NetFaultsTest, APartitionCutsTheHostOffBothWaysButNotItsLoopback) {
  NetFaults faults(deployment_);
  faults.add_partition(4, "h2");
  EXPECT_EQ(fault_tables("h1").find("qvsim_fault_4"), std::string::npos) << "only h2's namespace is touched";
  send("h1", "10.77.0.2", 4);  // dropped on h2's input
  send("h2", "10.77.0.1", 2);  // dropped on h2's output
  // A partition drops every IP packet on veth0, the kernel's own IPv6 link-local chatter (router
  // solicitations, at most three per link) too: at least the six datagrams.
  ASSERT_TRUE(wait_until([&] { return faults.dropped_packets(4) >= 6; }, std::chrono::milliseconds(2000)))
      << "dropped " << faults.dropped_packets(4);
  const std::int64_t before = faults.dropped_packets(4);
  send("h2", "127.0.0.1", 20);  // its services still reach each other
  EXPECT_LT(faults.dropped_packets(4), before + 4) << "loopback datagrams were dropped";
}

TEST_F(NetFaultsTest, FaultsAreRemovedOneByOneAndTheRestWhenTheyGo) {
  {
    NetFaults faults(deployment_);
    faults.add_loss(5, "h1", "h2", 1.0);
    faults.add_partition(6, "h1");
    EXPECT_TRUE(faults.remove(5));
    EXPECT_EQ(fault_tables("h2").find("qvsim_fault_5"), std::string::npos);
    EXPECT_EQ(fault_tables("h1").find("qvsim_fault_5"), std::string::npos);
    EXPECT_NE(fault_tables("h1").find("qvsim_fault_6"), std::string::npos) << "the other fault stays";
  }
  EXPECT_EQ(fault_tables("h1").find("qvsim_fault"), std::string::npos) << "the destructor removes every table";
}

TEST_F(NetFaultsTest, AFailedNftSaysWhereAndWhy) {
  Deployment elsewhere = deployment_;
  elsewhere.namespace_prefix = prefix_ + "x";  // no such namespaces
  NetFaults faults(elsewhere);
  try {
    faults.add_partition(7, "h1");
    FAIL() << "no error for a namespace that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nft in " + elsewhere.netns_of("h1") + " failed"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(faults.add_loss(8, "h1", "h9", 0.5), std::exception) << "a host the deployment does not name";
}

}  // namespace
}  // namespace qvsim::launch
