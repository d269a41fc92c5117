// Discovery without multicast (BusConfig.discovery): static unicast peers on both vendors and a
// Fast DDS discovery server, all on loopback so no namespace is needed.
//   - validate() refuses what cannot work: no peers, addresses that are not IPv4 unicast, port 0,
//     a server for a Cyclone bus (with the reason), peers for inproc, a non-loopback peer for a
//     loopback-only bus (network rule);
//   - peers 127.0.0.1: a writer and a reader match and a sample arrives, Fast→Fast,
//     Cyclone→Cyclone, Fast→Cyclone and Cyclone→Fast, and several participants of both vendors on
//     one "host" all find each other (participant-index probing);
//   - multicast is really off with peers: a passive SPDP listener on the domain's multicast group
//     (support/spdp_listener.hpp, which hears a multicast participant in the same test) hears
//     nothing from the peers participants, and no socket is bound to the multicast discovery port;
//   - a Fast DDS client of a `fast-discovery-server` on 127.0.0.1 (whitelisted to loopback) finds
//     another client through it.
// Domain ids 110–114.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/shell.hpp"
#include "bus/bus.hpp"
#include "bus/cyclone/cyclone_backend.hpp"
#include "support/dds_fixture.hpp"
#include "support/samples.hpp"
#include "support/spdp_listener.hpp"

extern char** environ;

namespace qvsim::bus {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using messages::GyroMeasurement;

BusConfig with_peers(BackendKind backend, std::uint32_t domain, const std::string& service) {
  BusConfig config = testing::dds_config(backend, domain, service);
  config.discovery.mode = DiscoveryMode::peers;
  config.discovery.peers = {"127.0.0.1"};
  return config;
}

std::string validation_error(const BusConfig& config) {
  try {
    validate(config);
  } catch (const BusError& e) {
    return e.what();
  }
  return "";
}

TEST(DdsDiscovery, ValidationRefusesWhatCannotWork) {
  BusConfig good = with_peers(BackendKind::cyclone, 110, "a");
  EXPECT_EQ(validation_error(good), "");
  good.interfaces = {"127.0.0.1", "10.77.0.1"};  // multi-host opt-in: other hosts' peers are fine
  good.discovery.peers = {"10.77.0.2", "10.77.0.3"};
  EXPECT_EQ(validation_error(good), "");

  const auto rejects = [](BusConfig config, auto mutate, const std::string& reason) {
    mutate(config);
    const std::string error = validation_error(config);
    EXPECT_NE(error.find(reason), std::string::npos) << "'" << error << "' should say '" << reason << "'";
    EXPECT_THROW(Bus{config}, BusError);
  };
  const BusConfig peers = with_peers(BackendKind::fastdds, 110, "a");
  rejects(peers, [](BusConfig& c) { c.discovery.peers.clear(); }, "at least one peer");
  rejects(peers, [](BusConfig& c) { c.discovery.peers = {"127.0.0.300"}; }, "'127.0.0.300' is not an IPv4");
  rejects(peers, [](BusConfig& c) { c.discovery.peers = {"localhost"}; }, "not an IPv4");
  rejects(peers, [](BusConfig& c) { c.discovery.peers = {"127.0.0.1:7410"}; }, "not an IPv4");
  rejects(peers, [](BusConfig& c) { c.discovery.peers = {"239.255.0.1"}; }, "unicast");
  rejects(peers, [](BusConfig& c) { c.discovery.peers = {"0.0.0.0"}; }, "unicast");
  rejects(peers, [](BusConfig& c) { c.discovery.peers = {"10.77.0.2"}; }, "loopback");  // network rule
  rejects(peers, [](BusConfig& c) { c.backend = BackendKind::inproc; }, "inproc");

  BusConfig server = testing::dds_config(BackendKind::fastdds, 110, "a");
  server.discovery.mode = DiscoveryMode::server;
  server.discovery.server_address = "127.0.0.1";
  EXPECT_EQ(validation_error(server), "");
  rejects(server, [](BusConfig& c) { c.discovery.server_port = 0; }, "port 0");
  rejects(server, [](BusConfig& c) { c.discovery.server_address = ""; }, "not an IPv4");
  rejects(server, [](BusConfig& c) { c.discovery.server_address = "224.0.0.1"; }, "unicast");
  rejects(server, [](BusConfig& c) { c.backend = BackendKind::cyclone; }, "Cyclone DDS does not speak");
}

TEST(DdsDiscovery, CycloneConfigurationTurnsMulticastOffOnlyForPeers) {
  const BusConfig multicast = testing::dds_config(BackendKind::cyclone, 110, "a");
  EXPECT_EQ(cyclone_domain_config(multicast).find("AllowMulticast"), std::string::npos);
  BusConfig peers = with_peers(BackendKind::cyclone, 110, "a");
  peers.interfaces = {"10.77.0.1"};
  peers.discovery.peers = {"10.77.0.2", "10.77.0.3"};
  const std::string xml = cyclone_domain_config(peers);
  for (const std::string& part :
       {std::string("<AllowMulticast>false</AllowMulticast>"), std::string("<ParticipantIndex>auto</ParticipantIndex>"),
        "<MaxAutoParticipantIndex>" + std::to_string(kMaxPeerParticipantIndex) + "</MaxAutoParticipantIndex>",
        std::string("<Peer address=\"10.77.0.2\"/><Peer address=\"10.77.0.3\"/>")}) {
    EXPECT_NE(xml.find(part), std::string::npos) << part << " not in " << xml;
  }
}

/// Writer on `from`, reader on `to`: matched both ways and one sample through. Returns the time
/// from the first bus's creation until both endpoints were matched.
std::chrono::milliseconds round_trip(const BusConfig& from, const BusConfig& to) {
  const Clock::time_point start = Clock::now();
  const Bus out(from);
  const Bus in(to);
  auto reader = in.reader<GyroMeasurement>();
  auto writer = out.writer<GyroMeasurement>();
  EXPECT_TRUE(writer.wait_for_readers(1, testing::kMatchTimeout));
  EXPECT_TRUE(reader.wait_for_writers(1, testing::kMatchTimeout));
  const auto matched = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start);
  const GyroMeasurement sent = testing::valid_sample<GyroMeasurement>(3);
  const std::vector<GyroMeasurement> got = testing::send_until_received(writer, reader, sent);
  EXPECT_FALSE(got.empty()) << backend_name(from.backend) << " -> " << backend_name(to.backend);
  for (const GyroMeasurement& g : got) {
    EXPECT_TRUE(testing::same(g, sent));
  }
  return matched;
}

