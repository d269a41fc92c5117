#include "launch/deployment.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>

#include "core/yaml_config.hpp"
#include "messages/topology.hpp"

namespace qvsim::launch {
namespace {

/// up.sh accepts prefixes of at most 8 characters; with "-" and the host name the namespace name
/// stays short.
constexpr std::size_t kMaxPrefixChars = 8;
constexpr std::size_t kMaxHostChars = 12;

using core::ConfigMap;

bool is_ipv4(const std::string& text) {
  in_addr addr{};
  return inet_pton(AF_INET, text.c_str(), &addr) == 1;
}

std::string checked_address(const ConfigMap& s, std::string_view key, const std::string& address) {
  if (!is_ipv4(address)) {
    s.fail(key, "'" + address + "' is not an IPv4 address");
  }
  return address;
}

constexpr std::uint16_t kDefaultServerPort = 11811;  // fastdds discovery's

/// `discovery: multicast | {peers: auto} | {peers: [addr, ...]} | {server: {host: h, port: p}}`.
DeploymentDiscovery parse_discovery(const ConfigMap& root, const std::vector<DeploymentHost>& hosts) {
  DeploymentDiscovery out;
  constexpr const char* kForms =
      "expected multicast, {peers: auto}, {peers: [ADDR, ...]} or {server: {host: HOST, port: PORT}}";
  if (!root.holds_map("discovery")) {
    if (root.text("discovery") != "multicast") {
      root.fail("discovery", kForms);
    }
    return out;
  }
  const ConfigMap d = root.map("discovery");
  d.allow_only({"peers", "server"});
  if (d.keys().size() != 1) {
    root.fail("discovery", kForms);
  }
  if (d.contains("peers")) {
    out.mode = bus::DiscoveryMode::peers;
    if (!d.holds_sequence("peers")) {
      if (d.text("peers") != "auto") {
        d.fail("peers", "expected auto or a list of IPv4 addresses");
      }
      out.peers_auto = true;
      return out;
    }
    for (const std::string& a : d.texts("peers")) {
      out.peers.push_back(checked_address(d, "peers", a));
    }
    return out;
  }
  out.mode = bus::DiscoveryMode::server;
  const ConfigMap s = d.map("server");
  s.allow_only({"host", "port"});
  out.server_host = s.text("host");
  if (std::none_of(hosts.begin(), hosts.end(), [&](const DeploymentHost& h) { return h.name == out.server_host; })) {
    s.fail("host", "'" + out.server_host + "' is not one of the hosts");
  }
  out.server_port = kDefaultServerPort;
  if (s.contains("port")) {
    const std::string text = s.text("port");
    unsigned long port = 0;
    std::size_t used = 0;
    try {
      port = std::stoul(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || text.empty() || text.front() == '-' || port == 0 || port > 65535) {
      s.fail("port", "expected a UDP port 1..65535, got '" + text + "'");
    }
    out.server_port = static_cast<std::uint16_t>(port);
  }
  return out;
}

}  // namespace

bus::Discovery Deployment::bus_discovery() const {
  bus::Discovery out;
  out.mode = discovery.mode;
  if (discovery.mode == bus::DiscoveryMode::peers) {
    if (discovery.peers_auto) {
      // Its own host's address too: participants on one host find each other only by it.
      for (const DeploymentHost& h : hosts) {
        out.peers.push_back(h.address);
      }
    } else {
      out.peers = discovery.peers;
    }
  } else if (discovery.mode == bus::DiscoveryMode::server) {
    out.server_address = host(discovery.server_host).address;
    out.server_port = discovery.server_port;
  }
  return out;
}

bool is_plain_name(const std::string& name, std::size_t max_chars) {
  return !name.empty() && name.size() <= max_chars && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-';
  });
}

const DeploymentHost& Deployment::host(const std::string& name) const {
  const auto it = std::find_if(hosts.begin(), hosts.end(), [&](const DeploymentHost& h) { return h.name == name; });
  if (it == hosts.end()) {
    throw core::ConfigError(source + ": no host '" + name + "'");
  }
  return *it;
}

