#pragma once
// DDS Security for qvsim participants (docs/dds.md, "Security"): the keystore layout, the fixed
// least-privilege table of what each identity may publish and subscribe, and the file checks
// both vendor backends run before they hand the files to their security plugins.
//
// Keystore (made by `qvsim keystore init DIR`, bus/keystore.hpp):
//   DIR/ca/cert.pem, DIR/ca/key.pem         one ECDSA P-256 CA: identity CA and permissions CA
//   DIR/governance.p7s                      the domain rule, signed by the CA (S/MIME)
//   DIR/<identity>/cert.pem, key.pem        the identity's certificate (CN=<identity>,O=qvsim,C=XX)
//   DIR/<identity>/permissions.p7s          its grant, signed by the CA
// A participant needs the CA certificate, the governance, and its identity's three files; the
// CA key only the keystore tool uses.
//
// Grants (role -> topics): what the code of each participant creates (services/*, the services'
// FaultListener, the launcher's RunMonitor and FaultSupervisor, `qvsim fault`), nothing more;
// everything else is denied (the permissions' default is DENY). Only the operator (`qvsim
// fault`) and the launcher (monitor: the scenario's faults) may publish qvsim/fault.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bus/bus_config.hpp"
#include "bus/topics.hpp"

namespace qvsim::bus {

/// Highest domain id the keystore's documents cover: Cyclone's governance and permissions parsers
/// reject ids above 230 ("Can not parse governance file"), though RTPS ports allow up to kMaxDomainId.
inline constexpr std::uint32_t kMaxSecureDomainId = 230;

struct Grant final {
  std::string_view role;
  std::vector<TopicId> publish;
  std::vector<TopicId> subscribe;
};

/// Every role of the table, in the order `qvsim keystore init` makes their identities:
/// dynamics, sensors, estimator, controller, recorder, monitor, operator.
std::span<const Grant> security_grants();
std::optional<Grant> grant_of(std::string_view role);

/// The certificate subject of an identity in the exact RFC 2253 form both vendors accept in a
/// permissions file (no spaces; dds_notes.md §7): "CN=<identity>,O=qvsim,C=XX".
std::string subject_name(std::string_view identity);

/// Throws BusError unless `name` is 1..32 characters of [a-z0-9_-] (it becomes a folder and a CN).
void require_identity_name(std::string_view name);

struct SecurityFiles final {
  std::filesystem::path identity_ca;  ///< DIR/ca/cert.pem (also the permissions CA)
  std::filesystem::path governance;   ///< DIR/governance.p7s
  std::filesystem::path certificate;  ///< DIR/<identity>/cert.pem
  std::filesystem::path private_key;  ///< DIR/<identity>/key.pem
  std::filesystem::path permissions;  ///< DIR/<identity>/permissions.p7s
};

/// The files of config.security's identity as absolute paths. Throws BusError naming the first
/// file that is missing or unreadable, for a bad identity name, or a domain id above
/// kMaxSecureDomainId (the vendors report such problems with no detail, dds_notes.md §7).
SecurityFiles security_files(const BusConfig& config);

}  // namespace qvsim::bus