/// True if a UDP socket in this network namespace is bound to `port` (/proc/net/udp, any address).
bool udp_port_bound(std::uint32_t port) {
  std::ifstream in("/proc/net/udp");
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string slot;
    std::string local;
    fields >> slot >> local;  // "0100007F:D6D8"
    const std::size_t colon = local.find(':');
    if (colon != std::string::npos && std::stoul(local.substr(colon + 1), nullptr, 16) == port) {
      return true;
    }
  }
  return false;
}

TEST(DdsDiscovery, PeersOnLoopbackWorkForEveryVendorPair) {
  struct Pair final {
    BackendKind from;
    BackendKind to;
    std::uint32_t domain;
  };
  for (const Pair& p : {Pair{BackendKind::fastdds, BackendKind::fastdds, 110},
                        Pair{BackendKind::cyclone, BackendKind::cyclone, 111},
                        Pair{BackendKind::fastdds, BackendKind::cyclone, 112},
                        Pair{BackendKind::cyclone, BackendKind::fastdds, 113}}) {
    const std::chrono::milliseconds t =
        round_trip(with_peers(p.from, p.domain, "writer"), with_peers(p.to, p.domain, "reader"));
    std::printf("[ peers    ] %s -> %s matched after %lld ms\n", backend_name(p.from).data(),
                backend_name(p.to).data(), static_cast<long long>(t.count()));
  }
}

TEST(DdsDiscovery, PeersTurnMulticastOff) {
  constexpr std::uint32_t kDomain = 110;
  const std::uint32_t multicast_port = 7400 + 250 * kDomain;
  {
    // The listener's own check: it hears a multicast participant of either vendor.
    testing::SpdpListener listener(kDomain);
    const Bus fast(testing::dds_config(BackendKind::fastdds, kDomain, "fast-multicast"));
    const Bus cyclone(testing::dds_config(BackendKind::cyclone, kDomain, "cyclone-multicast"));
    EXPECT_EQ(listener.wait_for({"eProsima", "Cyclone"}, 5000ms).size(), 2u);
  }
  const Bus fast(with_peers(BackendKind::fastdds, kDomain, "fast-peers"));
  const Bus cyclone(with_peers(BackendKind::cyclone, kDomain, "cyclone-peers"));
  auto reader = cyclone.reader<GyroMeasurement>();
  auto writer = fast.writer<GyroMeasurement>();
  ASSERT_TRUE(reader.wait_for_writers(1, testing::kMatchTimeout));  // they are announcing, by unicast
  EXPECT_FALSE(udp_port_bound(multicast_port)) << "a peers participant listens on the SPDP multicast port";
  testing::SpdpListener listener(kDomain);
  // Both announce every second (lease 5 s / 5); three periods heard nothing.
  EXPECT_TRUE(listener.wait_for({"eProsima", "Cyclone"}, 3000ms).empty());
}

