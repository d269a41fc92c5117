#pragma once
// Making a DDS Security keystore (layout in bus/security.hpp) with the openssl command-line tool,
// run by fork/exec with an argument vector (no shell; names cannot inject anything).
//
//   init_keystore(DIR): an ECDSA P-256 CA (CN=qvsim CA; identity CA = permissions CA), the signed
//     governance (governance_xml), and an identity with its signed permissions for every role of
//     the grant table (security_grants()).
//   add_identity(DIR, NAME, ROLE): one more identity NAME with ROLE's grant (e.g. a second
//     operator "operator-2" with role "operator").
//
// Certificates and permissions are valid from now for 10 years. Documents are signed with
// `openssl smime -sign -text` (clear-signed S/MIME, what both vendors' plugins read). Key files
// get mode 0600, the CA folder 0700.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace qvsim::bus {

/// A keystore that cannot be made; what() names the file or command and says why.
class KeystoreError final : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws KeystoreError, also if DIR already holds a CA (a keystore is never overwritten).
void init_keystore(const std::filesystem::path& dir);

/// Throws KeystoreError: no keystore in DIR, NAME taken or not a valid identity name, unknown role.
void add_identity(const std::filesystem::path& dir, std::string_view name, std::string_view role);

/// The governance document (unsigned): domains 0..kMaxSecureDomainId (230), unauthenticated participants refused,
/// join access control, discovery/liveliness/RTPS protection ENCRYPT, and one topic rule "*"
/// with read and write access control and metadata and data protection ENCRYPT.
std::string governance_xml();

/// The permissions document (unsigned) of `subject` with `role`'s grant, valid
/// [not_before, not_after] (UTC, "YYYY-MM-DDThh:mm:ss"), default DENY.
std::string permissions_xml(std::string_view subject, std::string_view role, std::string_view not_before,
                            std::string_view not_after);

}  // namespace qvsim::bus
