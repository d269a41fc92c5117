#include "bus/security.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <span>

#include "messages/topology.hpp"

namespace qvsim::bus {
namespace {

using enum TopicId;

bool has(std::span<const TopicId> topics, TopicId t) { return std::find(topics.begin(), topics.end(), t) != topics.end(); }

// A service's grant is its row of the topology (messages/topology.hpp: what it publishes, its
// inputs, and what every service reads and writes besides: qvsim/event, and qvsim/fault for its
// FaultListener), in the order of kAllTopics. The controller is granted both of its alternative
// inputs (state with use_truth, else estimate). tests/bus/dds_security_test.cpp creates exactly the
// endpoints of services/*, fault_listener.cpp, launch/run_monitor.cpp, fault_supervisor.cpp and
// fault_command.cpp under these permissions.
Grant service_grant(messages::ServiceId service) {
  Grant g{messages::service_name(service), {}, {}};
  for (const TopicId t : kAllTopics) {
    if (has(messages::published_topics(service), t) || has(messages::kEveryServiceWrites, t)) {
      g.publish.push_back(t);
    }
    if (has(messages::subscribed_topics(service), t) || has(messages::kEveryServiceReads, t)) {
      g.subscribe.push_back(t);
    }
  }
  return g;
}

// The participants that are not services:
//   recorder   raw readers of every topic
//   monitor    qvsim run's own participants: readers state, estimate, event, status (RunMonitor),
//              fault; writers event, fault (FaultSupervisor injects the scenario's faults and
//              relays kill/pause requests)
//   operator   `qvsim fault`: writer fault; reader event (and status, to watch the services)
const std::array<Grant, 7>& grants() {
  using messages::ServiceId;
  static const std::array<Grant, 7> table = {
      service_grant(ServiceId::dynamics),
      service_grant(ServiceId::sensors),
      service_grant(ServiceId::estimator),
      service_grant(ServiceId::controller),
      Grant{"recorder", {}, {kAllTopics.begin(), kAllTopics.end()}},
      Grant{"monitor", {event, fault}, {state, estimate, status, event, fault}},
      Grant{"operator", {fault}, {status, event}},
  };
  return table;
}

std::filesystem::path require_file(const std::filesystem::path& path, std::string_view what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw BusError("bus security: " + std::string(what) + " " + path.string() +
                   " is missing (make the keystore with `qvsim keystore init DIR`)");
  }
  if (!std::ifstream(path)) {
    throw BusError("bus security: " + std::string(what) + " " + path.string() + " cannot be read");
  }
  return path;
}

}  // namespace

std::span<const Grant> security_grants() { return grants(); }

std::optional<Grant> grant_of(std::string_view role) {
  const auto& table = grants();
  const auto it = std::find_if(table.begin(), table.end(), [role](const Grant& g) { return g.role == role; });
  return it == table.end() ? std::nullopt : std::optional<Grant>(*it);
}

std::string subject_name(std::string_view identity) { return "CN=" + std::string(identity) + ",O=qvsim,C=XX"; }

void require_identity_name(std::string_view name) {
  const bool ok = !name.empty() && name.size() <= 32 && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
  if (!ok) {
    throw BusError("bus security: identity name '" + std::string(name) +
                   "' must be 1..32 characters of a-z, 0-9, '_' and '-'");
  }
}

SecurityFiles security_files(const BusConfig& config) {
  const SecurityConfig& security = config.security.value();
  if (config.domain_id > kMaxSecureDomainId) {
    throw BusError("bus security: domain " + std::to_string(config.domain_id) + " is above " +
                   std::to_string(kMaxSecureDomainId) + ", the highest a secure participant may use");
  }
  require_identity_name(security.identity);
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::absolute(security.keystore, ec);
  if (security.keystore.empty() || ec || !std::filesystem::is_directory(dir, ec)) {
    throw BusError("bus security: keystore folder '" + security.keystore +
                   "' does not exist (make it with `qvsim keystore init DIR`)");
  }
  const std::filesystem::path mine = dir / security.identity;
  if (!std::filesystem::is_directory(mine, ec)) {
    throw BusError("bus security: keystore " + dir.string() + " has no identity '" + security.identity + "' (no folder " +
                   mine.string() + "; add one with `qvsim keystore add DIR NAME`)");
  }
  SecurityFiles files;
  files.identity_ca = require_file(dir / "ca" / "cert.pem", "CA certificate");
  files.governance = require_file(dir / "governance.p7s", "governance document");
  files.certificate = require_file(mine / "cert.pem", "identity certificate");
  files.private_key = require_file(mine / "key.pem", "private key");
  files.permissions = require_file(mine / "permissions.p7s", "permissions document");
  return files;
}

}  // namespace qvsim::bus