TEST(DdsDiscovery, SeveralParticipantsOfBothVendorsOnOneHostAllMatch) {
  constexpr std::uint32_t kDomain = 113;
  constexpr std::uint32_t kFastWriters = 6;  // more than Fast DDS's default probe range of 4
  const Bus cyclone(with_peers(BackendKind::cyclone, kDomain, "cyclone"));
  auto reader = cyclone.reader<GyroMeasurement>();
  std::deque<Bus> fast;
  std::vector<Writer<GyroMeasurement>> writers;
  for (std::uint32_t i = 0; i < kFastWriters; ++i) {
    fast.emplace_back(with_peers(BackendKind::fastdds, kDomain, "fast" + std::to_string(i)));
    writers.push_back(fast.back().writer<GyroMeasurement>());
  }
  auto cyclone_writer = cyclone.writer<GyroMeasurement>();
  auto last_fast_reader = fast.back().reader<GyroMeasurement>();
  EXPECT_TRUE(reader.wait_for_writers(kFastWriters, testing::kMatchTimeout))
      << reader.stats().matched_writers << " of " << kFastWriters;
  EXPECT_TRUE(last_fast_reader.wait_for_writers(kFastWriters + 1, testing::kMatchTimeout))
      << last_fast_reader.stats().matched_writers << " of " << kFastWriters + 1;
  for (const auto& w : writers) {
    EXPECT_TRUE(w.wait_for_readers(2, testing::kMatchTimeout));
  }
  EXPECT_FALSE(udp_port_bound(7400 + 250 * kDomain)) << "found by multicast, not by probing the peers";
}

/// A `fast-discovery-server` child on 127.0.0.1:port (UDPv4 whitelisted to loopback by an XML
/// profile in `dir`), stopped with SIGTERM when this goes away.
class DiscoveryServer final {
 public:
  DiscoveryServer(const std::filesystem::path& dir, std::uint16_t port) {
    const std::filesystem::path xml = dir / "server.xml";
    std::ofstream(xml) << R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
<transport_descriptors><transport_descriptor><transport_id>lo</transport_id><type>UDPv4</type>
<interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList></transport_descriptor></transport_descriptors>
<participant profile_name="server" is_default_profile="true"><rtps>
<userTransports><transport_id>lo</transport_id></userTransports><useBuiltinTransports>false</useBuiltinTransports>
<builtin><discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config></builtin>
</rtps></participant></profiles></dds>
)";
    const std::string port_text = std::to_string(port);
    const std::string log = (dir / "server.log").string();
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    const std::vector<std::string> args{"fast-discovery-server", "-i", "0", "-l", "127.0.0.1",
                                        "-p", port_text, "-x", xml.string()};
    std::vector<char*> argv;
    for (const std::string& a : args) {
      argv.push_back(const_cast<char*>(a.c_str()));
    }
    argv.push_back(nullptr);
    if (posix_spawnp(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
      pid_ = -1;
    }
    posix_spawn_file_actions_destroy(&actions);
  }
  ~DiscoveryServer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  DiscoveryServer(const DiscoveryServer&) = delete;
  DiscoveryServer& operator=(const DiscoveryServer&) = delete;
  bool started() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

bool have_discovery_server() { return std::system("command -v fast-discovery-server >/dev/null 2>&1") == 0; }

TEST(DdsDiscovery, FastDdsClientsFindEachOtherThroughADiscoveryServer) {
  if (!have_discovery_server()) {
    if (qvsim::testing::tooling_promised()) {
      FAIL() << "fast-discovery-server is missing (CI=true: tools/install-deps.sh installs fastdds-tools)";
    }
    GTEST_SKIP() << "fast-discovery-server (fastdds-tools) is not installed";
  }
  constexpr std::uint32_t kDomain = 114;
  // In this test's domain's port block, above every RTPS port of it (7400 + 250·114 + 0..49).
  constexpr std::uint16_t kPort = 7400 + 250 * kDomain + 200;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("qvsim_discovery_server_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    const DiscoveryServer server(dir, kPort);
    ASSERT_TRUE(server.started());
    BusConfig client = testing::dds_config(BackendKind::fastdds, kDomain, "client");
    client.discovery.mode = DiscoveryMode::server;
    client.discovery.server_address = "127.0.0.1";
    client.discovery.server_port = kPort;
    const std::chrono::milliseconds t = round_trip(client, client);
    std::printf("[ server   ] fastdds -> fastdds matched after %lld ms\n", static_cast<long long>(t.count()));

    // Without the server at that port nobody is found: the clients do not fall back to multicast.
    BusConfig lost = client;
    lost.discovery.server_port = kPort + 1;
    const Bus a(lost);
    const Bus b(lost);
    auto reader = b.reader<GyroMeasurement>();
    auto writer = a.writer<GyroMeasurement>();
    EXPECT_FALSE(reader.wait_for_writers(1, 2s));
  }
  std::filesystem::remove_all(dir);
}

TEST(DdsDiscovery, MulticastOnLoopbackForComparison) {
  const std::chrono::milliseconds t = round_trip(testing::dds_config(BackendKind::fastdds, 111, "writer"),
                                                 testing::dds_config(BackendKind::cyclone, 111, "reader"));
  std::printf("[ multicast] fastdds -> cyclone matched after %lld ms\n", static_cast<long long>(t.count()));
}

}  // namespace
}  // namespace qvsim::bus
