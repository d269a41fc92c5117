// Deployment files (launch/deployment.hpp) read without starting anything: the shipped examples
// parse into the hosts, vendors and discovery they say, and every refusal names the file, the line,
// the key and the reason.
#include "launch/deployment.hpp"

#include <string>

#include <gtest/gtest.h>

#include "core/yaml_config.hpp"

namespace qvsim::launch {
namespace {

constexpr const char* kThreeHosts = R"(namespace_prefix: qvsim
hosts:
  h1: {address: 10.77.0.1}
  h2: {address: 10.77.0.2}
launcher: {host: h1}
discovery: multicast
services:
  dynamics:   {host: h1, dds: fastdds}
  sensors:    {host: h2, dds: cyclone}
  estimator:  {host: h2, dds: fastdds, interfaces: [10.77.0.2]}
  controller: {host: h1, dds: cyclone}
)";

/// The message of the ConfigError that parsing `text` throws, or "" if it parses.
std::string refusal(const std::string& text) {
  try {
    parse_deployment(text, "test.yaml");
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(Deployment, ParsesHostsVendorsInterfacesAndNamespaces) {
  const Deployment d = parse_deployment(kThreeHosts, "test.yaml");
  ASSERT_EQ(d.hosts.size(), 2u);
  EXPECT_EQ(d.host("h2").address, "10.77.0.2");
  EXPECT_EQ(d.launcher_host, "h1");
  EXPECT_EQ(d.netns_of("h2"), "qvsim-h2");
  EXPECT_EQ(d.discovery.mode, bus::DiscoveryMode::multicast);
  ASSERT_EQ(d.services.size(), 4u);
  EXPECT_EQ(d.services.at("sensors").dds, bus::BackendKind::cyclone);
  EXPECT_EQ(d.services.at("dynamics").dds, bus::BackendKind::fastdds);
  EXPECT_EQ(d.services.at("controller").interfaces, std::vector<std::string>{"10.77.0.1"});  // the host's
  EXPECT_EQ(d.services.at("estimator").interfaces, std::vector<std::string>{"10.77.0.2"});
}

TEST(Deployment, APrefixOverrideRenamesEveryNamespace) {
  const Deployment d = parse_deployment(kThreeHosts, "test.yaml", std::string("qvt7"));
  EXPECT_EQ(d.netns_of("h1"), "qvt7-h1");
}

TEST(Deployment, PeersAutoListsEveryHostAddress) {
  const Deployment d = parse_deployment(replaced(kThreeHosts, "discovery: multicast", "discovery: {peers: auto}"),
                                        "test.yaml");
  EXPECT_EQ(d.discovery.mode, bus::DiscoveryMode::peers);
  EXPECT_TRUE(d.discovery.peers_auto);
}

TEST(Deployment, RefusalsNameTheFileLineKeyAndReason) {
  EXPECT_EQ(refusal(replaced(kThreeHosts, "launcher: {host: h1}", "launcher: {host: h1}\nextra: 1")),
            "test.yaml:6: key 'extra': unknown key (allowed here: namespace_prefix, hosts, launcher, discovery, services)");
  EXPECT_EQ(refusal(replaced(kThreeHosts, "{address: 10.77.0.2}", "{address: 10.77.0.300}")),
            "test.yaml:4: key 'hosts.h2.address': '10.77.0.300' is not an IPv4 address");
  EXPECT_EQ(refusal(replaced(kThreeHosts, "sensors:    {host: h2", "sensors:    {host: h9")),
            "test.yaml:9: key 'services.sensors.host': 'h9' is not one of the hosts");
  EXPECT_EQ(refusal(replaced(kThreeHosts, "dds: cyclone}\n  estimator", "dds: opendds}\n  estimator")),
            "test.yaml:9: key 'services.sensors.dds': expected fastdds or cyclone, got 'opendds'");
  EXPECT_NE(refusal(replaced(kThreeHosts, "  controller: {host: h1, dds: cyclone}\n", "")).find("service 'controller' has no host"),
            std::string::npos);
  EXPECT_NE(refusal(replaced(kThreeHosts, "discovery: multicast", "discovery: {server: {host: h1}}"))
                .find("runs on cyclone, which cannot use a Fast DDS discovery server"),
            std::string::npos);
  EXPECT_EQ(refusal("- a\n- b\n"), "test.yaml:1: the document is a sequence; expected a mapping of keys");
}

// The checks of the scenario's reader (core::ConfigMap), which the deployment file now shares.
TEST(Deployment, ANameOrKeyGivenTwiceIsRefusedNotSilentlyOverwritten) {
  EXPECT_EQ(refusal(replaced(kThreeHosts, "  h2: {address: 10.77.0.2}", "  h2: {address: 10.77.0.2}\n  h2: {address: 10.77.0.3}")),
            "test.yaml:5: key 'hosts.h2': name given twice");
  EXPECT_EQ(refusal(replaced(kThreeHosts, "{host: h2, dds: cyclone}", "{host: h2, dds: cyclone, host: h1}")),
            "test.yaml:9: key 'services.sensors.host': key given twice");
  EXPECT_EQ(refusal(replaced(kThreeHosts, "interfaces: [10.77.0.2]", "interfaces: []")),
            "test.yaml:10: key 'services.estimator.interfaces': expected a non-empty list, got an empty one");
}

TEST(Deployment, AMissingFileIsNamed) {
  try {
    load_deployment("/nonexistent/deployment.yaml");
    FAIL() << "no error";
  } catch (const core::ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/deployment.yaml: cannot read the file");
  }
}

}  // namespace
}  // namespace qvsim::launch
