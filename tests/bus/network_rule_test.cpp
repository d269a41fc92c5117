// Network rule: a default-configured participant uses loopback only. Checked three ways:
//   - what the bus asks for (BusConfig default, the Cyclone configuration string);
//   - what the vendor holds (the Fast DDS participant's transports, read back);
//   - what each participant announces on the wire: a passive SPDP listener on loopback
//     (support/spdp_listener.hpp) decodes every participant's locators and the test fails on any
//     non-127.x unicast locator, or if a participant is not heard on loopback at all.
// The last check also runs in a network namespace this test makes with a non-loopback interface
// (a veth pair, both ends inside), where it must still pass for the default configuration and
// must report the interface when a participant is explicitly given it (so the check can fail).
#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <dds/dds.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>

#include "../support/shell.hpp"
#include "bus/bus.hpp"
#include "bus/cyclone/cyclone_backend.hpp"
#include "support/dds_fixture.hpp"
#include "support/spdp_listener.hpp"

namespace qvsim::bus {
namespace {

using namespace std::chrono_literals;
namespace fdds = eprosima::fastdds::dds;

std::string source_file(const std::string& relative) { return std::string(QVSIM_SOURCE_DIR) + "/" + relative; }

bool is_multicast_group(const std::string& ipv4) {
  const int first = std::atoi(ipv4.c_str());
  return first >= 224 && first <= 239;
}

constexpr std::chrono::milliseconds kHearTimeout{10000};
const std::set<std::string> kBothVendors = {"eProsima", "Cyclone"};

/// What breaks the rule in `heard`: a non-127.x unicast locator, a multicast locator that is
/// not a group address, a non-UDPv4 locator, no unicast locator, or a vendor in `vendors` that
/// was not heard on loopback at all. Empty if nothing does.
std::string violations(const std::vector<testing::Announcement>& heard, const std::set<std::string>& vendors) {
  std::string out;
  std::set<std::string> found;
  for (const testing::Announcement& a : heard) {
    found.insert(a.vendor);
    if (a.unicast.empty()) {
      out += a.vendor + " announced no unicast locator; ";
    }
    for (const std::string& address : a.unicast) {
      if (!is_loopback_ipv4(address)) {
        out += a.vendor + " announced " + address + "; ";
      }
    }
    for (const std::string& group : a.multicast) {
      if (!is_multicast_group(group)) {
        out += a.vendor + " announced multicast locator " + group + "; ";
      }
    }
    for (const std::string& other : a.other) {
      out += a.vendor + " announced a non-UDPv4 locator (" + other + "); ";
    }
  }
  for (const std::string& v : vendors) {
    if (found.count(v) == 0) {
      out += "no " + v + " participant was heard on loopback; ";
    }
  }
  return out;
}

TEST(NetworkRule, DefaultConfigNamesOnlyLoopback) {
  const BusConfig config;
  EXPECT_TRUE(loopback_only(config));
  EXPECT_EQ(config.interfaces, std::vector<std::string>{"127.0.0.1"});
  EXPECT_FALSE(config.fastdds_shared_memory);
}

TEST(NetworkRule, FastParticipantHoldsOnlyALoopbackUdpTransport) {
  const Bus bus(testing::dds_config(BackendKind::fastdds, 90, "rule"));
  const TransportReport report = bus.transport();
  EXPECT_EQ(report.backend, BackendKind::fastdds);
  EXPECT_FALSE(report.builtin_transports);
  EXPECT_FALSE(report.shared_memory);
  EXPECT_EQ(report.interfaces, std::vector<std::string>{"127.0.0.1"});
}

TEST(NetworkRule, CycloneDomainConfigNamesOnlyLoopback) {
  const std::string xml = cyclone_domain_config(BusConfig{});
  EXPECT_EQ(xml,
            "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>"
            "<NetworkInterface address=\"127.0.0.1\" multicast=\"true\"/>"
            "</Interfaces></General><Discovery><LeaseDuration>5s</LeaseDuration></Discovery></Domain></CycloneDDS>");
  const Bus bus(testing::dds_config(BackendKind::cyclone, 91, "rule"));
  const TransportReport report = bus.transport();
  EXPECT_EQ(report.vendor_config, xml);
  EXPECT_EQ(report.interfaces, std::vector<std::string>{"127.0.0.1"});
}

TEST(NetworkRule, DefaultParticipantsAnnounceOnlyLoopbackLocators) {
  testing::SpdpListener listener(92);
  const Bus fast(testing::dds_config(BackendKind::fastdds, 92, "rule-fast"));
  const Bus cyclone(testing::dds_config(BackendKind::cyclone, 92, "rule-cyclone"));
  EXPECT_EQ(violations(listener.wait_for(kBothVendors, kHearTimeout), kBothVendors), "");
}

/// Sets an environment variable for the scope.
class ScopedEnv final {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) { setenv(name, value.c_str(), 1); }
  ~ScopedEnv() { unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
};

TEST(NetworkRule, VendorEnvironmentDoesNotChangeTheParticipants) {
  // Configurations that, if honoured, name an address no interface has (TEST-NET-3): Cyclone
  // would fail to create its domain, Fast DDS would have no usable interface.
  const std::string dir = ::testing::TempDir();
  const std::string cyclone_file = dir + "qvsim_hostile_cyclone.xml";
  std::ofstream(cyclone_file) << "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>"
                                 "<NetworkInterface address=\"203.0.113.77\"/></Interfaces></General></Domain>"
                                 "</CycloneDDS>";
  const std::string fast_file = dir + "qvsim_hostile_fastdds.xml";
  std::ofstream(fast_file)
      << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?><dds "
         "xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">"
         "<profiles><transport_descriptors><transport_descriptor><transport_id>t</transport_id><type>UDPv4</type>"
         "<interfaceWhiteList><address>203.0.113.77</address></interfaceWhiteList></transport_descriptor>"
         "</transport_descriptors><participant profile_name=\"p\" is_default_profile=\"true\"><rtps><userTransports>"
         "<transport_id>t</transport_id></userTransports><useBuiltinTransports>false</useBuiltinTransports></rtps>"
         "</participant></profiles></dds>";
  const ScopedEnv cyclone_env("CYCLONEDDS_URI", "file://" + cyclone_file);
  const ScopedEnv fast_env("FASTRTPS_DEFAULT_PROFILES_FILE", fast_file);
  testing::SpdpListener listener(93);
  const Bus fast(testing::dds_config(BackendKind::fastdds, 93, "rule-fast"));
  const Bus cyclone(testing::dds_config(BackendKind::cyclone, 93, "rule-cyclone"));
  EXPECT_EQ(fast.transport().interfaces, std::vector<std::string>{"127.0.0.1"});
  EXPECT_EQ(violations(listener.wait_for(kBothVendors, kHearTimeout), kBothVendors), "");
}

TEST(NetworkRule, DiscoveryServerEnvironmentIsRefused) {
  const ScopedEnv env("ROS_DISCOVERY_SERVER", "127.0.0.1:11811");
  EXPECT_THROW(Bus(testing::dds_config(BackendKind::fastdds, 94, "rule")), BusError);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(NetworkRule, ShippedVendorFilesAreLoopbackOnly) {
  // Fast DDS: the profile as the vendor parses it.
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(factory->load_XML_profiles_file(source_file("deploy/qos/fastdds_profiles.xml")),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  fdds::DomainParticipantQos qos;
  ASSERT_EQ(factory->get_participant_qos_from_profile("qvsim_participant", qos),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  const auto udp =
      std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(qos.transport().user_transports[0]);
  ASSERT_NE(udp, nullptr);
  EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});
  // The start-up announcements the backend sets in code (bus_config.hpp).
  const auto& announcements = qos.wire_protocol().builtin.discovery_config.initial_announcements;
  EXPECT_EQ(announcements.count, kInitialAnnouncements);
  EXPECT_EQ(announcements.period, eprosima::fastrtps::Duration_t(0, 1'000'000u * static_cast<std::uint32_t>(
                                                                          kInitialAnnouncementPeriod.count())));

  // Both files in use: participants made from them announce loopback only.
  testing::SpdpListener listener(95);
  fdds::DomainParticipant* fast = factory->create_participant_with_profile(95, "qvsim_participant");
  ASSERT_NE(fast, nullptr);
  const dds_entity_t domain = dds_create_domain(95, read_file(source_file("deploy/qos/cyclonedds.xml")).c_str());
  ASSERT_GT(domain, 0) << dds_strretcode(domain);
  const dds_entity_t cyclone = dds_create_participant(95, nullptr, nullptr);
  ASSERT_GT(cyclone, 0);
  EXPECT_EQ(violations(listener.wait_for(kBothVendors, kHearTimeout), kBothVendors), "");
  dds_delete(domain);
  factory->delete_participant(fast);
}

// Runs the namespace checks in a child process inside a fresh network namespace that holds a
// non-loopback interface (v0, 10.99.0.1, a veth pair whose both ends are inside). The namespace
// goes away with the child. Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN); skipped otherwise.
constexpr const char* kChildFlag = "QVSIM_NETWORK_RULE_CHILD";
constexpr const char* kNamespaceAddress = "10.99.0.1";

TEST(NetworkRuleNamespace, ChecksHoldBesideANonLoopbackInterface) {
  if (std::getenv(kChildFlag) != nullptr) {
    GTEST_SKIP() << "the child runs NetworkRuleNamespaceChild";
  }
  if (geteuid() != 0) {
    GTEST_SKIP() << "needs root to create a network namespace";
  }
  char self[4096] = {};
  ASSERT_GT(readlink("/proc/self/exe", self, sizeof(self) - 1), 0);
  const std::string script = std::string("ip link set lo up && ip link add v0 type veth peer name v1 && ip addr add ") +
                             kNamespaceAddress + "/24 dev v0 && ip link set v0 up && ip link set v1 up && " +
                             kChildFlag + "=1 exec '" + self + "' --gtest_filter='NetworkRuleNamespaceChild.*'";
  // gtest exits 0 for a filter that matches nothing and for tests that all skip: count the passes.
  const std::string output = qvsim::testing::output_of("unshare --net sh -c \"" + script + "\" 2>&1");
  std::printf("%s", output.c_str());
  EXPECT_NE(output.find("[  PASSED  ] 3 tests."), std::string::npos)
      << "the 3 checks inside the namespace did not all run and pass (output above)";
  EXPECT_EQ(output.find("[  SKIPPED ]"), std::string::npos) << "a check inside the namespace skipped";
}

class NetworkRuleNamespaceChild : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::getenv(kChildFlag) == nullptr) {
      GTEST_SKIP() << "runs only inside the namespace NetworkRuleNamespace makes";
    }
    // Vendor-default participants run below: refuse unless this really is that namespace (its
    // only IPv4 addresses are loopback and v0's), whatever the environment says.
    ifaddrs* list = nullptr;
    ASSERT_EQ(getifaddrs(&list), 0);
    bool ours = true;
    for (const ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
      if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET) {
        continue;
      }
      char text[INET_ADDRSTRLEN];
      inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr, text, sizeof(text));
      ours = ours && (is_loopback_ipv4(text) || std::string(text) == kNamespaceAddress);
    }
    freeifaddrs(list);
    ASSERT_TRUE(ours) << "not inside the test's network namespace";
  }
};