std::string Deployment::netns_of(const std::string& host_name) const { return namespace_prefix + "-" + host_name; }

Deployment parse_deployment(const std::string& text, const std::string& source,
                            const std::optional<std::string>& prefix_override) {
  Deployment d;
  d.source = source;
  const ConfigMap root = ConfigMap::parse(text, source);
  root.allow_only({"namespace_prefix", "hosts", "launcher", "discovery", "services"});
  if (root.contains("namespace_prefix")) {
    d.namespace_prefix = root.text("namespace_prefix");
  }
  if (prefix_override) {
    d.namespace_prefix = *prefix_override;
  }
  if (!is_plain_name(d.namespace_prefix, kMaxPrefixChars)) {
    root.fail("namespace_prefix", "'" + d.namespace_prefix + "' must be 1.." + std::to_string(kMaxPrefixChars) +
                                      " letters, digits or '-' (deploy/hosts/up.sh)");
  }

  const ConfigMap hosts = root.map("hosts");
  for (const std::string& name : hosts.keys()) {
    if (!is_plain_name(name, kMaxHostChars)) {
      hosts.fail(name, "host names are 1.." + std::to_string(kMaxHostChars) + " letters, digits or '-'");
    }
    const ConfigMap h = hosts.map(name);
    h.allow_only({"address"});
    d.hosts.push_back(DeploymentHost{name, checked_address(h, "address", h.text("address"))});
  }
  if (d.hosts.empty()) {
    root.fail("hosts", "at least one host is needed");
  }

  const auto known_host = [&](const ConfigMap& s, std::string_view key) {
    const std::string name = s.text(key);
    if (std::none_of(d.hosts.begin(), d.hosts.end(), [&](const DeploymentHost& h) { return h.name == name; })) {
      s.fail(key, "'" + name + "' is not one of the hosts");
    }
    return name;
  };

  if (root.contains("launcher")) {
    const ConfigMap l = root.map("launcher");
    l.allow_only({"host"});
    d.launcher_host = known_host(l, "host");
  } else {
    d.launcher_host = d.hosts.front().name;
  }

  if (root.contains("discovery")) {
    d.discovery = parse_discovery(root, d.hosts);
  }

  const ConfigMap services = root.map("services");
  for (const std::string& name : services.keys()) {
    if (!messages::service_from_name(name)) {
      services.fail(name, "unknown service (dynamics, sensors, estimator, controller)");
    }
    const ConfigMap s = services.map(name);
    s.allow_only({"host", "dds", "interfaces"});
    DeploymentService out;
    out.host = known_host(s, "host");
    const std::string dds = s.contains("dds") ? s.text("dds") : "fastdds";
    const std::optional<bus::BackendKind> kind = bus::backend_from_name(dds);
    if (!kind || *kind == bus::BackendKind::inproc) {
      s.fail("dds", "expected fastdds or cyclone, got '" + dds + "'");
    }
    out.dds = *kind;
    if (s.contains("interfaces")) {
      for (const std::string& a : s.texts("interfaces")) {
        out.interfaces.push_back(checked_address(s, "interfaces", a));
      }
    } else {
      out.interfaces = {d.host(out.host).address};
    }
    d.services[name] = out;
  }
  for (const std::string_view name : messages::service_names()) {
    if (!d.services.contains(std::string(name))) {
      root.fail("services", "service '" + std::string(name) + "' has no host");
    }
  }
  if (d.discovery.mode == bus::DiscoveryMode::server) {
    for (const auto& [name, service] : d.services) {
      if (service.dds == bus::BackendKind::cyclone) {
        root.fail("discovery", "service '" + name +
                                   "' runs on cyclone, which cannot use a Fast DDS discovery server (it is Fast "
                                   "DDS's own protocol): use 'discovery: {peers: auto}' for mixed vendors");
      }
    }
  }
  return d;
}

Deployment load_deployment(const std::string& path, const std::optional<std::string>& prefix_override) {
  std::ifstream in(path);
  if (!in) {
    throw core::ConfigError(path + ": cannot read the file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_deployment(text.str(), path, prefix_override);
}

}  // namespace qvsim::launch
