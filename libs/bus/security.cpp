#include "bus/security.hpp"

#include <algorithm>
#include <array>
#include <fstream>

namespace qvsim::bus {
namespace {

using enum TopicId;

// What each participant's code creates (keep in step with services/*/, services/common/
// fault_listener.cpp, launch/run_monitor.cpp, fault_supervisor.cpp, fault_command.cpp;
// tests/bus/dds_security_test.cpp creates exactly these endpoints under these permissions):
//   dynamics   writers state, status, event; readers command, fault, event (the launcher's
//              fault_release of a lockstep fault hold)
//   sensors    writers vector, gyro, event; readers state, event, fault
//   estimator  writers estimate, event; readers vector, gyro, event, fault
//   controller writers command, status, event; readers event, state (use_truth) or estimate, fault
//   (the four: fault = their FaultListener, which also writes events)
//   recorder   raw readers of every topic
//   monitor    qvsim run's own participants: readers state, estimate, event, status (RunMonitor),
//              fault; writers event, fault (FaultSupervisor injects the scenario's faults and
//              relays kill/pause requests)
//   operator   `qvsim fault`: writer fault; reader event (and status, to watch the services)
const std::array<Grant, 7>& grants() {
  static const std::array<Grant, 7> table = {
      Grant{"dynamics", {state, status, event}, {command, event, fault}},
      Grant{"sensors", {vector_measurement, gyro_measurement, event}, {state, event, fault}},
      Grant{"estimator", {estimate, event}, {vector_measurement, gyro_measurement, event, fault}},
      Grant{"controller", {command, status, event}, {state, estimate, event, fault}},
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