TEST_F(NetworkRuleNamespaceChild, DefaultParticipantsStillAnnounceOnlyLoopback) {
  testing::SpdpListener listener(96);
  const Bus fast(testing::dds_config(BackendKind::fastdds, 96, "rule-fast"));
  const Bus cyclone(testing::dds_config(BackendKind::cyclone, 96, "rule-cyclone"));
  EXPECT_EQ(violations(listener.wait_for(kBothVendors, kHearTimeout), kBothVendors), "");
}

TEST_F(NetworkRuleNamespaceChild, TheListenerHearsAnInterfaceThatWasOptedIn) {
  // The negative control: the check above can fail. A participant given the namespace's v0
  // address announces it, and the listener reports it.
  for (const BackendKind backend : {BackendKind::fastdds, BackendKind::cyclone}) {
    const std::uint32_t domain = backend == BackendKind::fastdds ? 97 : 98;
    testing::SpdpListener listener(domain);
    BusConfig config = testing::dds_config(backend, domain, "opt-in");
    config.interfaces = {"127.0.0.1", kNamespaceAddress};
    const Bus bus(config);
    const std::string vendor = backend == BackendKind::fastdds ? "eProsima" : "Cyclone";
    bool announced = false;
    for (const testing::Announcement& a : listener.wait_for({vendor}, kHearTimeout)) {
      announced = announced || std::find(a.unicast.begin(), a.unicast.end(), kNamespaceAddress) != a.unicast.end();
    }
    EXPECT_TRUE(announced) << vendor << " did not announce the opted-in " << kNamespaceAddress;
  }
}

TEST_F(NetworkRuleNamespaceChild, VendorDefaultParticipantsWouldFailTheCheck) {
  // Only here, in the private namespace, may a vendor-default participant run: what the bus's
  // configuration prevents is what this check catches.
  unsetenv("CYCLONEDDS_URI");
  {
    testing::SpdpListener listener(99);
    fdds::DomainParticipant* fast =
        fdds::DomainParticipantFactory::get_instance()->create_participant(99, fdds::PARTICIPANT_QOS_DEFAULT);
    ASSERT_NE(fast, nullptr);
    EXPECT_NE(violations(listener.wait_for({"eProsima"}, 3000ms), {"eProsima"}), "");
    fdds::DomainParticipantFactory::get_instance()->delete_participant(fast);
  }
  {
    testing::SpdpListener listener(89);
    const dds_entity_t cyclone = dds_create_participant(89, nullptr, nullptr);  // default configuration
    ASSERT_GT(cyclone, 0);
    EXPECT_NE(violations(listener.wait_for({"Cyclone"}, 3000ms), {"Cyclone"}), "");
    dds_delete(cyclone);
  }
}

}  // namespace
}  // namespace qvsim::bus
